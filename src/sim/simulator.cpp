#include "exorehab/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "exorehab/control/joint_names.hpp"

namespace exorehab::sim {

const char* toString(FallReason reason) noexcept {
  switch (reason) {
    case FallReason::none:
      return "none";
    case FallReason::pelvis_low:
      return "pelvis_low";
    case FallReason::pelvis_tilted:
      return "pelvis_tilted";
    case FallReason::body_on_ground:
      return "body_on_ground";
  }
  return "none";
}

const char* toString(PractitionerMode mode) noexcept {
  switch (mode) {
    case PractitionerMode::tipping:
      return "tipping";
    case PractitionerMode::nominal_path:
      return "nominal_path";
  }
  return "tipping";
}

const char* toString(PatientBehaviour behaviour) noexcept {
  switch (behaviour) {
    case PatientBehaviour::insistent:
      return "insistent";
    case PatientBehaviour::adaptive:
      return "adaptive";
  }
  return "insistent";
}

const char* toString(EffortVariation variation) noexcept {
  switch (variation) {
    case EffortVariation::constant:
      return "constant";
    case EffortVariation::ramp:
      return "ramp";
    case EffortVariation::random_walk:
      return "random_walk";
  }
  return "constant";
}

bool tippingHelpForce(const PractitionerHelp& help, const TippingState& state,
                      Eigen::Vector3d& force) noexcept {
  force.setZero();
  const double cos_threshold = std::cos(help.tilt_threshold_deg * std::numbers::pi / 180.0);
  bool tipping = state.pelvis_cos_tilt < cos_threshold;
  const double height = state.com.z();  // above the ground plane z = 0 [m]
  if (!(height > 0.0) || !(state.gravity > 0.0)) {
    tipping = true;
  } else {
    const double omega = std::sqrt(state.gravity / height);  // [rad/s]
    const Eigen::Vector2d dcm = state.com.head<2>() + state.com_velocity.head<2>() / omega;
    const GroundRectangle& u = state.support;
    const double dx = std::max({u.x_min - dcm.x(), 0.0, dcm.x() - u.x_max});
    const double dy = std::max({u.y_min - dcm.y(), 0.0, dcm.y() - u.y_max});
    tipping = tipping || std::hypot(dx, dy) > help.dcm_margin;
  }
  if (!tipping) return false;
  const Eigen::Vector2d centre(0.5 * (state.support.x_min + state.support.x_max),
                               0.5 * (state.support.y_min + state.support.y_max));
  Eigen::Vector2d pull = help.stiffness * (centre - state.pelvis_position.head<2>()) -
                         help.damping * state.pelvis_velocity.head<2>();
  const double norm = pull.norm();
  if (norm > help.force_cap) pull *= help.force_cap / norm;
  force.head<2>() = pull;
  return true;
}

namespace {

/// Mixed into the noise seed for the drives' torque readings' generator, so that their stream
/// is unrelated to the other sensors' and to the fault injector's (which mixes in another).
constexpr std::uint64_t kTorqueNoiseStream = 0xD1B54A32D192ED03ULL;

int requireId(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("simulator: the model has no '" + name + "'");
  return id;
}

/// Refuses fault settings the plant cannot apply (configuration time; the YAML reader names the
/// key, this guards the structs built in code).
void checkFaults(const SimulatorFaults& faults, int actuators) {
  const SensorFaults& s = faults.sensors;
  const auto joint_ok = [&](int j) { return j >= -1 && j < 12 && j < actuators; };
  if (s.force_dropout.side < -1 || s.force_dropout.side > 1) {
    throw std::invalid_argument("simulator: faults.sensors.force_dropout.side must be -1, 0 or 1");
  }
  if (!joint_ok(s.encoder.joint) || !joint_ok(faults.actuators.torque_limit.joint) ||
      !joint_ok(faults.actuators.torque_loss.joint)) {
    throw std::invalid_argument("simulator: a fault's joint index must be -1 (none) or 0 to 11");
  }
  if (s.latency_ticks < 0 || s.latency_ticks > kMaxLatencyTicks) {
    throw std::invalid_argument("simulator: faults.sensors.latency_ticks must be in [0, 3]");
  }
  if (!(s.drop_probability >= 0.0 && s.drop_probability <= 1.0)) {
    throw std::invalid_argument("simulator: faults.sensors.drop_probability must be in [0, 1]");
  }
  const double fraction = faults.actuators.torque_limit.fraction;
  if (!(fraction >= 0.0 && fraction <= 1.0)) {
    throw std::invalid_argument(
        "simulator: faults.actuators.torque_limit.fraction must be in "
        "[0, 1]");
  }
}

}  // namespace

Simulator::Simulator(const model::ModelParameters& plant, const SimulatorConfig& config)
    : Simulator(plant,
                model::loadMjcfString(withGroundFaults(
                    model::generateMjcf(plant, model::ModelUse::simulation), config.faults.ground)),
                config) {}

Simulator::Simulator(const model::ModelParameters& plant, model::MjModelPtr compiled,
                     const SimulatorConfig& config)
    : config_(config),
      noise_(config.noise.seed),
      torque_noise_(config.noise.seed ^ kTorqueNoiseStream),
      sensor_faults_(config.faults.sensors, config.noise.seed) {
  (void)plant;
  if (!(config.control_period > 0.0)) {
    throw std::invalid_argument("simulator: control_period must be > 0 [s]");
  }
  if (!compiled) throw std::invalid_argument("simulator: no compiled model");
  model_ = std::move(compiled);
  data_.reset(mj_makeData(model_.get()));
  const double ratio = config.control_period / model_->opt.timestep;
  substeps_ = static_cast<int>(std::lround(ratio));
  if (substeps_ < 1 || std::abs(ratio - substeps_) > 1e-9 * ratio) {
    throw std::invalid_argument("simulator: control_period " +
                                std::to_string(config.control_period) +
                                " s is not a multiple of the physics timestep " +
                                std::to_string(model_->opt.timestep) + " s");
  }
  if (!(config.practitioner.force_cap >= 0.0)) {
    throw std::invalid_argument("simulator: practitioner force_cap must be >= 0 [N]");
  }
  if (!(config.practitioner.tilt_threshold_deg >= 0.0 &&
        config.practitioner.tilt_threshold_deg <= 90.0)) {
    throw std::invalid_argument("simulator: practitioner tilt_threshold_deg must be in [0, 90]");
  }
  if (!(config.practitioner.dcm_margin >= 0.0) || !std::isfinite(config.practitioner.dcm_margin)) {
    throw std::invalid_argument("simulator: practitioner dcm_margin must be finite and >= 0 [m]");
  }
  const model::SoleParameters& sole = plant.exo.sole;
  sole_back_ = sole.back;
  sole_front_ = sole.length - sole.back;
  sole_half_width_ = 0.5 * sole.width;
  const mjModel* m = model_.get();
  pelvis_body_ = requireId(m, mjOBJ_BODY, "pelvis");
  pelvis_handle_site_ = requireId(m, mjOBJ_SITE, "pelvis_handle");
  floor_geom_ = requireId(m, mjOBJ_GEOM, "floor");
  bump_geom_ = mj_name2id(m, mjOBJ_GEOM, kBumpGeomName);  // -1 without a bump
  checkFaults(config.faults, m->nu);
  for (int s = 0; s < 2; ++s) {
    const std::string side(control::kSideNames[static_cast<std::size_t>(s)]);
    sole_geom_[s] = requireId(m, mjOBJ_GEOM, side + "_sole_plate");
    sole_site_[s] = requireId(m, mjOBJ_SITE, side + "_sole");
    force_sensor_[s] = m->sensor_adr[requireId(m, mjOBJ_SENSOR, side + "_ft_force")];
    torque_sensor_[s] = m->sensor_adr[requireId(m, mjOBJ_SENSOR, side + "_ft_torque")];
    for (int j = 0; j < 6; ++j) {
      const std::string joint = control::jointName(static_cast<std::size_t>(6 * s + j));
      joint_pos_sensor_[6 * s + j] = m->sensor_adr[requireId(m, mjOBJ_SENSOR, joint + "_pos")];
      joint_vel_sensor_[6 * s + j] = m->sensor_adr[requireId(m, mjOBJ_SENSOR, joint + "_vel")];
    }
  }
  imu_quat_sensor_ = m->sensor_adr[requireId(m, mjOBJ_SENSOR, "imu_quat")];
  imu_gyro_sensor_ = m->sensor_adr[requireId(m, mjOBJ_SENSOR, "imu_gyro")];
  imu_accel_sensor_ = m->sensor_adr[requireId(m, mjOBJ_SENSOR, "imu_accel")];
  truth_.q.setZero(m->nq);
  truth_.v.setZero(m->nv);
  if (m->nkey > 0) {
    mj_resetDataKeyframe(m, data_.get(), 0);
  }
  reset(Eigen::Map<const Eigen::VectorXd>(data_->qpos, m->nq), Eigen::VectorXd::Zero(m->nv));
}

void Simulator::reset(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const mjModel* m = model_.get();
  if (q.size() != m->nq || v.size() != m->nv) {
    throw std::invalid_argument("simulator: reset expects q of size " + std::to_string(m->nq) +
                                " and v of size " + std::to_string(m->nv));
  }
  mj_resetData(m, data_.get());
  Eigen::Map<Eigen::VectorXd>(data_->qpos, m->nq) = q;
  Eigen::Map<Eigen::VectorXd>(data_->qvel, m->nv) = v;
  mj_forward(m, data_.get());  // everything, acceleration-stage sensors included
  nominal_pelvis_height_ = data_->xpos[3 * pelvis_body_ + 2];
  exo_torque_.setZero();
  patient_torque_.setZero();
  push_force_.setZero();
  practitioner_position_ = Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * pelvis_body_);
  practitioner_velocity_.setZero();
  truth_.practitioner_force.setZero();
  truth_.practitioner_acting = false;
  sensor_faults_.reset();
  load_ = PlantLoad{};
  updateLoad();
  readSensors();
  updateTruth();
  fall_ = checkFall();
}

