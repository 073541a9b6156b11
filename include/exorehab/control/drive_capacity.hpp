// What the support leg's drives must deliver to carry the robot through each single support
// of the nominal gait (docs/safety.md, hazard drive_capacity): the quasi-static joint torques
// of the whole robot standing on one sole, from the controller's own robot model.
// Configuration time: the safety monitor compares them, every tick, with the torque limits the
// drives report (SensorReadings::joint_torque_limit).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "exorehab/control/robot_model.hpp"
#include "exorehab/control/walk_reference.hpp"

namespace exorehab::control {

/// Joint torques [N m] (12, the joints' order) that hold configuration q (19) at rest on the one
/// sole frame `sole_frame`, with gravity only:
///   g(q) = S^T tau + J_c(q)^T w,
/// the base rows giving the sole's wrench w = J_c,base^-T g_base (6 x 6: force at the sole frame
/// and torque about it, world-aligned [N, N m]) and the joint rows tau = g_joints - J_c,joints^T w.
/// The support leg's entries are what its drives must deliver; the other leg's hold its own
/// weight. Updates `robot` at (q, 0). Cost: one update, one Jacobian, one Newton-Euler pass and
/// a 6 x 6 solve. Allocates (configuration time).
Eigen::Matrix<double, 12, 1> staticSupportTorques(RobotModel& robot, const Eigen::VectorXd& q,
                                                  int sole_frame);

/// For each step of `reference`: max over its single support (samples `stride` apart [s], and
/// its last) of |tau_j| from staticSupportTorques() for the support leg's six joints, zero for
/// the swing leg's [N m]. The configuration at a sample is the reference's pelvis position and
/// joint angles with the pelvis orientation of `initial_q` (the gait keeps the pelvis upright).
/// `sole_frame`: the left and right sole frames. Updates `robot`; allocates.
std::vector<Eigen::Matrix<double, 12, 1>> supportTorqueNeeds(RobotModel& robot,
                                                             const WalkReference& reference,
                                                             const Eigen::VectorXd& initial_q,
                                                             const std::array<int, 2>& sole_frame,
                                                             double stride);

}  // namespace exorehab::control
