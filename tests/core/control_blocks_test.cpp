// Each control block against its equation (docs/design.md, "Virtual guide" to "Joint PD") on
// constructed cases.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>

#include <cmath>
#include <random>

#include "allocation_counter.hpp"
#include "exorehab/control/dcm_admittance.hpp"
#include "exorehab/control/stack_of_tasks.hpp"
#include "exorehab/guide/virtual_guide.hpp"

namespace {

using exorehab::guide::Vector6;
using namespace exorehab::control;

Vector6 randomVector(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Vector6 v;
  for (int i = 0; i < 6; ++i) v[i] = u(rng);
  return v;
}

// Eq. (2) recovers a known path velocity: a leg moving exactly along the path at v, on the
// set-point, has target velocity v; and the torque of eq. (1) at sigma' = v_t has no component
// along the path, whatever the state.
TEST(VirtualGuide, TargetVelocityRecoversKnownVelocityAndZeroesTangentialTorque) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    exorehab::guide::VirtualGuideGains gains{randomVector(rng, 50, 800), randomVector(rng, 1, 60)};
    const Vector6 set_point = randomVector(rng, -1, 1);
    const Vector6 tangent = randomVector(rng, -1, 1).normalized();
    const double v = std::uniform_real_distribution<double>(-2, 2)(rng);
    // On the path, moving along it.
    EXPECT_NEAR(exorehab::guide::targetVelocity(gains, set_point, tangent, set_point, tangent * v),
                v, 1e-12);
    // Anywhere: T^T tau(v_t) = 0.
    const Vector6 q = randomVector(rng, -1, 1);
    const Vector6 qd = randomVector(rng, -3, 3);
    const double vt = exorehab::guide::targetVelocity(gains, set_point, tangent, q, qd);
    const Vector6 tau = exorehab::guide::virtualGuideTorque(gains, set_point, tangent, vt, q, qd);
    EXPECT_NEAR(tangent.dot(tau), 0.0, 1e-9 * (1.0 + tau.norm()));
    // Eq. (1) term by term.
    const Vector6 expected = gains.stiffness.cwiseProduct(set_point - q) +
                             gains.damping.cwiseProduct(tangent * 0.3 - qd);
    EXPECT_LT(
        (exorehab::guide::virtualGuideTorque(gains, set_point, tangent, 0.3, q, qd) - expected)
            .norm(),
        1e-12);
  }
}

// The admittance law on the LIP: with the proportional part alone, e = xi - xi* decays as
// e^{-kp t} (integrated exactly per tick with the LIP's closed form).
TEST(DcmAdmittance, ProportionalErrorDynamicsMatchExponential) {
  const double omega = 3.4;
  const double dt = 1e-4;
  for (const double kp : {1.0, 2.5, 5.0}) {
    AdmittanceGains gains;
    gains.kp = kp;
    gains.ki = 0.0;
    gains.kd = 0.0;
    AdmittanceState state;
    // Reference: CoP u* = 0.05 constant, so xi*(t) = u* + e^{omega t} (xi*_0 - u*).
    const double u_ref = 0.05;
    const double xi_ref0 = 0.06;
    double xi = xi_ref0 + 0.01;  // initial error 1 cm
    double t = 0.0;
    for (int i = 0; i < 5000; ++i) {
      const double xi_ref = u_ref + std::exp(omega * t) * (xi_ref0 - u_ref);
      const double u = commandedCop(gains, omega, u_ref, xi_ref, xi, dt, state);
      xi = u + std::exp(omega * dt) * (xi - u);  // LIP DCM over one tick at constant CoP
      t += dt;
    }
    const double xi_ref = u_ref + std::exp(omega * t) * (xi_ref0 - u_ref);
    // Zero-order hold over dt perturbs the continuous rate by O(dt): 1e-3 relative here.
    EXPECT_NEAR((xi - xi_ref) / 0.01, std::exp(-kp * t), 2e-3) << "kp=" << kp;
  }
}