std::string plantOverflowMessage(const PlantLoad& load) {
  return "plant: MuJoCo's contact or constraint buffer was full (up to " +
         std::to_string(load.max_contacts) + " contacts and " +
         std::to_string(load.max_constraint_rows) +
         " constraint rows in one step), so contacts were dropped and the walk's physics is "
         "invalid: raise simulation.nconmax / simulation.njmax in the model configuration";
}

void Simulator::updateLoad() noexcept {
  const mjData* d = data_.get();
  load_.max_contacts = std::max(load_.max_contacts, d->ncon);
  load_.max_constraint_rows = std::max(load_.max_constraint_rows, d->nefc);
  // MuJoCo counts each warning since mj_resetData; a full buffer drops what did not fit.
  load_.overflowed =
      d->warning[mjWARN_CONTACTFULL].number > 0 || d->warning[mjWARN_CNSTRFULL].number > 0;
}

Eigen::VectorXd Simulator::placedOnGround(const Eigen::VectorXd& q) {
  const mjModel* m = model_.get();
  if (q.size() != m->nq) throw std::invalid_argument("simulator: q must have nq entries");
  Eigen::VectorXd placed = q;
  const GroundFaults& ground = config_.faults.ground;
  if (ground.slope_pitch_deg != 0.0 || ground.slope_roll_deg != 0.0) {
    // Standing on the slope: the whole robot turned with the floor about the point between its
    // soles, so that both soles lie flat on it (as a patient is set on a slope, not dropped).
    Eigen::Map<Eigen::VectorXd>(data_->qpos, m->nq) = q;
    mj_kinematics(m, data_.get());
    const Eigen::Vector3d pivot =
        0.5 * (Eigen::Map<const Eigen::Vector3d>(data_->site_xpos + 3 * sole_site_[0]) +
               Eigen::Map<const Eigen::Vector3d>(data_->site_xpos + 3 * sole_site_[1]));
    const Eigen::Matrix3d tilt = floorRotation(ground);
    placed.head<3>() = pivot + tilt * (q.head<3>() - pivot);
    const Eigen::Quaterniond base(q[3], q[4], q[5], q[6]);
    const Eigen::Quaterniond turned = (Eigen::Quaterniond(tilt) * base).normalized();
    placed.segment<4>(3) << turned.w(), turned.x(), turned.y(), turned.z();
  }
  Eigen::Map<Eigen::VectorXd>(data_->qpos, m->nq) = placed;
  mj_kinematics(m, data_.get());
  double lowest = std::numeric_limits<double>::infinity();
  for (int side = 0; side < 2; ++side) {
    const double* site = data_->site_xpos + 3 * sole_site_[side];
    lowest = std::min(lowest, site[2] - groundHeight(ground, site[0], site[1]));
  }
  placed[2] -= lowest;
  return placed;
}

