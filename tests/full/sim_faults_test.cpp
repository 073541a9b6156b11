// Faults of the simulated plant (docs/faults.md). Each sensor fault changes the readings exactly
// as specified, against a fault-free simulator on the same seed stepped alongside (the sensor
// faults leave the plant itself alone, so both plants move alike); actuator faults cap the torque
// MuJoCo applies; the sloped floor tilts the contact normal by its angle; the bump lifts a sole
// resting on it by its height; step() stays allocation-free with every fault on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "allocation_counter.hpp"
#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/standing_posture.hpp"
#include "exorehab/sim/simulator.hpp"

namespace {

using exorehab::control::SensorReadings;
using exorehab::sim::Simulator;
using exorehab::sim::SimulatorConfig;

constexpr double kPeriod = 0.001;  // [s], the default control period
constexpr int kTicks = 400;        // 0.4 s: every window below opens and closes within it
constexpr int kLeftKnee = 3;       // model joint order: left hip x3, knee, ankle x2

/// Readings of `ticks` steps of a plant of `config`, standing at rest, exoskeleton torques zero.
std::vector<SensorReadings> readings(const SimulatorConfig& config, int ticks = kTicks) {
  const exorehab::model::ModelParameters parameters;
  Simulator plant(parameters, config);
  plant.reset(plant.placedOnGround(exorehab::model::standingConfiguration(parameters)),
              Eigen::VectorXd::Zero(18));
  std::vector<SensorReadings> out{plant.sensors()};
  for (int k = 0; k < ticks; ++k) {
    plant.step();
    out.push_back(plant.sensors());
  }
  return out;
}

bool sameReadings(const SensorReadings& a, const SensorReadings& b) {
  return a.time == b.time && a.joint_position == b.joint_position &&
         a.joint_velocity == b.joint_velocity &&
         a.imu_orientation.coeffs() == b.imu_orientation.coeffs() &&
         a.imu_angular_velocity == b.imu_angular_velocity &&
         a.imu_linear_acceleration == b.imu_linear_acceleration &&
         a.sole[0].force == b.sole[0].force && a.sole[0].torque == b.sole[0].torque &&
         a.sole[1].force == b.sole[1].force && a.sole[1].torque == b.sole[1].torque &&
         a.joint_torque == b.joint_torque;
}

const std::vector<SensorReadings>& reference() {
  static const std::vector<SensorReadings> fault_free = readings(SimulatorConfig{});
  return fault_free;
}

TEST(SensorFaults, ForceDropoutZeroesOneSoleDuringItsWindowOnly) {
  SimulatorConfig config;
  config.faults.sensors.force_dropout = {1, {0.1, 0.05}};
  const std::vector<SensorReadings> faulty = readings(config);
  int zeroed = 0;
  for (std::size_t k = 0; k < faulty.size(); ++k) {
    const SensorReadings& r = faulty[k];
    const SensorReadings& ref = reference()[k];
    EXPECT_EQ(r.sole[0].force, ref.sole[0].force) << "the other sole is untouched";
    if (r.time >= 0.1 && r.time < 0.15) {
      EXPECT_EQ(r.sole[1].force, Eigen::Vector3d::Zero());
      EXPECT_EQ(r.sole[1].torque, Eigen::Vector3d::Zero());
      ++zeroed;
    } else {
      EXPECT_TRUE(sameReadings(r, ref)) << "tick " << k;
    }
  }
  EXPECT_NEAR(zeroed, 50, 1) << "0.05 s of 1 ms ticks";
}

TEST(SensorFaults, ImuBiasAndDriftTurnTheOrientationAboutTheirAxes) {
  SimulatorConfig config;
  config.faults.sensors.imu_bias = {0.05, exorehab::sim::FaultAxis::y, 0.1};
  config.faults.sensors.imu_drift = {0.2, exorehab::sim::FaultAxis::x, 0.2};
  const std::vector<SensorReadings> faulty = readings(config);
  for (std::size_t k = 0; k < faulty.size(); ++k) {
    const double t = faulty[k].time;
    Eigen::Quaterniond expected = reference()[k].imu_orientation;
    if (t >= 0.1) expected = expected * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY());
    if (t >= 0.2)
      expected = expected * Eigen::AngleAxisd(0.2 * (t - 0.2), Eigen::Vector3d::UnitX());
    EXPECT_NEAR(faulty[k].imu_orientation.angularDistance(expected), 0.0, 1e-12) << "t " << t;
    // The angle between faulty and true attitude is the bias, then bias and drift combined.
    if (t < 0.1) {
      EXPECT_TRUE(sameReadings(faulty[k], reference()[k]));
    }
    if (t >= 0.1 && t < 0.2) {
      EXPECT_NEAR(faulty[k].imu_orientation.angularDistance(reference()[k].imu_orientation), 0.05,
                  1e-9);
    }
    EXPECT_EQ(faulty[k].imu_angular_velocity, reference()[k].imu_angular_velocity);
  }
}