// The published derivative sign changes the error dynamics to (1 - omega kd) e' = -kp e:
// checked on the closed loop, and kd >= 1/omega is refused at configuration time.
TEST(DcmAdmittance, PublishedDerivativeSignSlowsErrorAndIsBounded) {
  const double omega = 3.4;
  const double dt = 1e-5;
  AdmittanceGains gains;
  gains.kp = 2.0;
  gains.ki = 0.0;
  gains.kd = 0.1;
  gains.convention = DerivativeConvention::published;
  EXPECT_NO_THROW(validate(gains, omega));
  AdmittanceState state;
  double xi = 0.01;  // reference xi* = 0 with u* = 0: e = xi
  for (int i = 0; i < 50000; ++i) {
    const double u = commandedCop(gains, omega, 0.0, 0.0, xi, dt, state);
    xi = u + std::exp(omega * dt) * (xi - u);
  }
  const double rate = gains.kp / (1.0 - omega * gains.kd);
  EXPECT_NEAR(xi / 0.01, std::exp(-rate * 0.5), 5e-3);
  gains.kd = 0.3;  // > 1/omega = 0.294 s
  EXPECT_THROW(validate(gains, omega), std::invalid_argument);
  gains.convention = DerivativeConvention::hrp4;
  EXPECT_NO_THROW(validate(gains, omega));
  gains.kp = -1.0;
  EXPECT_THROW(validate(gains, omega), std::invalid_argument);
}

// The leaky integral saturates at its limit.
TEST(DcmAdmittance, IntegralIsLeakyAndSaturated) {
  AdmittanceGains gains;
  gains.kp = 0.0;
  gains.ki = 10.0;
  gains.integral_limit = 0.02;
  gains.integral_leak = 0.0;
  AdmittanceState state;
  for (int i = 0; i < 100000; ++i) commandedCop(gains, 3.4, 0.0, 0.1, 0.0, 1e-3, state);
  EXPECT_DOUBLE_EQ(state.integral, 0.02);
  gains.integral_leak = 2.0;  // steady state of I' = e - leak I is e / leak = 0.005
  gains.integral_limit = 1.0;
  state = {};
  for (int i = 0; i < 20000; ++i) commandedCop(gains, 3.4, 0.0, 0.01, 0.0, 1e-3, state);
  EXPECT_NEAR(state.integral, 0.005, 1e-5);
}

// A higher level stays exact while a lower one is infeasible (conflicting), and the lower one
// is solved as well as it can be in the null space of the higher: compared with an
// independent construction by an explicit orthonormal null-space basis (SVD).
TEST(StackOfTasks, HigherLevelExactWhileLowerConflicts) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 18;
    StackOfTasks stack(n, {6, 3, 12});
    for (int k = 0; k < 3; ++k) {
      auto& l = stack.level(k);
      for (int i = 0; i < l.matrix.rows(); ++i) {
        for (int j = 0; j < n; ++j) l.matrix(i, j) = normal(rng);
        l.target[i] = normal(rng);
      }
    }
    // Level 2 contains rows that contradict level 0 exactly: infeasible together.
    stack.level(2).matrix.topRows(3) = stack.level(0).matrix.topRows(3);
    stack.level(2).target.head(3) = stack.level(0).target.head(3).array() + 1.0;
    ASSERT_EQ(stack.solve(), StackStatus::solved);
    EXPECT_LT(stack.level(0).residual, 1e-9);
    EXPECT_LT(stack.level(1).residual, 1e-9);  // 6 + 3 rows <= 18: both exact
    EXPECT_GT(stack.level(2).residual, 0.5);   // the conflict cannot be solved

    // Independent reference: x = x1 + Z y, Z a basis of null(A0; A1), y least squares.
    Eigen::MatrixXd a01(9, n);
    a01 << stack.level(0).matrix, stack.level(1).matrix;
    Eigen::VectorXd b01(9);
    b01 << stack.level(0).target, stack.level(1).target;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(a01, Eigen::ComputeFullV);
    const Eigen::VectorXd x1 = a01.completeOrthogonalDecomposition().solve(b01);
    const Eigen::MatrixXd z = svd.matrixV().rightCols(n - 9);
    const Eigen::MatrixXd a2 = stack.level(2).matrix;
    const Eigen::VectorXd y = (a2 * z).completeOrthogonalDecomposition().solve(
        Eigen::VectorXd(stack.level(2).target) - a2 * x1);
    const Eigen::VectorXd reference = x1 + z * y;
    const double reference_residual =
        (a2 * reference - Eigen::VectorXd(stack.level(2).target)).norm();
    // Where the reduced problem is well conditioned the damping is inactive: same optimum.
    // Otherwise the damped answer may be less optimal, but never worse than ignoring level 2.
    Eigen::JacobiSVD<Eigen::MatrixXd> reduced(a2 * z);
    const double smallest = reduced.singularValues().minCoeff();
    if (smallest > 10.0 * StackOfTasks::kDampingThreshold * a2.norm()) {
      EXPECT_NEAR(reference_residual, stack.level(2).residual, 1e-7);
    } else {
      EXPECT_LE(stack.level(2).residual,
                (a2 * x1 - Eigen::VectorXd(stack.level(2).target)).norm() + 1e-9);
    }
  }
}