void Simulator::setExoskeletonTorques(const Eigen::Matrix<double, 12, 1>& torque) noexcept {
  exo_torque_ = torque;
}

void Simulator::setPatientTorques(const Eigen::Matrix<double, 12, 1>& torque) noexcept {
  patient_torque_ = torque;
}

void Simulator::setPractitionerTarget(const Eigen::Vector3d& position,
                                      const Eigen::Vector3d& velocity) noexcept {
  practitioner_position_ = position;
  practitioner_velocity_ = velocity;
}

double Simulator::time() const noexcept {
  return data_->time;
}

void Simulator::step() noexcept {
  // The state is always left after mj_step1 (positions, velocities and their sensors current),
  // so one step is: efforts, mj_step2 (forces, acceleration-stage sensors such as the sole
  // force/torque and the accelerometer, integration), mj_step1 of the new state. No extra
  // mj_forward: the acceleration-stage readings are those of the step just taken.
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  for (int sub = 0; sub < substeps_; ++sub) {
    for (int i = 0; i < 12 && i < m->nu; ++i) {
      d->ctrl[i] = appliedTorque(i);
    }
    for (int i = 0; i < m->nv; ++i) d->qfrc_applied[i] = 0.0;
    for (int i = 0; i < 12; ++i) {
      d->qfrc_applied[6 + i] = std::isfinite(patient_torque_[i]) ? patient_torque_[i] : 0.0;
    }
    // External forces on the pelvis: practitioner (horizontal, saturated) and pushes.
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    truth_.practitioner_force = practitionerForce(truth_.practitioner_acting);
    force += truth_.practitioner_force;
    for (const Push& push : config_.pushes) {
      if (d->time >= push.start_time && d->time < push.start_time + push.duration) {
        force += push.force;
      }
    }
    force += push_force_;
    applyAtPelvisHandle(force);
    mj_step2(m, d);
    mj_step1(m, d);
    updateLoad();
  }
  readSensors();
  updateTruth();
  fall_ = checkFall();
}

