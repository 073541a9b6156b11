// The nominal gait (docs/design.md, "Gait"): footsteps, a LIP-consistent CoM plan, swing-foot
// trajectories and a level pelvis, turned into the joint trajectory T(t) in R^12 by whole-body
// inverse kinematics on the model; and, per single-support phase, what the online planner
// (PlanRequest) and the virtual guide (docs/design.md, "Virtual guide") consume. Configuration-time
// code: allocates and throws; the queries marked O(1) are cheap enough for a controller's tick.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "exorehab/control/robot_model.hpp"
#include "exorehab/gait/com_plan.hpp"
#include "exorehab/gait/footstep_plan.hpp"
#include "exorehab/gait/gait_parameters.hpp"
#include "exorehab/gait/swing_foot.hpp"
#include "exorehab/guide/arc_length_path.hpp"
#include "exorehab/lip/pendulum.hpp"
#include "exorehab/lip/support_polygon.hpp"

namespace exorehab::gait {

/// Range of the 12 actuated joints, model order (left leg first) [rad].
struct JointLimits {
  Eigen::Matrix<double, 12, 1> lower = Eigen::Matrix<double, 12, 1>::Constant(-3.14);
  Eigen::Matrix<double, 12, 1> upper = Eigen::Matrix<double, 12, 1>::Constant(3.14);
};

/// Names of the 12 joints, model order: left_hip_flexion, ..., right_ankle_inversion.
const std::vector<std::string>& jointNames();

/// Index of the first joint of a leg among the 12 (left 0, right 6).
constexpr int legOffset(SupportSide side) noexcept {
  return side == SupportSide::left ? 0 : 6;
}

/// One single-support phase, as the planner and the virtual guide see it.
struct StepGait {
  int index = 0;
  SupportSide support = SupportSide::left;
  SupportSide swing = SupportSide::right;
  double take_off = 0.0;                                   ///< [s] from the start of the walk
  double touch_down = 0.0;                                 ///< [s]
  Eigen::Vector3d support_sole = Eigen::Vector3d::Zero();  ///< support-sole frame origin [m]
  /// The swing leg's joint path P(sigma) = T_sw o s^-1 over the phase, with L_max, s, s^-1 and
  /// the unit tangent (its nominal time runs from 0 at take-off).
  guide::ArcLengthPath swing_path;
  lip::PlanarState start;       ///< LIP state x_0 at take-off, support-sole frame [m, m/s]
  lip::PlanarState goal;        ///< nominal end-of-step state x_f at touch-down, same frame
  lip::SupportPolygon polygon;  ///< U: the support sole in its frame [m]
};

/// Quality figures of the inverse kinematics over the samples it solved (ik.stride).
struct IkStatistics {
  double max_task_error = 0.0;   ///< largest IK task error at a solved sample [m, rad]
  double max_com_error = 0.0;    ///< largest |model CoM - planned CoM| at a solved sample [m]
  int max_iterations = 0;        ///< most Gauss-Newton iterations a solve took
  double mean_iterations = 0.0;  ///< Gauss-Newton iterations per solve
};

/// The nominal gait, sampled at the parameters' rate.
class NominalGait {
 public:
  /// Builds the gait on `model` (a RobotModel: the controller's model), whose frames pelvis,
  /// left_sole and right_sole are used, from its standing configuration `standing_q` (19: the
  /// IK's first warm start and the source of the model's lateral spacing and CoM height).
  /// Every sample's IK must converge to parameters.ik.tolerance and every joint stay within
  /// `limits`; otherwise std::runtime_error names the time and the joint. Validates
  /// `parameters` (std::invalid_argument naming the key). Cost: one IK per sample (about
  /// 2 model updates each), ~0.5 s for the default 10-step walk.
  static NominalGait build(const GaitParameters& parameters, control::RobotModel& model,
                           const Eigen::VectorXd& standing_q, const JointLimits& limits);

  const GaitParameters& parameters() const noexcept { return parameters_; }
  const FootstepPlan& footsteps() const noexcept { return footsteps_; }
  const ComPlan& com() const noexcept { return com_; }
  const std::vector<StepGait>& steps() const noexcept { return steps_; }
  const IkStatistics& ikStatistics() const noexcept { return ik_statistics_; }
  const JointLimits& limits() const noexcept { return limits_; }

  double duration() const noexcept { return footsteps_.duration; }  ///< T_f [s]
  double samplePeriod() const noexcept { return period_; }          ///< [s]
  int sampleCount() const noexcept { return static_cast<int>(configurations_.cols()); }
  double sampleTime(int k) const noexcept { return k * period_; }                ///< [s]
  double lateralSpacing() const noexcept { return footsteps_.lateral_spacing; }  ///< [m]

  /// Sampled configurations q (19 x n) [m, -, rad] and velocities v (18 x n) [m/s, rad/s].
  const Eigen::MatrixXd& configurations() const noexcept { return configurations_; }
  const Eigen::MatrixXd& velocities() const noexcept { return velocities_; }

  /// T(t): the 12 joint angles at time t [s] (clamped), cubic Hermite between samples on the
  /// sampled angles and IK rates (C^1). O(1).
  Eigen::Matrix<double, 12, 1> joints(double time) const noexcept;

  /// T'(t) [rad/s]. O(1).
  Eigen::Matrix<double, 12, 1> jointVelocities(double time) const noexcept;

  /// The full configuration at time t: pelvis pose interpolated likewise (quaternion
  /// renormalised), joints as joints(). Allocates the returned vector.
  Eigen::VectorXd configuration(double time) const;

  /// Planned CoM (x, y from the plan, z = c_z) [m]. O(log #knots).
  Eigen::Vector3d plannedCom(double time) const noexcept;

  /// Planned feet (sole frames) [m]. O(log #phases).
  FeetState feet(double time) const noexcept;

  /// The single-support phase containing t, or nullptr in double support. O(log #phases).
  const StepGait* stepAt(double time) const noexcept;

 private:
  GaitParameters parameters_;
  FootstepPlan footsteps_;
  ComPlan com_;
  JointLimits limits_;
  double period_ = 0.0;
  Eigen::MatrixXd configurations_;
  Eigen::MatrixXd velocities_;
  std::vector<StepGait> steps_;
  IkStatistics ik_statistics_;
};

}  // namespace exorehab::gait
