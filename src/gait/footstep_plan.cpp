// Footsteps and phase timeline of a straight walk.
#include "exorehab/gait/footstep_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "exorehab/control/joint_names.hpp"

namespace exorehab::gait {

const char* toString(SupportSide side) noexcept {
  return control::kSideNames[side == SupportSide::left ? 0 : 1].data();  // NUL-terminated
}

const GaitPhase& FootstepPlan::phaseAt(double time) const noexcept {
  // First phase whose end is after `time`; the last phase for times at or beyond the end.
  const auto it = std::upper_bound(phases.begin(), phases.end(), time,
                                   [](double t, const GaitPhase& phase) { return t < phase.end; });
  return it == phases.end() ? phases.back() : *it;
}

FootstepPlan planFootsteps(const GaitParameters& parameters, double lateral_spacing) {
  if (!(lateral_spacing > 0.0) || !std::isfinite(lateral_spacing)) {
    throw std::invalid_argument("gait parameter 'footsteps.lateral_spacing': " +
                                std::to_string(lateral_spacing) + " m must be positive");
  }
  const auto& timing = parameters.timing;
  const int n = parameters.footsteps.steps;
  const double length = parameters.footsteps.step_length;

  FootstepPlan plan;
  plan.lateral_spacing = lateral_spacing;
  plan.initial_left = {0.0, 0.5 * lateral_spacing, 0.0};
  plan.initial_right = {0.0, -0.5 * lateral_spacing, 0.0};

  Eigen::Vector3d left = plan.initial_left;
  Eigen::Vector3d right = plan.initial_right;
  SupportSide swing = parameters.footsteps.first_swing;
  // Phase boundaries fall on samples: count samples, and convert each boundary once.
  const double rate = timing.sample_rate;
  const auto samples = [rate](double duration) { return std::lround(duration * rate); };
  long count = 0;
  const auto advance = [&count, rate](long by) {
    count += by;
    return static_cast<double>(count) / rate;
  };
  double t = 0.0;
  plan.phases.push_back({PhaseKind::double_support, t, advance(samples(timing.initial_transfer)), 0,
                         opposite(swing)});
  t = plan.phases.back().end;
  for (int k = 0; k < n; ++k) {
    Step step;
    step.index = k;
    step.swing = swing;
    step.support = opposite(swing);
    Eigen::Vector3d& swing_foot = swing == SupportSide::left ? left : right;
    const Eigen::Vector3d& support_foot = swing == SupportSide::left ? right : left;
    step.support_sole = support_foot;
    step.swing_start = swing_foot;
    const double landing_x = k + 1 < n ? (k + 1) * length : support_foot.x();
    step.swing_end = {landing_x, swing_foot.y(), 0.0};
    step.take_off = t;
    step.touch_down = advance(samples(timing.single_support));
    plan.phases.push_back({PhaseKind::single_support, t, step.touch_down, k, step.support});
    t = step.touch_down;
    swing_foot = step.swing_end;
    plan.steps.push_back(step);
    if (k + 1 < n) {
      plan.phases.push_back(
          {PhaseKind::double_support, t, advance(samples(timing.double_support)), k + 1, swing});
      t = plan.phases.back().end;
    }
    swing = opposite(swing);
  }
  plan.phases.push_back({PhaseKind::double_support, t, advance(samples(timing.final_transfer)), n,
                         plan.steps.back().support});
  t = plan.phases.back().end;
  plan.final_left = left;
  plan.final_right = right;
  plan.duration = t;
  return plan;
}

}  // namespace exorehab::gait