TEST(SensorFaults, StuckEncoderHoldsItsLastReadingBeforeTheWindow) {
  SimulatorConfig config;
  config.faults.sensors.encoder.joint = kLeftKnee;
  config.faults.sensors.encoder.window = {0.1, 0.1};
  const std::vector<SensorReadings> faulty = readings(config);
  // The last tick before 0.1 s (about tick 99) in the fault-free list.
  std::size_t before = 0;
  while (reference()[before + 1].time < 0.1) ++before;
  const SensorReadings& last = reference()[before];
  int held = 0;
  for (std::size_t k = 0; k < faulty.size(); ++k) {
    const SensorReadings& r = faulty[k];
    if (r.time >= 0.1 && r.time < 0.2) {
      EXPECT_EQ(r.joint_position[kLeftKnee], last.joint_position[kLeftKnee]);
      EXPECT_EQ(r.joint_velocity[kLeftKnee], last.joint_velocity[kLeftKnee]);
      ++held;
    } else {
      EXPECT_EQ(r.joint_position[kLeftKnee], reference()[k].joint_position[kLeftKnee]);
    }
    EXPECT_EQ(r.joint_position[kLeftKnee + 1], reference()[k].joint_position[kLeftKnee + 1]);
  }
  EXPECT_NEAR(held, 100, 1);
  // The knee moves meanwhile (the plant sags without torques): holding is visible.
  EXPECT_NE(reference()[before + 100].joint_position[kLeftKnee], last.joint_position[kLeftKnee]);
}

TEST(SensorFaults, NoisyEncoderAddsNoiseOfItsStandardDeviation) {
  SimulatorConfig config;
  config.faults.sensors.encoder.joint = kLeftKnee;
  config.faults.sensors.encoder.mode = exorehab::sim::EncoderFaultMode::noisy;
  config.faults.sensors.encoder.noise = 0.01;
  config.faults.sensors.encoder.window = {0.0, 1.0};
  const std::vector<SensorReadings> faulty = readings(config);
  double sum = 0.0, squares = 0.0;
  for (std::size_t k = 0; k < faulty.size(); ++k) {
    const double extra =
        faulty[k].joint_position[kLeftKnee] - reference()[k].joint_position[kLeftKnee];
    sum += extra;
    squares += extra * extra;
    EXPECT_EQ(faulty[k].joint_velocity, reference()[k].joint_velocity);
  }
  const double n = static_cast<double>(faulty.size());
  // 401 samples: the sample std is within about 3.5 % of sigma (1 sigma), the mean within
  // sigma / sqrt(n) = 5e-4 (1 sigma); 4 sigma bounds.
  EXPECT_NEAR(std::sqrt(squares / n), 0.01, 0.0015);
  EXPECT_NEAR(sum / n, 0.0, 0.002);
}

