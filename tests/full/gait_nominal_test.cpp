// The nominal gait on the MuJoCo model: IK accuracy, joint limits, CoM, feet, per-step paths
// and LIP boundary states, checked on an independent model instance.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "exorehab/gait/gait_model.hpp"
#include "exorehab/model/mujoco_robot_model.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::gait {
namespace {

constexpr double kMillimetre = 1e-3;

double rotationAngle(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle();
}

class NominalGaitTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    gait_ = std::make_unique<NominalGait>(buildNominalGait(GaitParameters{}, model_parameters_));
    checker_ = std::make_unique<model::MujocoRobotModel>(model_parameters_);
  }
  static void TearDownTestSuite() {
    gait_.reset();
    checker_.reset();
  }

  // Places the independent model at q; returns nothing, query checker_ afterwards.
  static void place(const Eigen::VectorXd& q) {
    checker_->update(q, Eigen::VectorXd::Zero(checker_->velocitySize()));
  }

  static inline model::ModelParameters model_parameters_;
  static inline std::unique_ptr<NominalGait> gait_;
  static inline std::unique_ptr<model::MujocoRobotModel> checker_;
};

TEST_F(NominalGaitTest, SamplesCoverTheWalkAtTheSampleRate) {
  EXPECT_EQ(gait_->sampleCount(), static_cast<int>(std::lround(gait_->duration() * 1000)) + 1);
  EXPECT_DOUBLE_EQ(gait_->samplePeriod(), 1e-3);
  EXPECT_EQ(static_cast<int>(gait_->steps().size()), 10);
  // The model's hip width gives the lateral spacing.
  EXPECT_NEAR(gait_->lateralSpacing(), 2 * model_parameters_.exo.hip_half_width, 1e-9);
}

TEST_F(NominalGaitTest, EverySampleRealisesItsTasks) {
  const int left = checker_->frameId("left_sole");
  const int right = checker_->frameId("right_sole");
  const int pelvis = checker_->frameId("pelvis");
  double worst_com = 0.0;
  double worst_foot = 0.0;
  double worst_angle = 0.0;
  for (int k = 0; k < gait_->sampleCount(); ++k) {
    const double t = gait_->sampleTime(k);
    place(gait_->configurations().col(k));
    const FeetState feet = gait_->feet(t);
    worst_com = std::max(worst_com, (checker_->centerOfMass() - gait_->plannedCom(t)).norm());
    const auto l = checker_->framePlacement(left);
    const auto r = checker_->framePlacement(right);
    worst_foot = std::max({worst_foot, (l.position - feet.left.position).norm(),
                           (r.position - feet.right.position).norm()});
    worst_angle = std::max({worst_angle, rotationAngle(l.rotation), rotationAngle(r.rotation),
                            rotationAngle(checker_->framePlacement(pelvis).rotation)});
  }
  EXPECT_LT(worst_com, 1e-8);    // far inside the 1 mm required
  EXPECT_LT(worst_foot, 1e-8);   // soles where planned
  EXPECT_LT(worst_angle, 1e-8);  // soles flat, pelvis level
  EXPECT_LT(gait_->ikStatistics().max_task_error, 1e-8);
  EXPECT_LT(gait_->ikStatistics().max_com_error, 1e-8);
}

TEST_F(NominalGaitTest, InterpolatedTrajectoryKeepsComWithinAMillimetre) {
  // Between samples, T(t) is a cubic Hermite interpolant: check it half-way between samples.
  double worst_com = 0.0;
  double worst_foot = 0.0;
  const int left = checker_->frameId("left_sole");
  const int right = checker_->frameId("right_sole");
  for (int k = 0; k + 1 < gait_->sampleCount(); k += 7) {
    const double t = gait_->sampleTime(k) + 0.5 * gait_->samplePeriod();
    place(gait_->configuration(t));
    worst_com = std::max(worst_com, (checker_->centerOfMass() - gait_->plannedCom(t)).norm());
    const FeetState feet = gait_->feet(t);
    worst_foot =
        std::max({worst_foot, (checker_->framePlacement(left).position - feet.left.position).norm(),
                  (checker_->framePlacement(right).position - feet.right.position).norm()});
  }
  EXPECT_LT(worst_com, kMillimetre);
  EXPECT_LT(worst_com, 1e-5);  // in fact O(h^4)
  EXPECT_LT(worst_foot, 1e-5);
}

