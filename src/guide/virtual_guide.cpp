#include "exorehab/guide/virtual_guide.hpp"

namespace exorehab::guide {

Vector6 virtualGuideTorque(const VirtualGuideGains& gains, const Vector6& set_point,
                           const Vector6& tangent, double progress_rate, const Vector6& position,
                           const Vector6& velocity) noexcept {
  return gains.stiffness.cwiseProduct(set_point - position) +
         gains.damping.cwiseProduct(tangent * progress_rate - velocity);
}

double targetVelocity(const VirtualGuideGains& gains, const Vector6& set_point,
                      const Vector6& tangent, const Vector6& position,
                      const Vector6& velocity) noexcept {
  const double denominator = tangent.dot(gains.damping.cwiseProduct(tangent));
  if (!(denominator > 0.0)) return 0.0;
  const double numerator = tangent.dot(gains.stiffness.cwiseProduct(position - set_point) +
                                       gains.damping.cwiseProduct(velocity));
  return numerator / denominator;
}

}  // namespace exorehab::guide