TEST(SensorFaults, NanBurstReplacesItsGroupOnly) {
  SimulatorConfig config;
  config.faults.sensors.nan_burst.group = exorehab::sim::SensorGroup::imu;
  config.faults.sensors.nan_burst.window = {0.1, 0.01};
  const std::vector<SensorReadings> faulty = readings(config);
  int bursts = 0;
  for (std::size_t k = 0; k < faulty.size(); ++k) {
    const SensorReadings& r = faulty[k];
    if (r.time >= 0.1 && r.time < 0.11) {
      EXPECT_TRUE(r.imu_orientation.coeffs().array().isNaN().all());
      EXPECT_TRUE(r.imu_angular_velocity.array().isNaN().all());
      EXPECT_TRUE(r.imu_linear_acceleration.array().isNaN().all());
      EXPECT_EQ(r.joint_position, reference()[k].joint_position);
      EXPECT_EQ(r.sole[0].force, reference()[k].sole[0].force);
      ++bursts;
    } else {
      EXPECT_TRUE(sameReadings(r, reference()[k]));
    }
  }
  EXPECT_NEAR(bursts, 10, 1);
}

TEST(SensorFaults, LatencyHandsOutTheReadingsOfWholeTicksAgo) {
  for (const int latency : {1, 2, 3}) {
    SimulatorConfig config;
    config.faults.sensors.latency_ticks = latency;
    const std::vector<SensorReadings> faulty = readings(config);
    for (std::size_t k = 0; k < faulty.size(); ++k) {
      const std::size_t source = k >= static_cast<std::size_t>(latency) ? k - latency : 0;
      EXPECT_TRUE(sameReadings(faulty[k], reference()[source])) << latency << " tick " << k;
    }
  }
}

TEST(SensorFaults, DroppedPacketsRepeatThePreviousReadingsAtTheirRate) {
  SimulatorConfig config;
  config.faults.sensors.drop_probability = 0.3;
  const int ticks = 2000;
  const std::vector<SensorReadings> faulty = readings(config, ticks);
  std::vector<SensorReadings> fault_free = readings(SimulatorConfig{}, ticks);
  int dropped = 0;
  for (std::size_t k = 1; k < faulty.size(); ++k) {
    if (sameReadings(faulty[k], fault_free[k])) continue;
    EXPECT_TRUE(sameReadings(faulty[k], faulty[k - 1])) << "a lost packet repeats, tick " << k;
    ++dropped;
  }
  // Binomial(2000, 0.3): mean 600, std 20.5; 4 std.
  EXPECT_NEAR(dropped, 600, 82);
  // Seeded: the same drops again.
  const std::vector<SensorReadings> again = readings(config, ticks);
  for (std::size_t k = 0; k < faulty.size(); ++k) EXPECT_TRUE(sameReadings(faulty[k], again[k]));
}

/// The actuator force MuJoCo applies on each of the 12 joints after one step with `command`;
/// `readings`, when given, gets the plant's sensor readings then.
Eigen::Matrix<double, 12, 1> appliedAfterStep(const SimulatorConfig& config, double command,
                                              int steps, double& limit,
                                              SensorReadings* readings = nullptr) {
  const exorehab::model::ModelParameters parameters;
  Simulator plant(parameters, config);
  plant.reset(plant.placedOnGround(exorehab::model::standingConfiguration(parameters)),
              Eigen::VectorXd::Zero(18));
  plant.setExoskeletonTorques(Eigen::Matrix<double, 12, 1>::Constant(command));
  for (int k = 0; k < steps; ++k) plant.step();
  Eigen::Matrix<double, 12, 1> applied;
  for (int i = 0; i < 12; ++i) applied[i] = plant.mujocoData().actuator_force[i];
  limit = plant.mujocoModel().actuator_ctrlrange[2 * kLeftKnee + 1];
  if (readings) *readings = plant.sensors();
  return applied;
}

TEST(ActuatorFaults, ReducedLimitCapsTheAppliedTorque) {
  SimulatorConfig config;
  config.faults.actuators.torque_limit = {kLeftKnee, 0.5};
  double limit = 0.0;
  const auto applied = appliedAfterStep(config, 1e4, 1, limit);
  double fault_free_limit = 0.0;
  const auto fault_free = appliedAfterStep(SimulatorConfig{}, 1e4, 1, fault_free_limit);
  ASSERT_GT(limit, 0.0);
  EXPECT_DOUBLE_EQ(fault_free[kLeftKnee], limit) << "without the fault: the actuator's own cap";
  EXPECT_DOUBLE_EQ(applied[kLeftKnee], 0.5 * limit);
  for (int i = 0; i < 12; ++i) {
    if (i != kLeftKnee) {
      EXPECT_EQ(applied[i], fault_free[i]);
    }
  }
  // A command within the reduced limit passes unchanged.
  const auto small = appliedAfterStep(config, 0.25 * limit, 1, limit);
  EXPECT_DOUBLE_EQ(small[kLeftKnee], 0.25 * limit);
}

