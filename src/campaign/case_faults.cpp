#include "exorehab/campaign/case_faults.hpp"

#include <cstdio>
#include <stdexcept>

#include "exorehab/common/yaml_tree.hpp"
#include "exorehab/control/joint_names.hpp"
#include "exorehab/gait/footstep_plan.hpp"
#include "exorehab/model/model_layout.hpp"

namespace exorehab::campaign {
namespace {

// Digits of the fault numbers in cases.csv, as the other drawn columns.
constexpr int kCsvDigits = 10;

std::string csvNumber(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.*g", kCsvDigits, value);
  return text;
}

std::string jointText(int joint) {
  return joint < 0 ? "" : control::jointName(static_cast<std::size_t>(joint));
}

// Where the case's sensor fault acts (side, joint, axis or group) and its size (bias [rad],
// drift [rad/s], noise [rad], latency [ticks], drop probability [-]), as two csv cells.
std::string sensorWhereAndValue(const CampaignCase& c) {
  const sim::SensorFaults& s = c.faults.sensors;
  const std::string& k = c.sensor_fault;
  std::string where;
  double value = 0.0;
  if (k == "force_dropout") {
    where = s.force_dropout.side == 0 ? "left" : "right";
  } else if (k == "imu_bias") {
    where = sim::toString(s.imu_bias.axis);
    value = s.imu_bias.angle;
  } else if (k == "imu_drift") {
    where = sim::toString(s.imu_drift.axis);
    value = s.imu_drift.rate;
  } else if (k == "encoder_stuck" || k == "encoder_noisy") {
    where = jointText(s.encoder.joint);
    value = s.encoder.noise;
  } else if (k == "nan_burst") {
    where = sim::toString(s.nan_burst.group);
  } else if (k == "latency") {
    value = s.latency_ticks;
  } else if (k == "dropped_packets") {
    value = s.drop_probability;
  }
  where += ',';
  where += csvNumber(value);
  return where;
}

// The sensor fault's window (start and duration [s]); 0, 0 for none.
sim::FaultWindow sensorWindow(const CampaignCase& c) {
  const sim::SensorFaults& s = c.faults.sensors;
  const std::string& k = c.sensor_fault;
  if (k == "force_dropout") return s.force_dropout.window;
  if (k == "imu_bias") return {s.imu_bias.start_time, 0.0};
  if (k == "imu_drift") return {s.imu_drift.start_time, 0.0};
  if (k == "encoder_stuck" || k == "encoder_noisy") return s.encoder.window;
  if (k == "nan_burst") return s.nan_burst.window;
  return {0.0, 0.0};
}

}  // namespace

void applyCaseFaults(const CampaignCase& c, sim::WalkSetup& setup) {
  setup.simulator.faults = c.faults;
  if (c.ground_fault == "bump") {
    // The nominal plan the controller walks (from the belief): its footprints are the landings.
    const double spacing = setup.gait.footsteps.lateral_spacing > 0.0
                               ? setup.gait.footsteps.lateral_spacing
                               : 2.0 * model::computeLayout(setup.controller_model).hip_half_width;
    const gait::FootstepPlan plan = gait::planFootsteps(setup.gait, spacing);
    if (c.bump_step < 0 || c.bump_step >= static_cast<int>(plan.steps.size())) {
      throw std::invalid_argument("campaign: faults.ground.bump_step " +
                                  std::to_string(c.bump_step) + " is not a step of the walk");
    }
    // The footprint is the sole frame, under the ankle: the bump covers the whole sole there,
    // which reaches `back` behind it and length - back ahead.
    const Eigen::Vector3d& landing = plan.steps[static_cast<std::size_t>(c.bump_step)].swing_end;
    const model::SoleParameters& sole = setup.plant_model.exo.sole;
    sim::GroundBump& bump = setup.simulator.faults.ground.bump;
    bump.x = landing.x() + 0.5 * sole.length - sole.back;
    bump.y = landing.y();
    bump.length = sole.length;
  }
  if (c.model_fault) {
    setup.plant_model.exo.thigh_length *= 1.0 + c.thigh_length_change;
    setup.plant_model.exo.shank_length *= 1.0 + c.shank_length_change;
    model::validate(setup.plant_model);
  }
}

std::string caseFaultReplayOptions(const CampaignCase& c, const model::ModelParameters& plant) {
  if (!c.model_fault) return "";
  return " --plant-set exo.thigh_length=" + common::formatNumber(plant.exo.thigh_length) +
         " --plant-set exo.shank_length=" + common::formatNumber(plant.exo.shank_length);
}

const char* faultCsvHeader() noexcept {
  return "sensor_fault,sensor_fault_start_s,sensor_fault_duration_s,sensor_fault_where,"
         "sensor_fault_value,actuator_fault,actuator_joint,actuator_fraction,actuator_start_s,"
         "actuator_duration_s,ground_fault,slope_pitch_deg,slope_roll_deg,bump_height_m,bump_step,"
         "model_fault,thigh_length_change,shank_length_change";
}

std::string faultCsvColumns(const CampaignCase& c) {
  const sim::FaultWindow window = sensorWindow(c);
  const sim::ActuatorFaults& a = c.faults.actuators;
  const bool limited = c.actuator_fault == "torque_limit";
  const bool lost = c.actuator_fault == "torque_loss";
  const sim::GroundFaults& g = c.faults.ground;
  return c.sensor_fault + "," + csvNumber(window.start_time) + "," + csvNumber(window.duration) +
         "," + sensorWhereAndValue(c) + "," + c.actuator_fault + "," +
         jointText(limited ? a.torque_limit.joint
                   : lost  ? a.torque_loss.joint
                           : -1) +
         "," + csvNumber(limited ? a.torque_limit.fraction : 1.0) + "," +
         csvNumber(lost ? a.torque_loss.window.start_time : 0.0) + "," +
         csvNumber(lost ? a.torque_loss.window.duration : 0.0) + "," + c.ground_fault + "," +
         csvNumber(g.slope_pitch_deg) + "," + csvNumber(g.slope_roll_deg) + "," +
         csvNumber(g.bump.height) + "," +
         std::to_string(c.ground_fault == "bump" ? c.bump_step : 0) + "," +
         (c.model_fault ? "1" : "0") + "," + csvNumber(c.thigh_length_change) + "," +
         csvNumber(c.shank_length_change);
}

const std::vector<FaultFamily>& faultFamilies() {
  static const std::vector<FaultFamily> families = {
      {"sensor", [](const CampaignCase& c) { return c.sensor_fault != "none"; }},
      {"actuator", [](const CampaignCase& c) { return c.actuator_fault != "none"; }},
      {"ground", [](const CampaignCase& c) { return c.ground_fault != "none"; }},
      // The model family: the plant's mass or height (mismatch.*) or its segment lengths.
      {"model", [](const CampaignCase& c) { return c.model_fault || c.mismatch; }},
      {"push", [](const CampaignCase& c) { return c.pushed; }},
  };
  return families;
}

}  // namespace exorehab::campaign
