#include "exorehab/control/state_estimator.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "exorehab/control/joint_names.hpp"

namespace exorehab::control {

EstimatorModel makeEstimatorModel(RobotModel& model, const Eigen::VectorXd& q) {
  EstimatorModel e;
  model.update(q, Eigen::VectorXd::Zero(model.velocitySize()));
  for (int s = 0; s < 2; ++s) {
    const std::string sole = sideName(static_cast<std::size_t>(s), "sole");
    const std::string sensor = sideName(static_cast<std::size_t>(s), "ft");
    e.sole_frame[s] = model.frameId(sole);
    const int ft = model.frameId(sensor);
    if (e.sole_frame[s] < 0 || ft < 0) {
      throw std::invalid_argument("estimator: the model needs frames " + sole + " and " + sensor);
    }
    e.sensor_height =
        (model.framePlacement(ft).position - model.framePlacement(e.sole_frame[s]).position).norm();
  }
  e.pelvis_frame = model.frameId("pelvis");
  if (e.pelvis_frame < 0) throw std::invalid_argument("estimator: the model needs frame pelvis");
  const int imu = model.frameId("imu");
  if (imu >= 0) {
    const FramePlacement pelvis = model.framePlacement(e.pelvis_frame);
    e.imu_position =
        pelvis.rotation.transpose() * (model.framePlacement(imu).position - pelvis.position);
  }
  return e;
}

EstimatorData makeEstimatorData(const RobotModel& model, Side side,
                                const Eigen::Vector3d& sole_position) {
  EstimatorData data;
  data.state.q = Eigen::VectorXd::Zero(model.configurationSize());
  data.state.q[3] = 1.0;
  data.state.v = Eigen::VectorXd::Zero(model.velocitySize());
  data.q_local = data.state.q;
  data.jacobian = Eigen::MatrixXd::Zero(6, model.velocitySize());
  data.com_jacobian = Eigen::MatrixXd::Zero(3, model.velocitySize());
  data.anchor = sole_position;
  data.anchor_side = side;
  return data;
}

void reanchor(EstimatorData& data, Side side) noexcept {
  data.anchor_side = side;
  data.anchor = data.state.sole[static_cast<int>(side)].position;
}

void learnImuTiltOffset(const Eigen::Matrix3d& sole_rotation, double dt, double time_constant,
                        double max_rate, Eigen::Quaterniond& imu_offset) noexcept {
  const Eigen::Quaterniond level =
      Eigen::Quaterniond::FromTwoVectors(sole_rotation.col(2), Eigen::Vector3d::UnitZ());
  const double angle = Eigen::AngleAxisd(level).angle();  // theta [rad]
  if (!(angle > 0.0)) return;
  const double step = std::min(dt / (time_constant + dt) * angle, max_rate * dt);
  imu_offset =
      (Eigen::Quaterniond::Identity().slerp(step / angle, level) * imu_offset).normalized();
}

namespace {

/// The pelvis attitude of this tick: the IMU's (times the learned tilt offset when on), through
/// the complementary filter when on (`filtering`: a previous estimate dt [s] ago).
Eigen::Quaterniond estimatedAttitude(const EstimatorModel& estimator, const SensorReadings& sensors,
                                     double dt, bool filtering,
                                     const EstimatorData& data) noexcept {
  Eigen::Quaterniond orientation = sensors.imu_orientation.normalized();
  if (estimator.imu_tilt_correction_time > 0.0) {
    orientation = (data.imu_offset * orientation).normalized();
  }
  if (estimator.imu_orientation_filter_time > 0.0 && filtering) {
    // Complementary filter: the previous attitude turned by the gyroscope over dt (body rates,
    // q+ = q exp(w dt / 2)), pulled toward the IMU's attitude by a = dt / (T + dt).
    const Eigen::Vector3d turn = sensors.imu_angular_velocity * dt;
    const double angle = turn.norm();
    const Eigen::Quaterniond increment =
        angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, turn / angle))
                    : Eigen::Quaterniond::Identity();
    const Eigen::Quaterniond predicted = (data.orientation * increment).normalized();
    const double blend = dt / (estimator.imu_orientation_filter_time + dt);
    orientation = predicted.slerp(blend, orientation).normalized();
  }
  return orientation;
}

/// Whether a CoP at `local` (sole frame) lies more than `margin` inside the sole [m].
bool insideSole(const Eigen::Vector3d& local, const lip::SupportPolygon& sole,
                double margin) noexcept {
  return local.x() > sole.x_min + margin && local.x() < sole.x_max - margin &&
         local.y() > sole.y_min + margin && local.y() < sole.y_max - margin;
}

/// The soles' placements, loads and CoPs, and the overall CoP, from the kinematics at the origin
/// shifted by `base_position` [m]; returns whether the anchor sole's CoP lies
/// imu_tilt_correction_margin inside it.
bool estimateSoles(const EstimatorModel& estimator, const RobotModel& model,
                   const SensorReadings& sensors, const Eigen::Vector3d& base_position, Side anchor,
                   EstimatedState& s) noexcept {
  double total = 0.0;
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  bool anchor_flat = false;  // the anchor sole's CoP well inside it (not rolling on an edge)
  for (int side = 0; side < 2; ++side) {
    s.sole[side] = model.framePlacement(estimator.sole_frame[side]);
    s.sole[side].position += base_position;
    const SoleWrench& w = sensors.sole[side];
    const double fz = w.force.z();
    s.normal_force[side] = fz;
    s.loaded[side] = fz > estimator.contact_force;
    if (fz > 1e-6) {
      const double h = estimator.sensor_height;
      const Eigen::Vector3d local((-w.torque.y() - h * w.force.x()) / fz,
                                  (w.torque.x() - h * w.force.y()) / fz, 0.0);
      const Eigen::Vector3d world = s.sole[side].position + s.sole[side].rotation * local;
      if (side == static_cast<int>(anchor)) {
        anchor_flat = insideSole(local, estimator.sole, estimator.imu_tilt_correction_margin);
      }
      s.sole_cop[side] = world.head<2>();
      weighted += fz * s.sole_cop[side];
      total += fz;
    } else {
      s.sole_cop[side] = s.sole[side].position.head<2>();
    }
  }
  if (total > 1e-6) s.cop = weighted / total;
  return anchor_flat;
}

}  // namespace