// Each drive reports the torque it delivered over the step (MuJoCo's actuator force, after the
// clamp and the faults): exactly without noise, within 5 sigma with it. That noise has its own
// generator: every other reading is bit for bit the same with or without it.
TEST(ActuatorFaults, TheDrivesReportTheTorqueTheyDeliver) {
  const auto readings = [](const SimulatorConfig& config) {
    double limit = 0.0;
    SensorReadings sensors;
    const Eigen::Matrix<double, 12, 1> delivered =
        appliedAfterStep(config, 1e4, 1, limit, &sensors);
    return std::make_pair(sensors, delivered);
  };
  SimulatorConfig exact;
  exact.noise = exorehab::sim::SensorNoise::none(1);
  exact.faults.actuators.torque_limit = {kLeftKnee, 0.5};
  const auto [quiet, delivered] = readings(exact);
  EXPECT_EQ(quiet.joint_torque, delivered);
  EXPECT_LT(delivered[kLeftKnee], delivered[kLeftKnee + 6]) << "the halved knee saturates lower";
  // Each drive reports the limit it applies: its actuator's ctrlrange, half of it for the
  // halved knee; a commanded 1e4 N m saturates every drive at exactly what it reports.
  EXPECT_EQ(quiet.joint_torque_limit, delivered.cwiseAbs());
  double rating = 0.0;
  appliedAfterStep(exact, 0.0, 1, rating);
  EXPECT_DOUBLE_EQ(quiet.joint_torque_limit[kLeftKnee], 0.5 * rating);
  EXPECT_DOUBLE_EQ(quiet.joint_torque_limit[kLeftKnee + 6], rating);
  SimulatorConfig lost = exact;
  lost.faults.actuators.torque_limit = {};
  lost.faults.actuators.torque_loss.joint = kLeftKnee;
  lost.faults.actuators.torque_loss.window = {0.0, 0.005};
  const auto [unaware, nothing] = readings(lost);
  EXPECT_EQ(nothing[kLeftKnee], 0.0);
  EXPECT_DOUBLE_EQ(unaware.joint_torque_limit[kLeftKnee], rating)
      << "a power loss the drive does not see leaves its reported limit";

  SimulatorConfig noisy;
  const auto [with_noise, applied] = readings(noisy);
  EXPECT_LT((with_noise.joint_torque - applied).cwiseAbs().maxCoeff(),
            5.0 * noisy.noise.joint_torque);
  EXPECT_GT((with_noise.joint_torque - applied).cwiseAbs().maxCoeff(), 0.0);
  SimulatorConfig without = noisy;
  without.noise.joint_torque = 0.0;
  const auto [other, same_applied] = readings(without);
  EXPECT_EQ(other.joint_torque, same_applied);
  EXPECT_EQ(other.joint_position, with_noise.joint_position);
  EXPECT_EQ(other.joint_velocity, with_noise.joint_velocity);
  EXPECT_EQ(other.imu_orientation.coeffs(), with_noise.imu_orientation.coeffs());
  EXPECT_EQ(other.imu_linear_acceleration, with_noise.imu_linear_acceleration);
  EXPECT_EQ(other.sole[0].force, with_noise.sole[0].force);
  EXPECT_EQ(other.sole[1].torque, with_noise.sole[1].torque);
}

TEST(ActuatorFaults, LostTorqueIsZeroDuringItsWindowOnly) {
  SimulatorConfig config;
  config.faults.actuators.torque_loss.joint = kLeftKnee;
  config.faults.actuators.torque_loss.window = {0.0, 0.005};
  double limit = 0.0;
  const double command = 10.0;  // [N m], within every actuator's limit
  EXPECT_EQ(appliedAfterStep(config, command, 3, limit)[kLeftKnee], 0.0);
  EXPECT_EQ(appliedAfterStep(config, command, 3, limit)[kLeftKnee + 1], command);
  EXPECT_EQ(appliedAfterStep(config, command, 10, limit)[kLeftKnee], command) << "after 5 ms";
}