void Simulator::applyAtPelvisHandle(const Eigen::Vector3d& force) noexcept {
  // xfrc_applied acts at the body's CoM: a force F at point p adds the torque (p - c) x F.
  mjData* d = data_.get();
  const Eigen::Map<const Eigen::Vector3d> handle(d->site_xpos + 3 * pelvis_handle_site_);
  const Eigen::Map<const Eigen::Vector3d> com(d->xipos + 3 * pelvis_body_);
  Eigen::Map<Eigen::Matrix<double, 6, 1>> wrench(d->xfrc_applied + 6 * pelvis_body_);
  wrench.head<3>() = force;
  wrench.tail<3>() = (handle - com).cross(force);
}

double Simulator::appliedTorque(int i) const noexcept {
  const double command = std::isfinite(exo_torque_[i]) ? exo_torque_[i] : 0.0;
  const ActuatorFaults& faults = config_.faults.actuators;
  if (!faults.any()) return command;
  return faultyTorque(faults, i, data_->time, command, model_->actuator_ctrlrange[2 * i + 1]);
}

Eigen::Vector3d Simulator::practitionerForce(bool& acting) const noexcept {
  acting = false;
  const PractitionerHelp& help = config_.practitioner;
  if (!help.enabled) return Eigen::Vector3d::Zero();
  const mjData* d = data_.get();
  const Eigen::Map<const Eigen::Vector3d> position(d->xpos + 3 * pelvis_body_);
  const Eigen::Map<const Eigen::Vector3d> velocity(d->qvel);  // free joint: world linear
  if (help.mode == PractitionerMode::nominal_path) {
    Eigen::Vector3d force = help.stiffness * (practitioner_position_ - position) +
                            help.damping * (practitioner_velocity_ - velocity);
    force.z() = 0.0;
    const double norm = force.norm();
    if (norm > help.force_cap) force *= help.force_cap / norm;
    acting = true;
    return force;
  }
  TippingState state;
  state.pelvis_cos_tilt = d->xmat[9 * pelvis_body_ + 8];  // pelvis z axis . world z
  state.com = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * pelvis_body_);
  state.com_velocity = comVelocity();
  state.gravity = std::abs(model_->opt.gravity[2]);
  state.support = supportRectangle(soleContacts());
  state.pelvis_position = position;
  state.pelvis_velocity = velocity;
  Eigen::Vector3d force;
  acting = tippingHelpForce(help, state, force);
  return force;
}