TEST_F(NominalGaitTest, JointLimitsHoldThroughout) {
  const model::MujocoRobotModel robot(model_parameters_);
  const JointLimits limits = jointLimits(robot);
  const auto& names = jointNames();
  for (int k = 0; k < gait_->sampleCount(); ++k) {
    const auto q = gait_->configurations().col(k).tail<12>();
    for (int j = 0; j < 12; ++j) {
      ASSERT_GE(q(j), limits.lower(j)) << names[j] << " at t=" << gait_->sampleTime(k);
      ASSERT_LE(q(j), limits.upper(j)) << names[j] << " at t=" << gait_->sampleTime(k);
    }
  }
  for (double t = 0.0005; t < gait_->duration(); t += 0.0137) {
    const auto q = gait_->joints(t);
    EXPECT_TRUE((q.array() >= limits.lower.array()).all()) << "t=" << t;
    EXPECT_TRUE((q.array() <= limits.upper.array()).all()) << "t=" << t;
  }
}

TEST_F(NominalGaitTest, StartsAndEndsStandingAtRest) {
  EXPECT_LT(gait_->velocities().col(0).norm(), 1e-8);
  EXPECT_LT(gait_->velocities().col(gait_->sampleCount() - 1).norm(), 1e-8);
  // Feet together in line at both ends; legs mirrored (symmetric posture).
  for (double t : {0.0, gait_->duration()}) {
    const FeetState feet = gait_->feet(t);
    EXPECT_NEAR(feet.left.position.x(), feet.right.position.x(), 1e-12);
    const auto q = gait_->joints(t);
    EXPECT_NEAR(q(0), q(6), 1e-6);   // hip flexion
    EXPECT_NEAR(q(3), q(9), 1e-6);   // knee
    EXPECT_NEAR(q(4), q(10), 1e-6);  // ankle flexion
  }
}

TEST_F(NominalGaitTest, SwingFootClearsTheGroundByAboutFiveCentimetres) {
  const int left = checker_->frameId("left_sole");
  const int right = checker_->frameId("right_sole");
  for (const StepGait& step : gait_->steps()) {
    const int swing = step.swing == SupportSide::left ? left : right;
    const int support = step.swing == SupportSide::left ? right : left;
    double highest = 0.0;
    double support_drift = 0.0;
    for (double t = step.take_off; t <= step.touch_down + 1e-12; t += 1e-3) {
      place(gait_->configuration(t));
      highest = std::max(highest, checker_->framePlacement(swing).position.z());
      support_drift = std::max(
          support_drift, (checker_->framePlacement(support).position - step.support_sole).norm());
    }
    EXPECT_NEAR(highest, gait_->parameters().swing.clearance, 1e-4) << "step " << step.index;
    EXPECT_LT(support_drift, 1e-5) << "step " << step.index;
  }
}

TEST_F(NominalGaitTest, SwingPathIsTheSwingLegTrajectory) {
  for (const StepGait& step : gait_->steps()) {
    const guide::ArcLengthPath& path = step.swing_path;
    ASSERT_GT(path.length(), 0.1) << "step " << step.index;
    EXPECT_NEAR(path.duration(), step.touch_down - step.take_off, 1e-12);
    const int leg = legOffset(step.swing);
    for (double f = 0.0; f <= 1.0; f += 0.01) {
      const double tau = f * path.duration();
      const guide::Vector6d expected = gait_->joints(step.take_off + tau).segment<6>(leg);
      const guide::Vector6d actual = path.position(path.arcLength(tau));
      EXPECT_LT((actual - expected).cwiseAbs().maxCoeff(), 1e-6) << "step " << step.index;
      EXPECT_NEAR(path.tangent(path.arcLength(tau)).norm(), 1.0, 1e-12);
      EXPECT_NEAR(path.timeAt(path.arcLength(tau)), tau, 1e-7);
    }
  }
}