/// The plant's standing configuration lowered by `sink` [m], contacts computed (mj_forward).
struct GroundScene {
  exorehab::model::MjModelPtr model;
  exorehab::model::MjDataPtr data;
};
GroundScene standOn(const exorehab::sim::GroundFaults& ground, double lift) {
  const exorehab::model::ModelParameters parameters;
  GroundScene scene;
  scene.model = exorehab::model::loadMjcfString(
      exorehab::sim::withGroundFaults(exorehab::model::generateMjcf(parameters), ground));
  scene.data.reset(mj_makeData(scene.model.get()));
  const Eigen::VectorXd q = exorehab::model::standingConfiguration(parameters);
  for (int i = 0; i < scene.model->nq; ++i) scene.data->qpos[i] = q[i];
  scene.data->qpos[2] += lift;
  mj_forward(scene.model.get(), scene.data.get());
  return scene;
}

TEST(GroundFaults, SlopeTiltsTheContactNormalByItsAngle) {
  for (const double pitch : {3.0, -2.0}) {
    exorehab::sim::GroundFaults ground;
    ground.slope_pitch_deg = pitch;
    const GroundScene scene = standOn(ground, -0.005);  // sunk 5 mm: the soles touch
    const int floor = mj_name2id(scene.model.get(), mjOBJ_GEOM, "floor");
    int touching = 0;
    for (int c = 0; c < scene.data->ncon; ++c) {
      const mjContact& contact = scene.data->contact[c];
      if (contact.geom1 != floor && contact.geom2 != floor) continue;
      Eigen::Vector3d normal(contact.frame[0], contact.frame[1], contact.frame[2]);
      if (contact.geom2 == floor) normal = -normal;  // from the floor toward the sole
      const double angle = std::acos(std::clamp(normal.z(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
      EXPECT_NEAR(angle, std::abs(pitch), 1e-6);
      // Uphill along +x: the normal leans back, toward -x.
      EXPECT_LT(normal.x() * pitch, 0.0);
      EXPECT_NEAR(normal.y(), 0.0, 1e-9);
      ++touching;
    }
    EXPECT_GT(touching, 0);
  }
}

// groundHeight against MuJoCo's own tilted floor: a ray cast straight down at (x, y) from 1 m
// above hits the floor geom at the height groundHeight gives, on slopes about either axis and
// both together, near the origin and metres away.
TEST(GroundFaults, GroundHeightIsWhereTheFloorGeomIs) {
  const double slopes[][2] = {{3.0, 0.0}, {0.0, -2.5}, {-3.0, 2.0}, {10.0, 10.0}};
  for (const auto& slope : slopes) {
    exorehab::sim::GroundFaults ground;
    ground.slope_pitch_deg = slope[0];
    ground.slope_roll_deg = slope[1];
    const GroundScene scene = standOn(ground, 0.5);  // lifted clear: only the floor below
    const int floor = mj_name2id(scene.model.get(), mjOBJ_GEOM, "floor");
    for (const double x : {0.0, 0.4, -1.5, 3.0}) {
      for (const double y : {0.0, -0.2, 2.0}) {
        const mjtNum start[3] = {x, y, 1.0};
        const mjtNum down[3] = {0.0, 0.0, -1.0};
        int hit = -1;
        const mjtNum distance =
            mj_ray(scene.model.get(), scene.data.get(), start, down, nullptr, 1, -1, &hit);
        ASSERT_EQ(hit, floor) << x << ", " << y;
        EXPECT_NEAR(exorehab::sim::groundHeight(ground, x, y), 1.0 - distance, 1e-9)
            << "pitch " << slope[0] << " roll " << slope[1] << " at " << x << ", " << y;
      }
    }
  }
}

/// The lift of the standing robot [m] at which its left sole just touches geom `ground_name`:
/// the zero of the contact distance, linear in the lift, from two lifts 1 and 2 mm below it
/// (MuJoCo's box-box contact reports a distance of another scale than box-plane; its zero is
/// where the surfaces meet). Also whether anything touched geom `untouched_name`.
double touchingLift(const exorehab::sim::GroundFaults& ground, const char* ground_name,
                    double guess, const char* untouched_name, bool& touched) {
  double dist[2] = {0.0, 0.0};
  const double lifts[2] = {guess - 0.001, guess - 0.002};
  touched = false;
  for (int k = 0; k < 2; ++k) {
    const GroundScene scene = standOn(ground, lifts[k]);
    const int geom = mj_name2id(scene.model.get(), mjOBJ_GEOM, ground_name);
    const int untouched = mj_name2id(scene.model.get(), mjOBJ_GEOM, untouched_name);
    const int plate = mj_name2id(scene.model.get(), mjOBJ_GEOM, "left_sole_plate");
    dist[k] = 1.0;
    for (int c = 0; c < scene.data->ncon; ++c) {
      const mjContact& contact = scene.data->contact[c];
      touched = touched || contact.geom1 == untouched || contact.geom2 == untouched;
      if ((contact.geom1 == plate && contact.geom2 == geom) ||
          (contact.geom2 == plate && contact.geom1 == geom)) {
        dist[k] = std::min(dist[k], contact.dist);
      }
    }
    EXPECT_LT(dist[k], 0.0) << ground_name << " at lift " << lifts[k];
  }
  return lifts[0] - dist[0] * (lifts[1] - lifts[0]) / (dist[1] - dist[0]);
}

// A patient is set on a slope standing, not dropped onto it: placedOnGround turns the robot with
// the floor, so that every corner of both soles lies on the tilted plane (the plane's equation,
// independent of the code under test: n . p = 0 with n = R_x(roll) R_y(-pitch) e_z), and
// leaves the joint angles alone; on flat ground it only lowers the robot onto z = 0.
TEST(GroundFaults, OnASlopeTheRobotStartsWithBothSolesFlatOnIt) {
  const exorehab::model::ModelParameters parameters;
  const Eigen::VectorXd standing = exorehab::model::standingConfiguration(parameters);
  for (const auto& [pitch, roll] : {std::pair{3.0, 0.0}, {-2.0, 1.5}, {0.0, -3.0}, {0.0, 0.0}}) {
    SimulatorConfig config;
    config.faults.ground.slope_pitch_deg = pitch;
    config.faults.ground.slope_roll_deg = roll;
    Simulator plant(parameters, config);
    const Eigen::VectorXd placed = plant.placedOnGround(standing);
    EXPECT_EQ(placed.tail(12), standing.tail(12));
    const double r = roll * std::numbers::pi / 180.0, p = -pitch * std::numbers::pi / 180.0;
    const Eigen::Vector3d normal(std::sin(p), -std::sin(r) * std::cos(p),
                                 std::cos(r) * std::cos(p));
    GroundScene scene = standOn({}, 0.0);  // for the model's geometry only
    mjData* data = scene.data.get();
    for (int i = 0; i < scene.model->nq; ++i) data->qpos[i] = placed[i];
    mj_kinematics(scene.model.get(), data);
    for (const char* sole : {"left_sole_plate", "right_sole_plate"}) {
      const int g = mj_name2id(scene.model.get(), mjOBJ_GEOM, sole);
      const Eigen::Map<const Eigen::Vector3d> centre(data->geom_xpos + 3 * g);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(data->geom_xmat +
                                                                                 9 * g);
      const Eigen::Map<const Eigen::Vector3d> half(scene.model->geom_size + 3 * g);
      for (const double sx : {-1.0, 1.0}) {
        for (const double sy : {-1.0, 1.0}) {
          const Eigen::Vector3d corner =
              centre + frame * Eigen::Vector3d(sx * half.x(), sy * half.y(), -half.z());
          EXPECT_NEAR(normal.dot(corner), 0.0, 1e-9)
              << sole << " corner " << sx << "," << sy << " pitch " << pitch << " roll " << roll;
        }
      }
    }
  }
}

TEST(GroundFaults, SoleRestingOnTheBumpSitsHigherByItsHeight) {
  const exorehab::model::ModelParameters parameters;
  constexpr double kHeight = 0.015;  // [m]
  constexpr double kSink = 0.001;    // [m], so that the contacts exist
  bool touched = false;
  // On the flat floor the standing sole touches at lift 0.
  EXPECT_NEAR(touchingLift({}, "floor", 0.0, "none", touched), 0.0, 1e-9);
  // A bump under the left sole (its site's x, y standing): the sole touches it lifted by the
  // bump's height, while nothing touches the floor (the right sole hangs above it).
  const GroundScene flat = standOn({}, 0.0);
  const int left_sole_site = mj_name2id(flat.model.get(), mjOBJ_SITE, "left_sole");
  const double* site = flat.data->site_xpos + 3 * left_sole_site;
  exorehab::sim::GroundFaults ground;
  ground.bump = {kHeight, site[0], site[1], 0.4, 0.15};
  EXPECT_NEAR(touchingLift(ground, exorehab::sim::kBumpGeomName, kHeight, "floor", touched),
              kHeight, 1e-9);
  EXPECT_FALSE(touched) << "nothing touches the floor";
  // The simulator counts the bump as ground: the left sole is in contact.
  SimulatorConfig config;
  config.faults.ground = ground;
  Simulator plant(parameters, config);
  Eigen::VectorXd q = exorehab::model::standingConfiguration(parameters);
  q[2] += kHeight - kSink;
  plant.reset(q, Eigen::VectorXd::Zero(18));
  EXPECT_TRUE(plant.truth().sole_contact[0]);
  EXPECT_FALSE(plant.truth().sole_contact[1]);
  EXPECT_EQ(plant.fallReason(), exorehab::sim::FallReason::none);
}

TEST(GroundFaults, WithoutFaultsTheMjcfIsUnchanged) {
  const std::string mjcf = exorehab::model::generateMjcf(exorehab::model::ModelParameters{});
  EXPECT_EQ(exorehab::sim::withGroundFaults(mjcf, {}), mjcf);
  exorehab::sim::GroundFaults steep;
  steep.slope_roll_deg = 12.0;
  EXPECT_THROW((void)exorehab::sim::withGroundFaults(mjcf, steep), std::invalid_argument);
}

// The model checks only predefined floor (and bump) pairs: in every placement, including a
// fall onto the back and a sole on a bump, they find the contacts MuJoCo's dynamic collision
// (every geom pair the contype/conaffinity filter lets through) finds, with the same settings.
TEST(GroundFaults, PredefinedPairsFindTheContactsOfDynamicCollision) {
  const exorehab::model::ModelParameters parameters;
  exorehab::sim::GroundFaults bump;
  bump.bump = {0.015, 0.1, 0.1, 0.4, 0.15};  // under the left sole's front
  const Eigen::VectorXd standing = exorehab::model::standingConfiguration(parameters);
  Eigen::VectorXd sunk = standing, lying = standing;
  sunk[2] -= 0.001;
  lying[2] = 0.12;  // on its back, pelvis pitched -90 degrees
  lying[3] = std::sqrt(0.5);
  lying[5] = -std::sqrt(0.5);
  for (const exorehab::sim::GroundFaults& ground : {exorehab::sim::GroundFaults{}, bump}) {
    const std::string predefined =
        exorehab::sim::withGroundFaults(exorehab::model::generateMjcf(parameters), ground);
    std::string dynamic = predefined;
    const std::string option = "collision=\"predefined\"";
    ASSERT_NE(dynamic.find(option), std::string::npos);
    dynamic.replace(dynamic.find(option), option.size(), "collision=\"dynamic\"");
    const exorehab::model::MjModelPtr a = exorehab::model::loadMjcfString(predefined);
    const exorehab::model::MjModelPtr b = exorehab::model::loadMjcfString(dynamic);
    const exorehab::model::MjDataPtr da(mj_makeData(a.get()));
    const exorehab::model::MjDataPtr db(mj_makeData(b.get()));
    for (const Eigen::VectorXd& q : {sunk, lying}) {
      for (int i = 0; i < a->nq; ++i) da->qpos[i] = db->qpos[i] = q[i];
      mj_forward(a.get(), da.get());
      mj_forward(b.get(), db.get());
      ASSERT_GT(da->ncon, 0);
      ASSERT_EQ(da->ncon, db->ncon);
      // The same contacts, in whatever order: matched by geoms and position.
      int matched = 0;
      for (int i = 0; i < da->ncon; ++i) {
        const mjContact& c = da->contact[i];
        for (int j = 0; j < db->ncon; ++j) {
          const mjContact& d = db->contact[j];
          const bool same_geoms = std::min(c.geom1, c.geom2) == std::min(d.geom1, d.geom2) &&
                                  std::max(c.geom1, c.geom2) == std::max(d.geom1, d.geom2);
          if (!same_geoms || std::abs(c.dist - d.dist) > 1e-12) continue;
          if (Eigen::Map<const Eigen::Vector3d>(c.pos).isApprox(
                  Eigen::Map<const Eigen::Vector3d>(d.pos), 1e-12) &&
              c.dim == d.dim && std::equal(c.friction, c.friction + 5, d.friction)) {
            ++matched;
            break;
          }
        }
      }
      EXPECT_EQ(matched, da->ncon);
    }
  }
}

// Every sensor and actuator fault on at once: step() still allocates nothing.
TEST(SimulatorFaults, StepWithEveryFaultAllocatesNothing) {
  SimulatorConfig config;
  auto& s = config.faults.sensors;
  s.force_dropout = {0, {0.0, 1.0}};
  s.imu_bias = {0.02, exorehab::sim::FaultAxis::z, 0.0};
  s.imu_drift = {0.1, exorehab::sim::FaultAxis::y, 0.0};
  s.encoder = {kLeftKnee, exorehab::sim::EncoderFaultMode::noisy, 0.01, {0.0, 1.0}};
  s.nan_burst = {exorehab::sim::SensorGroup::force, {0.05, 0.02}};
  s.latency_ticks = 3;
  s.drop_probability = 0.1;
  config.faults.actuators.torque_limit = {0, 0.5};
  config.faults.actuators.torque_loss = {1, {0.0, 0.1}};
  const exorehab::model::ModelParameters parameters;
  Simulator plant(parameters, config);
  plant.reset(plant.placedOnGround(exorehab::model::standingConfiguration(parameters)),
              Eigen::VectorXd::Zero(18));
  exorehab::testing::CountAllocations count;
  for (int k = 0; k < 200; ++k) plant.step();
  const long news = count.news();
  const long mallocs = count.mallocs();
  count.pause();
  EXPECT_EQ(news, 0);
  EXPECT_EQ(mallocs, 0);
}

// The plant's load: standing on both soles, each sole box on the floor plane is 4 contacts of
// 4 pyramid rows (condim 3), so 8 contacts and at least 32 rows; MuJoCo's constraint buffer
// of the default size holds them, one of 10 rows cannot, and the plant says so.
exorehab::sim::PlantLoad standOnPlant(int njmax) {
  exorehab::model::ModelParameters parameters;
  parameters.simulation.njmax = njmax;
  Simulator plant(parameters, SimulatorConfig{});
  plant.reset(plant.placedOnGround(exorehab::model::standingConfiguration(parameters)),
              Eigen::VectorXd::Zero(18));
  for (int k = 0; k < 50; ++k) plant.step();
  return plant.plantLoad();
}

TEST(PlantLoad, CountsContactsAndRowsAndFlagsAFullBuffer) {
  const exorehab::sim::PlantLoad standing =
      standOnPlant(exorehab::model::SimulationParameters{}.njmax);
  EXPECT_EQ(standing.max_contacts, 8);
  EXPECT_GE(standing.max_constraint_rows, 4 * standing.max_contacts);
  EXPECT_FALSE(standing.overflowed);
  const exorehab::sim::PlantLoad cramped = standOnPlant(10);
  EXPECT_TRUE(cramped.overflowed);
  EXPECT_LE(cramped.max_constraint_rows, 10);
  EXPECT_NE(exorehab::sim::plantOverflowMessage(cramped).find("simulation.njmax"),
            std::string::npos);
}

}  // namespace
