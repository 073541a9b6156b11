#include "exorehab/control/step_adaptation.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace exorehab::control {

namespace {
/// Below this |det J| / (largest column norm)^6 the leg is taken as singular (a straight knee).
constexpr double kSingularJacobian = 1e-9;
}  // namespace

Eigen::Vector2d landingOffset(const StepAdaptationConfig& config, const Eigen::Vector2d& dcm_error,
                              Side swing) noexcept {
  const double error = dcm_error.norm();
  if (!(error > config.deadband)) return Eigen::Vector2d::Zero();  // also a NaN error
  const Eigen::Vector2d wanted = config.gain * (1.0 - config.deadband / error) * dcm_error;
  // Outward is +y for the left sole (it swings on the left of the support), -y for the right.
  const double outward_sign = swing == Side::left ? 1.0 : -1.0;
  const double lateral =
      std::clamp(outward_sign * wanted.y(), -config.max_inward, config.max_outward);
  return {std::clamp(wanted.x(), -config.max_backward, config.max_forward), outward_sign * lateral};
}

Eigen::Vector2d rateLimitedOffset(const Eigen::Vector2d& current, const Eigen::Vector2d& target,
                                  double max_rate, double dt) noexcept {
  const Eigen::Vector2d step = target - current;
  const double largest = max_rate * dt;
  const double length = step.norm();
  if (length <= largest) return target;
  return current + step * (largest / length);
}

double adaptationWeight(double path_share) noexcept {
  const double s = std::clamp(path_share, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

Vector6 legOffset(const Matrix6& swing_jacobian, const Eigen::Vector2d& offset) noexcept {
  return legOffset(swing_jacobian, Eigen::Vector3d(offset.x(), offset.y(), 0.0));
}

Vector6 legOffset(const Matrix6& swing_jacobian, const Eigen::Vector3d& offset) noexcept {
  const double scale = swing_jacobian.colwise().norm().maxCoeff();
  const Eigen::PartialPivLU<Matrix6> lu(swing_jacobian);
  if (!(scale > 0.0) || !(std::abs(lu.determinant()) > kSingularJacobian * std::pow(scale, 6))) {
    return Vector6::Zero();
  }
  Vector6 twist = Vector6::Zero();
  twist.head<3>() = offset;
  return lu.solve(twist);
}

}  // namespace exorehab::control
