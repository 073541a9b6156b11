// The practitioner's hand on the pelvis: the tipping law (zero while the robot stands over its
// soles, a capped pull toward the support's centre once it tilts or its DCM leaves them), its
// wiring in the MuJoCo plant, and the nominal_path mode's spring-damper toward the caller's
// target.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "allocation_counter.hpp"
#include "exorehab/model/standing_posture.hpp"
#include "exorehab/sim/simulator.hpp"

namespace {

using exorehab::sim::GroundRectangle;
using exorehab::sim::PractitionerHelp;
using exorehab::sim::PractitionerMode;
using exorehab::sim::tippingHelpForce;
using exorehab::sim::TippingState;

constexpr double kGravity = 9.81;  // [m/s^2]

// Upright, CoM 0.9 m above the middle of a 0.3 x 0.3 m support, at rest, the pelvis over it.
TippingState standingOverTheSupport() {
  TippingState state;
  state.pelvis_cos_tilt = 1.0;
  state.com = Eigen::Vector3d(0.1, 0.0, 0.9);
  state.gravity = kGravity;
  state.support = GroundRectangle{-0.05, 0.25, -0.15, 0.15};
  state.pelvis_position = Eigen::Vector3d(0.1, 0.0, 1.0);
  return state;
}

double cosOfDegrees(double degrees) {
  return std::cos(degrees * std::numbers::pi / 180.0);
}

TEST(Practitioner, TippingHelpIsZeroWhileUprightOverTheSoles) {
  const PractitionerHelp help;
  TippingState state = standingOverTheSupport();
  Eigen::Vector3d force = Eigen::Vector3d::Constant(1.0);
  EXPECT_FALSE(tippingHelpForce(help, state, force));
  EXPECT_EQ(force, Eigen::Vector3d::Zero());
  // Tilted just under the threshold, the DCM just inside the margin beyond the toes: still off.
  state.pelvis_cos_tilt = cosOfDegrees(help.tilt_threshold_deg - 0.1);
  const double omega = std::sqrt(kGravity / state.com.z());
  const double dcm_x = state.support.x_max + help.dcm_margin - 0.001;
  state.com_velocity.x() = (dcm_x - state.com.x()) * omega;
  EXPECT_FALSE(tippingHelpForce(help, state, force));
  // The pelvis off the centre does not matter while the robot stands.
  state.pelvis_position.y() = 0.1;
  EXPECT_FALSE(tippingHelpForce(help, state, force));
}

TEST(Practitioner, TippingHelpPullsTowardTheSupportCentreWhenTilted) {
  PractitionerHelp help;
  help.force_cap = 1000.0;  // not saturated: the spring-damper itself
  TippingState state = standingOverTheSupport();
  state.pelvis_cos_tilt = cosOfDegrees(help.tilt_threshold_deg + 1.0);
  state.pelvis_position = Eigen::Vector3d(0.0, 0.03, 1.0);  // behind and left of the centre
  Eigen::Vector3d force;
  ASSERT_TRUE(tippingHelpForce(help, state, force));
  const Eigen::Vector2d centre(0.1, 0.0);
  const Eigen::Vector2d expected = help.stiffness * (centre - state.pelvis_position.head<2>());
  EXPECT_NEAR(force.x(), expected.x(), 1e-12);
  EXPECT_NEAR(force.y(), expected.y(), 1e-12);
  EXPECT_EQ(force.z(), 0.0);
  // The damper pulls the pelvis velocity toward zero.
  state.pelvis_velocity = Eigen::Vector3d(0.2, 0.0, 0.5);
  ASSERT_TRUE(tippingHelpForce(help, state, force));
  EXPECT_NEAR(force.x(), expected.x() - help.damping * 0.2, 1e-12);
  EXPECT_EQ(force.z(), 0.0) << "horizontal only";
}

TEST(Practitioner, TippingHelpActsWhenTheDcmLeavesTheSolesAndIsCapped) {
  const PractitionerHelp help;  // cap 20 N
  TippingState state = standingOverTheSupport();
  state.pelvis_position = Eigen::Vector3d(0.1, -0.12, 1.0);  // over the right edge
  const double omega = std::sqrt(kGravity / state.com.z());
  // The DCM 2 cm beyond the margin past the right edge (y_min).
  const double outside = help.dcm_margin + 0.02;  // [m]
  state.com_velocity.y() = (state.support.y_min - outside - state.com.y()) * omega;
  Eigen::Vector3d force;
  ASSERT_TRUE(tippingHelpForce(help, state, force));
  EXPECT_NEAR(force.head<2>().norm(), help.force_cap, 1e-12) << "400 N/m x 0.12 m = 48 N, capped";
  EXPECT_NEAR(force.x(), 0.0, 1e-12);
  EXPECT_GT(force.y(), 0.0) << "toward the support's centre";
  // A CoM at ground level (fallen) counts as tipping.
  state.com_velocity.setZero();
  state.com.z() = 0.0;
  EXPECT_TRUE(tippingHelpForce(help, state, force));
}

exorehab::sim::SimulatorConfig quietConfig(PractitionerMode mode) {
  exorehab::sim::SimulatorConfig config;
  config.noise = exorehab::sim::SensorNoise::none(1);
  config.practitioner.enabled = true;
  config.practitioner.mode = mode;
  return config;
}

// In the plant: standing at rest on both soles, the tipping practitioner does nothing; thrown
// forward at 1.5 m/s (DCM 0.45 m ahead of the ankles, past the toes) it acts, capped.
TEST(Practitioner, TippingPlantIsIdleStandingAndActsWhenThrown) {
  const exorehab::model::ModelParameters parameters;
  const Eigen::VectorXd q0 = exorehab::model::standingConfiguration(parameters);
  exorehab::sim::Simulator standing(parameters, quietConfig(PractitionerMode::tipping));
  standing.reset(standing.placedOnGround(q0), Eigen::VectorXd::Zero(18));
  for (int k = 0; k < 5; ++k) {
    standing.step();
    ASSERT_TRUE(standing.truth().sole_contact[0] && standing.truth().sole_contact[1]);
    EXPECT_FALSE(standing.truth().practitioner_acting) << k;
    EXPECT_EQ(standing.truth().practitioner_force, Eigen::Vector3d::Zero()) << k;
  }
  exorehab::sim::Simulator thrown(parameters, quietConfig(PractitionerMode::tipping));
  Eigen::VectorXd v = Eigen::VectorXd::Zero(18);
  constexpr double kForwardSpeed = 1.5;  // [m/s]
  v[0] = kForwardSpeed;
  thrown.reset(thrown.placedOnGround(q0), v);
  thrown.step();
  EXPECT_TRUE(thrown.truth().practitioner_acting);
  EXPECT_NEAR(thrown.truth().practitioner_force.head<2>().norm(), 20.0, 1e-9);
  EXPECT_LT(thrown.truth().practitioner_force.x(), 0.0) << "the damper holds the pelvis back";
}

// The tipping practitioner's checks (contacts, CoM velocity, support rectangle) run in step(),
// which allocates nothing.
TEST(Practitioner, TippingStepAllocatesNothing) {
  const exorehab::model::ModelParameters parameters;
  const Eigen::VectorXd q0 = exorehab::model::standingConfiguration(parameters);
  exorehab::sim::Simulator plant(parameters, quietConfig(PractitionerMode::tipping));
  Eigen::VectorXd v = Eigen::VectorXd::Zero(18);
  v[1] = 0.8;  // [m/s] sideways: the DCM leaves the soles, the practitioner acts
  plant.reset(plant.placedOnGround(q0), v);
  int acting = 0;
  exorehab::testing::CountAllocations count;
  for (int k = 0; k < 200; ++k) {
    plant.step();
    acting += plant.truth().practitioner_acting;
  }
  const long news = count.news();
  const long mallocs = count.mallocs();
  count.pause();
  EXPECT_EQ(news, 0);
  EXPECT_EQ(mallocs, 0);
  EXPECT_GT(acting, 0);
}

// nominal_path: every step, K (target - pelvis) + D (target velocity - pelvis velocity),
// horizontal and capped, from the state the step starts at (one physics substep per tick).
TEST(Practitioner, NominalPathModeIsTheSpringDamperTowardTheTarget) {
  const exorehab::model::ModelParameters parameters;
  const Eigen::VectorXd q0 = exorehab::model::standingConfiguration(parameters);
  const exorehab::sim::SimulatorConfig config = quietConfig(PractitionerMode::nominal_path);
  exorehab::sim::Simulator plant(parameters, config);
  ASSERT_EQ(plant.mujocoModel().opt.timestep, config.control_period);
  plant.reset(plant.placedOnGround(q0), Eigen::VectorXd::Zero(18));
  const PractitionerHelp& help = config.practitioner;
  for (int k = 0; k < 30; ++k) {
    const Eigen::Vector3d target(0.02 * k, -0.01 * k, 3.0);
    const Eigen::Vector3d target_velocity(0.05, 0.0, 1.0);
    plant.setPractitionerTarget(target, target_velocity);
    const mjData& d = plant.mujocoData();
    const int pelvis = mj_name2id(&plant.mujocoModel(), mjOBJ_BODY, "pelvis");
    const Eigen::Vector2d position(d.xpos[3 * pelvis], d.xpos[3 * pelvis + 1]);
    const Eigen::Vector2d velocity(d.qvel[0], d.qvel[1]);
    Eigen::Vector2d expected = help.stiffness * (target.head<2>() - position) +
                               help.damping * (target_velocity.head<2>() - velocity);
    if (expected.norm() > help.force_cap) expected *= help.force_cap / expected.norm();
    plant.step();
    EXPECT_NEAR(plant.truth().practitioner_force.x(), expected.x(), 1e-9) << k;
    EXPECT_NEAR(plant.truth().practitioner_force.y(), expected.y(), 1e-9) << k;
    EXPECT_EQ(plant.truth().practitioner_force.z(), 0.0);
    EXPECT_TRUE(plant.truth().practitioner_acting);
  }
}

}  // namespace