TEST_F(NominalGaitTest, StepStatesAreThePlanInTheSupportSoleFrame) {
  for (const StepGait& step : gait_->steps()) {
    const ComSample end = gait_->com().sample(step.touch_down);
    EXPECT_NEAR(step.goal.x.position, end.position.x() - step.support_sole.x(), 1e-12);
    EXPECT_NEAR(step.goal.y.position, end.position.y() - step.support_sole.y(), 1e-12);
    EXPECT_NEAR(step.goal.x.velocity, end.velocity.x(), 1e-12);
    EXPECT_NEAR(step.goal.y.velocity, end.velocity.y(), 1e-12);
    EXPECT_EQ(step.polygon.x_min, -0.057);
    EXPECT_EQ(step.polygon.x_max, 0.293);
    EXPECT_NEAR(step.polygon.y_max - step.polygon.y_min, 0.122, 1e-12);
    EXPECT_NE(gait_->stepAt(0.5 * (step.take_off + step.touch_down)), nullptr);
  }
  EXPECT_EQ(gait_->stepAt(0.5), nullptr);  // initial transfer: double support
}

// What the planner consumes is consistent: at the nominal duration, Problem 1 is feasible from
// the nominal x_0 to the nominal x_f in U, so the nominal pace is granted.
TEST_F(NominalGaitTest, PlannerGrantsTheNominalPace) {
  planning::OnlinePlanner planner({gait_->com().omega(), 5.0});
  for (const StepGait& step : gait_->steps()) {
    planning::PlanRequest request;
    request.start = step.start;
    request.goal = step.goal;
    request.polygon = step.polygon;
    request.target_time = step.touch_down - step.take_off;
    request.remaining_path = step.swing_path.length();
    planner.reset();
    const planning::PlanResult& result = planner.solve(request);
    EXPECT_EQ(result.status, planning::PlanStatus::granted) << "step " << step.index;
    EXPECT_NEAR(result.time, request.target_time, 1e-9) << "step " << step.index;
  }
}

TEST(NominalGaitPatients, ShortAndTallPatientsWalkWithinLimits) {
  for (double height : {1.60, 1.90}) {
    model::ModelParameters model_parameters;
    model_parameters.patient.height = height;
    model_parameters.patient.mass = 90.0;
    EXPECT_NO_THROW({
      const NominalGait gait = buildNominalGait(GaitParameters{}, model_parameters);
      EXPECT_LT(gait.ikStatistics().max_com_error, 1e-8);
    }) << "height "
       << height;
  }
}

// The IK solved on every 5th sample (the default) against every sample: the samples between
// are cubic Hermite interpolants of the solved q and v, so they differ from the IK's own
// solution by O(h^4) terms, here (5 ms) far below the IK's tolerance on the tasks.
TEST(NominalGaitPatients, StridedIkMatchesSolvingEverySample) {
  GaitParameters every;
  every.ik.stride = 1;
  const GaitParameters strided;  // default stride 5
  ASSERT_EQ(strided.ik.stride, 5);
  model::ModelParameters model_parameters;
  model_parameters.patient.height = 1.90;
  const NominalGait reference = buildNominalGait(every, model_parameters);
  const NominalGait gait = buildNominalGait(strided, model_parameters);
  ASSERT_EQ(gait.sampleCount(), reference.sampleCount());
  const Eigen::MatrixXd dq = gait.configurations() - reference.configurations();
  const Eigen::MatrixXd dv = gait.velocities() - reference.velocities();
  EXPECT_LT(dq.cwiseAbs().maxCoeff(), 1e-7);  // [m, rad]
  EXPECT_LT(dv.cwiseAbs().maxCoeff(), 1e-4);  // [m/s, rad/s]
  EXPECT_LT(gait.ikStatistics().max_com_error, 1e-8);
  std::printf("stride 5 against 1: max |dq| %.2e, max |dv| %.2e\n", dq.cwiseAbs().maxCoeff(),
              dv.cwiseAbs().maxCoeff());
}

TEST(NominalGaitPatients, UnreachableWalkIsRejectedWithAReason) {
  GaitParameters parameters;
  parameters.footsteps.step_length = 0.45;
  try {
    buildNominalGait(parameters, model::ModelParameters{});
    FAIL() << "a 0.45 m step was accepted";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_TRUE(message.find("t = ") != std::string::npos) << message;
  }
}

}  // namespace
}  // namespace exorehab::gait