GroundRectangle Simulator::supportRectangle(const std::array<bool, 2>& contact) const noexcept {
  const mjData* d = data_.get();
  const bool any = contact[0] || contact[1];
  constexpr double kInf = std::numeric_limits<double>::infinity();
  GroundRectangle r{kInf, -kInf, kInf, -kInf};
  const double along[2] = {-sole_back_, sole_front_};
  const double across[2] = {-sole_half_width_, sole_half_width_};
  for (int s = 0; s < 2; ++s) {
    if (any && !contact[static_cast<std::size_t>(s)]) continue;
    const double* origin = d->site_xpos + 3 * sole_site_[s];
    const double* rotation = d->site_xmat + 9 * sole_site_[s];  // row-major, sole to world
    for (const double x : along) {
      for (const double y : across) {
        const double wx = origin[0] + rotation[0] * x + rotation[1] * y;
        const double wy = origin[1] + rotation[3] * x + rotation[4] * y;
        r.x_min = std::min(r.x_min, wx);
        r.x_max = std::max(r.x_max, wx);
        r.y_min = std::min(r.y_min, wy);
        r.y_max = std::max(r.y_max, wy);
      }
    }
  }
  return r;
}

void Simulator::readSensors() noexcept {
  const mjData* d = data_.get();
  const SensorNoise& noise = config_.noise;
  control::SensorReadings& r = readings_;
  r.time = d->time;
  for (int i = 0; i < 12; ++i) {
    r.joint_position[i] = d->sensordata[joint_pos_sensor_[i]] + gaussian(noise.joint_position);
    r.joint_velocity[i] = d->sensordata[joint_vel_sensor_[i]] + gaussian(noise.joint_velocity);
  }
  const double* q = d->sensordata + imu_quat_sensor_;
  Eigen::Quaterniond orientation(q[0], q[1], q[2], q[3]);
  if (noise.imu_orientation > 0.0) {
    const Eigen::Vector3d tilt(gaussian(noise.imu_orientation), gaussian(noise.imu_orientation),
                               gaussian(noise.imu_orientation));
    orientation = orientation *
                  Eigen::Quaterniond(Eigen::AngleAxisd(
                      tilt.norm(), tilt.norm() > 0 ? tilt.normalized() : Eigen::Vector3d::UnitZ()));
  }
  r.imu_orientation = orientation.normalized();
  for (int i = 0; i < 3; ++i) {
    r.imu_angular_velocity[i] =
        d->sensordata[imu_gyro_sensor_ + i] + gaussian(noise.imu_angular_velocity);
    r.imu_linear_acceleration[i] =
        d->sensordata[imu_accel_sensor_ + i] + gaussian(noise.imu_linear_acceleration);
  }
  // MuJoCo's force/torque sensors give the wrench the child body (the sole plate, which holds
  // the site) receives from its parent (the foot); the wrench the sole exerts on the foot is
  // its opposite.
  for (int s = 0; s < 2; ++s) {
    for (int i = 0; i < 3; ++i) {
      r.sole[s].force[i] = -d->sensordata[force_sensor_[s] + i] + gaussian(noise.force);
      r.sole[s].torque[i] = -d->sensordata[torque_sensor_[s] + i] + gaussian(noise.torque);
    }
  }
  // What each drive delivered over the step just taken: MuJoCo's actuator force (gear 1, after
  // the ctrlrange clamp and the actuator faults).
  for (int i = 0; i < 12; ++i) {
    const double delivered = i < model_->nu ? d->actuator_force[i] : 0.0;
    r.joint_torque[i] = delivered + torque_noise_.scaled(noise.joint_torque);
    r.joint_torque_limit[i] = i < model_->nu
                                  ? reportedTorqueLimit(config_.faults.actuators, i,
                                                        model_->actuator_ctrlrange[2 * i + 1])
                                  : std::numeric_limits<double>::infinity();
  }
  sensor_faults_.apply(r);
}