// Every level against the explicit-basis reference, on the structures the walk uses (SoT2:
// 12 + 3 + 2 rows leave one free direction for a 12-row posture) and on rank-deficient levels
// (repeated rows), where the solver must take its damped / small-null-space paths.
TEST(StackOfTasks, MatchesExplicitNullSpaceReferenceLevelByLevel) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> normal;
  const std::vector<std::vector<int>> structures = {
      {12, 3, 2, 12}, {6, 3, 2, 12}, {12, 12}, {4, 4, 4, 12}, {18, 5}};
  int skipped = 0;
  for (const auto& rows : structures) {
    for (int trial = 0; trial < 50; ++trial) {
      const int n = 18;
      std::vector<Eigen::MatrixXd> a;
      std::vector<Eigen::VectorXd> b;
      for (const int r : rows) {
        Eigen::MatrixXd m(r, n);
        for (int i = 0; i < r; ++i)
          for (int j = 0; j < n; ++j) m(i, j) = normal(rng);
        Eigen::VectorXd t(r);
        for (int i = 0; i < r; ++i) t[i] = normal(rng);
        if (trial % 2 == 1 && r >= 4) {
          m.row(r - 1) = m.row(0) + m.row(1);  // rank deficient, consistent
          t[r - 1] = t[0] + t[1];
        }
        a.push_back(m);
        b.push_back(t);
      }
      StackOfTasks stack(n, {rows[0], rows[1]});
      if (rows.size() == 4) stack = StackOfTasks(n, {rows[0], rows[1], rows[2], rows[3]});
      for (std::size_t k = 0; k < rows.size(); ++k) {
        stack.level(static_cast<int>(k)).matrix = a[k];
        stack.level(static_cast<int>(k)).target = b[k];
      }
      ASSERT_EQ(stack.solve(), StackStatus::solved);
      const Eigen::VectorXd x = Eigen::VectorXd(stack.solution());
      // Reference: x_k = x_{k-1} + Z_{k-1} y_k, y_k the least-norm least-squares solution of
      // (A_k Z_{k-1}) y = b_k - A_k x_{k-1}, Z_k an orthonormal basis of null(A_0; ...; A_k).
      Eigen::VectorXd reference = Eigen::VectorXd::Zero(n);
      Eigen::MatrixXd z = Eigen::MatrixXd::Identity(n, n);
      bool damped = false;
      for (std::size_t k = 0; k < rows.size() && z.cols() > 0; ++k) {
        const Eigen::MatrixXd reduced = a[k] * z;
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(reduced, Eigen::ComputeFullV | Eigen::ComputeFullU);
        svd.setThreshold(1e-9);
        reference += z * svd.solve(b[k] - a[k] * reference);
        const int rank = static_cast<int>(svd.rank());
        // A kept direction below the damping threshold: the solver is meant to differ there.
        const double smallest = svd.singularValues()[rank - 1];
        if (smallest < 10.0 * StackOfTasks::kDampingThreshold * a[k].norm()) damped = true;
        z = (z * svd.matrixV().rightCols(z.cols() - rank)).eval();
      }
      if (damped) {
        ++skipped;
        continue;
      }
      EXPECT_LT((x - reference).norm(), 1e-7 * (1.0 + reference.norm()))
          << "structure of " << rows.size() << " levels, trial " << trial;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        EXPECT_NEAR(stack.level(static_cast<int>(k)).residual, (a[k] * reference - b[k]).norm(),
                    1e-7 * (1.0 + b[k].norm()));
      }
    }
  }
  EXPECT_LT(skipped, 25) << "most random problems are well conditioned and compared exactly";
}

TEST(StackOfTasks, SolveAllocatesNothingAndRejectsNaN) {
  StackOfTasks stack(18, {12, 3, 2, 12});
  std::mt19937_64 rng(4);
  std::normal_distribution<double> normal;
  for (int k = 0; k < 4; ++k) {
    auto& l = stack.level(k);
    for (int i = 0; i < l.matrix.rows(); ++i) {
      for (int j = 0; j < 18; ++j) l.matrix(i, j) = normal(rng);
      l.target[i] = normal(rng);
    }
  }
  long allocations = 0;
  {
    exorehab::testing::CountAllocations count;
    for (int i = 0; i < 100; ++i) stack.solve();
    allocations = count.news();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_LT(stack.level(0).residual, 1e-9);
  stack.level(1).target[0] = std::nan("");
  EXPECT_EQ(stack.solve(), StackStatus::invalid);
  EXPECT_THROW(StackOfTasks(30, {3}), std::invalid_argument);
  EXPECT_THROW(StackOfTasks(18, {0}), std::invalid_argument);
}

}  // namespace
