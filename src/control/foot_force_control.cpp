#include "exorehab/control/foot_force_control.hpp"

#include <Eigen/Geometry>
#include <algorithm>

#include "exorehab/control/support_hull.hpp"

namespace exorehab::control {
namespace {

/// x' = rate - x / T_l over one period, saturated at +-limit (explicit Euler).
double leakyStep(double x, double rate, double leak_time, double period, double limit) noexcept {
  const double next = x + period * (rate - x / leak_time);
  return std::clamp(next, -limit, limit);
}

}  // namespace

void updateFootForceControl(const FootForceControlConfig& config, double period,
                            const FootForceInput& input, FootForceState& state) noexcept {
  const EstimatedState& s = input.estimate;
  double height_rate = 0.0;
  if (input.double_support) {  // both soles are down: an unloaded one is pushed to its share
    // dz' = -K_f [ (2 s_L - 1) F - (F_L - F_R) ].
    const double total = s.normal_force[0] + s.normal_force[1];
    const double wanted = (2.0 * input.left_share - 1.0) * total;
    const double measured = s.normal_force[0] - s.normal_force[1];
    height_rate = -config.force_difference_admittance * (wanted - measured);
  }
  state.height_difference = leakyStep(state.height_difference, height_rate, config.leak_time,
                                      period, config.max_height_difference);
  for (int side = 0; side < 2; ++side) {
    Eigen::Vector2d tilt_rate = Eigen::Vector2d::Zero();
    if (input.double_support && input.tilt_soles && s.loaded[side]) {
      // theta' = K_c F_i (e_y -> -roll, e_x -> +pitch), e = R_i^T (p_i* - p_i).
      const FramePlacement& hold = input.soles[side];
      const Eigen::Vector2d target = footForceCopTarget(config, input, static_cast<Side>(side));
      const Eigen::Vector3d world_error(target.x() - s.sole_cop[side].x(),
                                        target.y() - s.sole_cop[side].y(), 0.0);
      const Eigen::Vector3d error = hold.rotation.transpose() * world_error;
      const double gain = config.cop_admittance * s.normal_force[side];
      tilt_rate = gain * Eigen::Vector2d(-error.y(), error.x());
    }
    for (int axis = 0; axis < 2; ++axis) {
      state.tilt[side][axis] = leakyStep(state.tilt[side][axis], tilt_rate[axis], config.leak_time,
                                         period, config.max_tilt);
    }
  }
}

Eigen::Vector2d footForceCopTarget(const FootForceControlConfig& config,
                                   const FootForceInput& input, Side side) noexcept {
  const FramePlacement& hold = input.soles[static_cast<int>(side)];
  Eigen::Vector2d target = input.cop_command;
  if (config.cop_from_weight_split) {
    // p_i* = c_i + (u_d - s_L c_L - s_R c_R): the sole centres at their holds.
    const Eigen::Vector2d left = soleCentre(input.sole, input.soles[0]);
    const Eigen::Vector2d right = soleCentre(input.sole, input.soles[1]);
    const Eigen::Vector2d shared = input.left_share * left + (1.0 - input.left_share) * right;
    target = (side == Side::left ? left : right) + (input.cop_command - shared);
  }
  return clampToPolygon(target, placedSole(input.sole, hold.position, input.margin));
}

FramePlacement adjustedSole(const FramePlacement& held, Side side,
                            const FootForceState& state) noexcept {
  FramePlacement adjusted = held;
  const double half = 0.5 * state.height_difference;
  adjusted.position.z() += side == Side::left ? half : -half;
  const Eigen::Vector2d& tilt = state.tilt[static_cast<int>(side)];
  adjusted.rotation = held.rotation * (Eigen::AngleAxisd(tilt.x(), Eigen::Vector3d::UnitX()) *
                                       Eigen::AngleAxisd(tilt.y(), Eigen::Vector3d::UnitY()))
                                          .toRotationMatrix();
  return adjusted;
}

}  // namespace exorehab::control