void levelSupportJoint(RobotModel& model, int sole_frame, int joint, Eigen::VectorXd& q,
                       Eigen::MatrixXd& jacobian) noexcept {
  const int coordinate = RobotModel::kBaseCoordinateCount + joint;
  const int column = RobotModel::kBaseVelocityCount + joint;
  for (int i = 0; i < kLevelingIterations; ++i) {
    model.updateKinematics(q);
    model.frameJacobian(sole_frame, jacobian);
    const Eigen::Vector3d normal = model.framePlacement(sole_frame).rotation.col(2);
    const Eigen::Vector3d gradient = Eigen::Vector3d(jacobian.block<3, 1>(3, column)).cross(normal);
    const double curvature = gradient.squaredNorm();
    if (!(curvature > kLevelingMinCurvature)) return;
    q[coordinate] -= gradient.dot(normal - Eigen::Vector3d::UnitZ()) / curvature;
  }
}

bool estimate(const EstimatorModel& estimator, RobotModel& model, const SensorReadings& sensors,
              EstimatorData& data) noexcept {
  const bool finite = sensors.joint_position.allFinite() && sensors.joint_velocity.allFinite() &&
                      sensors.imu_orientation.coeffs().allFinite() &&
                      sensors.imu_angular_velocity.allFinite() &&
                      sensors.sole[0].force.allFinite() && sensors.sole[0].torque.allFinite() &&
                      sensors.sole[1].force.allFinite() && sensors.sole[1].torque.allFinite() &&
                      sensors.imu_orientation.norm() > 0.5;
  EstimatedState& s = data.state;
  if (!finite) {
    s.valid = false;
    return false;
  }
  const double dt = sensors.time - data.last_time;
  const bool filtering = data.last_time >= 0.0 && dt > 0.0;
  const Eigen::Quaterniond orientation = estimatedAttitude(estimator, sensors, dt, filtering, data);
  data.orientation = orientation;
  // Kinematics with the pelvis at the origin: where the support sole is relative to it.
  Eigen::VectorXd& q = data.q_local;
  q.head<3>().setZero();
  q[3] = orientation.w();
  q[4] = orientation.x();
  q[5] = orientation.y();
  q[6] = orientation.z();
  q.tail<12>() = sensors.joint_position;
  s.v.segment<3>(3) = sensors.imu_angular_velocity;
  s.v.tail<12>() = sensors.joint_velocity;
  s.v.head<3>().setZero();
  const int anchor = estimator.sole_frame[static_cast<int>(data.anchor_side)];
  for (int side = 0; side < 2 && data.distrusted_joints != 0; ++side) {
    if (!s.loaded[side]) continue;  // the previous tick's contact: a sole on the ground is flat
    const int first = side * RobotModel::kLegJointCount;
    for (int j = first; j < first + RobotModel::kLegJointCount; ++j) {
      if ((data.distrusted_joints & (1U << j)) != 0) {
        levelSupportJoint(model, estimator.sole_frame[side], j, q, data.jacobian);
      }
    }
  }
  model.updateKinematics(q);
  const Eigen::Vector3d base_position = data.anchor - model.framePlacement(anchor).position;
  // Support sole at rest: its linear velocity J_lin v = v_base + J_lin[:, 3:] v[3:] = 0.
  model.frameJacobian(anchor, data.jacobian);
  s.v.head<3>().noalias() =
      -(data.jacobian.topRows<3>().rightCols(s.v.size() - 3) * s.v.tail(s.v.size() - 3));
  s.q = q;
  s.q.head<3>() = base_position;
  // A translation of the base moves every point by the same amount and changes no Jacobian:
  // the kinematics at the origin serve, shifted, for the estimated base position.
  s.com = model.centerOfMass() + base_position;
  model.centerOfMassJacobian(data.com_jacobian);
  data.raw_com_velocity.noalias() = data.com_jacobian * s.v;
  if (estimator.com_velocity_filter_time > 0.0 && filtering) {
    const double blend = dt / (estimator.com_velocity_filter_time + dt);
    s.com_velocity += blend * (data.raw_com_velocity - s.com_velocity);
  } else {
    s.com_velocity = data.raw_com_velocity;
  }
  data.last_time = sensors.time;
  const bool anchor_flat =
      estimateSoles(estimator, model, sensors, base_position, data.anchor_side, s);
  const int anchor_side = static_cast<int>(data.anchor_side);
  if (estimator.imu_tilt_correction_time > 0.0 && filtering && s.loaded[anchor_side] &&
      anchor_flat) {
    learnImuTiltOffset(s.sole[anchor_side].rotation, dt, estimator.imu_tilt_correction_time,
                       estimator.imu_tilt_correction_max_rate, data.imu_offset);
  }
  s.valid = true;
  return true;
}

}  // namespace exorehab::control