void Simulator::updateTruth() noexcept {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  truth_.time = d->time;
  truth_.q = Eigen::Map<const Eigen::VectorXd>(d->qpos, m->nq);
  truth_.v = Eigen::Map<const Eigen::VectorXd>(d->qvel, m->nv);
  truth_.com = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * pelvis_body_);
  truth_.com_velocity = comVelocity();
  for (int s = 0; s < 2; ++s) {
    truth_.sole_position[s] = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * sole_site_[s]);
  }
  truth_.sole_contact = soleContacts();
}

Eigen::Vector3d Simulator::comVelocity() const noexcept {
  // Subtree linear momentum / mass (cvel-based, from mj_subtreeVel's inputs).
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  double mass = 0.0;
  Eigen::Vector3d momentum = Eigen::Vector3d::Zero();
  for (int b = 1; b < m->nbody; ++b) {
    // Linear velocity of body b's CoM in the world: cvel is (angular, linear) at subtree_com of
    // the root, expressed in the world frame.
    const Eigen::Map<const Eigen::Vector3d> angular(d->cvel + 6 * b);
    const Eigen::Map<const Eigen::Vector3d> linear(d->cvel + 6 * b + 3);
    const Eigen::Map<const Eigen::Vector3d> body_com(d->xipos + 3 * b);
    const Eigen::Map<const Eigen::Vector3d> reference(d->subtree_com + 3 * m->body_rootid[b]);
    const Eigen::Vector3d velocity = linear + angular.cross(body_com - reference);
    momentum += m->body_mass[b] * velocity;
    mass += m->body_mass[b];
  }
  return mass > 0.0 ? Eigen::Vector3d(momentum / mass) : Eigen::Vector3d::Zero();
}

std::array<bool, 2> Simulator::soleContacts() const noexcept {
  const mjData* d = data_.get();
  std::array<bool, 2> touching{false, false};
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    for (int s = 0; s < 2; ++s) {
      if ((contact.geom1 == sole_geom_[s] && isGround(contact.geom2)) ||
          (contact.geom2 == sole_geom_[s] && isGround(contact.geom1))) {
        touching[static_cast<std::size_t>(s)] = true;
      }
    }
  }
  return touching;
}

FallReason Simulator::checkFall() const noexcept {
  const mjData* d = data_.get();
  const double height = d->xpos[3 * pelvis_body_ + 2];
  if (height < config_.fall.pelvis_height_ratio * nominal_pelvis_height_) {
    return FallReason::pelvis_low;
  }
  // Pelvis z axis in the world: third column of its rotation matrix (row-major xmat).
  const double cos_tilt = d->xmat[9 * pelvis_body_ + 8];
  if (cos_tilt < std::cos(config_.fall.pelvis_tilt_deg * std::numbers::pi / 180.0)) {
    return FallReason::pelvis_tilted;
  }
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    const int other = isGround(contact.geom1)   ? contact.geom2
                      : isGround(contact.geom2) ? contact.geom1
                                                : -1;
    if (other >= 0 && other != sole_geom_[0] && other != sole_geom_[1]) {
      return FallReason::body_on_ground;
    }
  }
  return FallReason::none;
}

}  // namespace exorehab::sim
