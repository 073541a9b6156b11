#include "exorehab/control/drive_capacity.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace exorehab::control {

namespace {

constexpr int kBaseCoordinates = RobotModel::kBaseCoordinateCount;
constexpr int kBaseVelocities = RobotModel::kBaseVelocityCount;
constexpr int kJoints = RobotModel::kJointCount;
constexpr int kLegJoints = RobotModel::kLegJointCount;

/// The configuration of the nominal gait at sample `k`: pelvis position and joints of the
/// reference, pelvis orientation of `initial_q`.
Eigen::VectorXd sampleConfiguration(const WalkReference& reference,
                                    const Eigen::VectorXd& initial_q, int k) {
  Eigen::VectorXd q = initial_q;
  q.head<3>() = reference.pelvis.col(k);
  q.segment<kJoints>(kBaseCoordinates) = reference.joints.col(k);
  return q;
}

}  // namespace

Eigen::Matrix<double, 12, 1> staticSupportTorques(RobotModel& robot, const Eigen::VectorXd& q,
                                                  int sole_frame) {
  const int nv = robot.velocitySize();
  robot.update(q, Eigen::VectorXd::Zero(nv));
  Eigen::VectorXd gravity(nv);
  robot.nonlinearEffects(gravity);  // h(q, 0) = g(q)
  Eigen::MatrixXd jacobian(RobotModel::kFrameRowCount, nv);
  robot.frameJacobian(sole_frame, jacobian);
  const Eigen::Matrix<double, 6, 6> base_jacobian = jacobian.leftCols<kBaseVelocities>();
  const Eigen::Matrix<double, 6, 1> wrench =
      base_jacobian.transpose().partialPivLu().solve(gravity.head<kBaseVelocities>());
  return gravity.segment<kJoints>(kBaseVelocities) -
         jacobian.rightCols<kJoints>().transpose() * wrench;
}

std::vector<Eigen::Matrix<double, 12, 1>> supportTorqueNeeds(RobotModel& robot,
                                                             const WalkReference& reference,
                                                             const Eigen::VectorXd& initial_q,
                                                             const std::array<int, 2>& sole_frame,
                                                             double stride) {
  std::vector<Eigen::Matrix<double, 12, 1>> needs;
  needs.reserve(reference.steps.size());
  const int last_sample = static_cast<int>(reference.joints.cols()) - 1;
  const int samples_apart = std::max(1, static_cast<int>(std::lround(stride / reference.period)));
  for (const ReferenceStep& step : reference.steps) {
    const int side = static_cast<int>(step.support);
    const int first =
        std::clamp(static_cast<int>(std::lround(step.take_off / reference.period)), 0, last_sample);
    const int last = std::clamp(static_cast<int>(std::lround(step.touch_down / reference.period)),
                                first, last_sample);
    Eigen::Matrix<double, 12, 1> need = Eigen::Matrix<double, 12, 1>::Zero();
    for (int k = first;; k = std::min(k + samples_apart, last)) {
      const Eigen::Matrix<double, 12, 1> torques = staticSupportTorques(
          robot, sampleConfiguration(reference, initial_q, k), sole_frame[side]);
      need.segment<kLegJoints>(side * kLegJoints) =
          need.segment<kLegJoints>(side * kLegJoints)
              .cwiseMax(torques.segment<kLegJoints>(side * kLegJoints).cwiseAbs());
      if (k == last) break;
    }
    needs.push_back(need);
  }
  return needs;
}

}  // namespace exorehab::control
