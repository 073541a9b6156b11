// Swing-foot trajectory and feet placements.
#include "exorehab/gait/swing_foot.hpp"

#include <algorithm>
#include <cmath>

namespace exorehab::gait {

FootState swingFoot(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double clearance,
                    double lift_peak, double duration, double time) noexcept {
  const double r = std::clamp(std::isnan(time) ? 0.0 : time / duration, 0.0, 1.0);
  const double r2 = r * r;
  const double r3 = r2 * r;
  const double q = 1.0 - r;
  // Minimum-jerk blend and its derivative with respect to r.
  const double blend = r3 * (10.0 - 15.0 * r + 6.0 * r2);
  const double blend_rate = 30.0 * r2 * q * q;
  // Lift h (r / r*)^a ((1 - r) / (1 - r*))^3 and its derivative h' = h (a / r - 3 / (1 - r)),
  // written without the poles.
  constexpr double kFall = 3.0;
  const double peak = lift_peak;
  const double rise = kFall * peak / (1.0 - peak);
  const double rise_part = std::pow(r / peak, rise);
  const double fall_part = std::pow(q / (1.0 - peak), kFall);
  const double lift = clearance * rise_part * fall_part;
  const double lift_rate =
      r > 0.0 && q > 0.0 ? clearance * rise_part * fall_part * (rise / r - kFall / q) : 0.0;
  FootState foot;
  foot.position = from + blend * (to - from);
  foot.position.z() += lift;
  foot.velocity = blend_rate / duration * (to - from);
  foot.velocity.z() += lift_rate / duration;
  return foot;
}

FeetState feetAt(const FootstepPlan& plan, const SwingParameters& parameters,
                 double time) noexcept {
  const GaitPhase& phase = plan.phaseAt(time);
  FeetState feet;
  if (phase.kind == PhaseKind::single_support) {
    const Step& step = plan.steps[static_cast<std::size_t>(phase.step)];
    const FootState swing =
        swingFoot(step.swing_start, step.swing_end, parameters.clearance, parameters.lift_peak,
                  step.touch_down - step.take_off, time - step.take_off);
    FootState support;
    support.position = step.support_sole;
    (step.swing == SupportSide::left ? feet.left : feet.right) = swing;
    (step.support == SupportSide::left ? feet.left : feet.right) = support;
    return feet;
  }
  // Double support before step k: the feet are where step k finds them; after the last step,
  // on the final footprints.
  const auto k = static_cast<std::size_t>(phase.step);
  if (k >= plan.steps.size()) {
    feet.left.position = plan.final_left;
    feet.right.position = plan.final_right;
    return feet;
  }
  const Step& next = plan.steps[k];
  (next.swing == SupportSide::left ? feet.left : feet.right).position = next.swing_start;
  (next.support == SupportSide::left ? feet.left : feet.right).position = next.support_sole;
  return feet;
}

}  // namespace exorehab::gait
