// Arc-length path (docs/design.md, "Virtual guide"), on an analytic swing trajectory written here.
#include "exorehab/guide/arc_length_path.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace exorehab::guide {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDuration = 0.9;  // single support [s]
constexpr double kPeriod = 1e-3;   // 1 kHz

// q(t) = q0 + A (1 - cos(pi r)) / 2 + B sin^2(pi r), r = t / T: at rest at both ends, with a
// non-zero acceleration there, and moving everywhere inside (A has no zero entry... except one,
// which the bump B alone drives).
struct SwingTrajectory {
  Vector6d q0 = (Vector6d() << -0.10, 0.02, 0.00, 0.05, 0.02, -0.01).finished();
  Vector6d a = (Vector6d() << 0.45, -0.03, 0.02, 0.00, -0.08, 0.02).finished();
  Vector6d b = (Vector6d() << 0.10, 0.02, 0.01, 0.65, 0.25, 0.00).finished();

  Vector6d position(double t) const {
    const double r = t / kDuration;
    const double sin_pr = std::sin(kPi * r);
    return q0 + a * 0.5 * (1.0 - std::cos(kPi * r)) + b * sin_pr * sin_pr;
  }
  Vector6d velocity(double t) const {
    const double r = t / kDuration;
    return (a * 0.5 * kPi * std::sin(kPi * r) + b * kPi * std::sin(2.0 * kPi * r)) / kDuration;
  }
  JointSamples samples() const {
    const int n = static_cast<int>(std::lround(kDuration / kPeriod)) + 1;
    JointSamples out(6, n);
    for (int k = 0; k < n; ++k) out.col(k) = position(k * kPeriod);
    return out;
  }
  JointSamples velocities() const {
    const int n = static_cast<int>(std::lround(kDuration / kPeriod)) + 1;
    JointSamples out(6, n);
    for (int k = 0; k < n; ++k) out.col(k) = velocity(k * kPeriod);
    return out;
  }
  // Reference s(t) by composite Simpson on the analytic speed, `cells` even.
  double arcLength(double t, int cells) const {
    const double h = t / cells;
    double sum = velocity(0.0).norm() + velocity(t).norm();
    for (int i = 1; i < cells; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * velocity(i * h).norm();
    return sum * h / 3.0;
  }
};

class ArcLengthPathTest : public ::testing::Test {
 protected:
  SwingTrajectory swing;
  ArcLengthPath path = ArcLengthPath::fromSamples(kPeriod, swing.samples());
};

TEST_F(ArcLengthPathTest, LengthMatchesFineQuadrature) {
  const double reference = swing.arcLength(kDuration, 2'000'000);
  EXPECT_NEAR(path.length(), reference, 1e-9 * reference);
  EXPECT_NEAR(path.duration(), kDuration, 1e-12);
  EXPECT_EQ(path.sampleCount(), 901);
}

TEST_F(ArcLengthPathTest, ArcLengthMatchesQuadratureInside) {
  for (double t : {0.001, 0.0137, 0.2, 0.45, 0.7003, 0.899}) {
    const double reference = swing.arcLength(t, 200'000);
    EXPECT_NEAR(path.arcLength(t), reference, 1e-9) << "t=" << t;
  }
}

TEST_F(ArcLengthPathTest, TangentHasUnitNorm) {
  const int n = 5000;
  for (int i = 0; i <= n; ++i) {
    const double sigma = path.length() * i / n;
    EXPECT_NEAR(path.tangent(sigma).norm(), 1.0, 1e-12) << "sigma=" << sigma;
  }
  // Exactly at the rest points too, and beyond the ends (clamped).
  EXPECT_NEAR(path.tangent(0.0).norm(), 1.0, 1e-12);
  EXPECT_NEAR(path.tangent(path.length()).norm(), 1.0, 1e-12);
  EXPECT_NEAR(path.tangent(-1.0).norm(), 1.0, 1e-12);
  EXPECT_NEAR(path.tangent(path.length() + 1.0).norm(), 1.0, 1e-12);
}

TEST_F(ArcLengthPathTest, PathOfArcLengthIsTheTrajectory) {
  for (int i = 0; i <= 9000; ++i) {
    const double t = kDuration * i / 9000.0;
    const Vector6d error = path.position(path.arcLength(t)) - swing.position(t);
    EXPECT_LT(error.cwiseAbs().maxCoeff(), 1e-6) << "t=" << t;
  }
}

TEST_F(ArcLengthPathTest, InverseArcLengthInvertsArcLength) {
  for (int i = 0; i <= 9000; ++i) {
    const double t = kDuration * i / 9000.0;
    EXPECT_NEAR(path.timeAt(path.arcLength(t)), t, 1e-9) << "t=" << t;
  }
  // Close to the rest points, where s grows quadratically.
  for (double t : {1e-7, 1e-6, 1e-5, 1e-4, kDuration - 1e-5, kDuration - 1e-7}) {
    EXPECT_NEAR(path.timeAt(path.arcLength(t)), t, 1e-9) << "t=" << t;
  }
  EXPECT_EQ(path.timeAt(0.0), 0.0);
  EXPECT_EQ(path.timeAt(path.length()), kDuration);
}

TEST_F(ArcLengthPathTest, ArcLengthIsMonotone) {
  double previous = -1.0;
  for (int i = 0; i <= 90'000; ++i) {
    const double s = path.arcLength(kDuration * i / 90'000.0);
    EXPECT_GT(s, previous) << "i=" << i;
    previous = s;
  }
}

// P is smooth in sigma, ends included: its finite-difference derivative is the unit tangent.
TEST_F(ArcLengthPathTest, TangentIsDerivativeOfPathEvenAtRest) {
  const double length = path.length();
  const double d = 1e-6 * length;
  for (double fraction : {0.0, 1e-5, 1e-3, 0.1, 0.5, 0.9, 0.999, 1.0 - 1e-5, 1.0}) {
    const double sigma = std::clamp(fraction * length, d, length - d);
    const Vector6d derivative = (path.position(sigma + d) - path.position(sigma - d)) / (2 * d);
    EXPECT_LT((derivative - path.tangent(sigma)).norm(), 1e-4) << "fraction=" << fraction;
  }
  // One-sided at the very ends, against the limit tangent.
  const Vector6d start = (path.position(d) - path.position(0.0)) / d;
  const Vector6d end = (path.position(length) - path.position(length - d)) / d;
  EXPECT_LT((start - path.tangent(0.0)).norm(), 1e-3);
  EXPECT_LT((end - path.tangent(length)).norm(), 1e-3);
}

TEST_F(ArcLengthPathTest, TangentIsNormalisedTrajectoryVelocity) {
  for (double t : {0.05, 0.3, 0.6, 0.85}) {
    const Vector6d expected = swing.velocity(t).normalized();
    EXPECT_LT((path.tangent(path.arcLength(t)) - expected).norm(), 1e-6) << "t=" << t;
    EXPECT_NEAR(path.speed(t), swing.velocity(t).norm(), 1e-6) << "t=" << t;
  }
}

TEST_F(ArcLengthPathTest, EvaluateAgreesWithSeparateQueries) {
  PathPoint point;
  for (double fraction : {0.0, 0.25, 0.5, 1.0}) {
    const double sigma = fraction * path.length();
    path.evaluate(sigma, point);
    EXPECT_DOUBLE_EQ(point.time, path.timeAt(sigma));
    EXPECT_EQ(point.position, path.position(sigma));
    EXPECT_EQ(point.tangent, path.tangent(sigma));
  }
  path.evaluate(std::nan(""), point);
  EXPECT_EQ(point.sigma, 0.0);
  EXPECT_TRUE(point.position.allFinite());
}

TEST_F(ArcLengthPathTest, HermiteFromExactVelocitiesAgrees) {
  const auto hermite = ArcLengthPath::fromHermite(kPeriod, swing.samples(), swing.velocities());
  EXPECT_NEAR(hermite.length(), path.length(), 1e-8);
  for (double t : {0.0, 0.1, 0.4, 0.77, kDuration}) {
    EXPECT_LT((hermite.position(hermite.arcLength(t)) - swing.position(t)).norm(), 1e-6);
  }
}

TEST(ArcLengthPathInput, RejectsBadInput) {
  const JointSamples two = JointSamples::Zero(6, 2);
  EXPECT_THROW(ArcLengthPath::fromSamples(0.0, two), std::invalid_argument);
  EXPECT_THROW(ArcLengthPath::fromSamples(-1e-3, two), std::invalid_argument);
  EXPECT_THROW(ArcLengthPath::fromSamples(1e-3, JointSamples::Zero(6, 1)), std::invalid_argument);
  JointSamples nan = two;
  nan(3, 1) = std::nan("");
  EXPECT_THROW(ArcLengthPath::fromSamples(1e-3, nan), std::invalid_argument);
  EXPECT_THROW(ArcLengthPath::fromHermite(1e-3, two, JointSamples::Zero(6, 3)),
               std::invalid_argument);
}

TEST(ArcLengthPathInput, EmptyAndConstantPathsAreHarmless) {
  const ArcLengthPath empty;
  EXPECT_EQ(empty.length(), 0.0);
  EXPECT_EQ(empty.position(0.3), Vector6d::Zero());
  const auto still = ArcLengthPath::fromSamples(1e-3, JointSamples::Ones(6, 10));
  EXPECT_EQ(still.length(), 0.0);
  EXPECT_EQ(still.position(0.0), Vector6d::Ones());
  EXPECT_EQ(still.tangent(0.0), Vector6d::Zero());
}

}  // namespace
}  // namespace exorehab::guide
