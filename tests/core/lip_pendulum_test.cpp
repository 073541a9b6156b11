// The closed-form pendulum of lip/pendulum.hpp against brute force: cosh/sinh solution, fine
// RK4 split at the kinks of the CoP (found by a scan of the profile, not by the quadratics of
// the implementation), and the semigroup property.
#include "exorehab/lip/pendulum.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "reference.hpp"

namespace {

using exorehab::lip::AxisState;
using exorehab::lip::SaturatedExponentialCop;
namespace lip = exorehab::lip;
namespace ref = exorehab::reference;
using ref::num;

std::string describe(AxisState s, const SaturatedExponentialCop& cop, double w, double T) {
  return "start={" + num(s.position) + ", " + num(s.velocity) + "} cop={a=" + num(cop.a) +
         ", b=" + num(cop.b) + ", u_min=" + num(cop.u_min) + ", u_max=" + num(cop.u_max) +
         "} omega=" + num(w) + " T=" + num(T);
}

double clipped(const SaturatedExponentialCop& cop, double w, double t) {
  return std::clamp(cop.a * std::exp(-w * t) + cop.b * std::exp(w * t), cop.u_min, cop.u_max);
}

// Size of the solution, for relative tolerances: the unstable mode grows like e^{wT}.
double magnitude(AxisState s, double u_abs, double w, double T) {
  return (std::abs(s.position) + std::abs(s.velocity) / w + u_abs + 1e-3) * std::exp(w * T);
}

// Realistic random profiles: monotone (given end values), with an interior extremum, or
// random coefficients; bounds sometimes tight around the extremum (four crossings).
struct Profile {
  AxisState start;
  SaturatedExponentialCop cop;
  double omega = 0.0;
  double duration = 0.0;
};

Profile randomProfile(ref::Rng& rng) {
  Profile p;
  p.omega = rng.uniform(2.5, 4.5);
  p.duration = rng.uniform(0.02, 3.0);
  p.start = {rng.uniform(-0.5, 0.5), rng.uniform(-1.0, 1.0)};
  const double w = p.omega, T = p.duration;
  const int mode = rng.integer(0, 2);
  if (mode == 0) {
    const double u0 = rng.uniform(-0.4, 0.4), uT = rng.uniform(-0.4, 0.4);
    const double E = std::exp(-w * T);
    p.cop.b = (uT - u0 * E) / (1.0 / E - E);
    p.cop.a = u0 - p.cop.b;
  } else if (mode == 1) {
    const double ts = rng.uniform(0.0, T);
    const double m = rng.uniform(-0.3, 0.3);
    p.cop.a = 0.5 * m * std::exp(w * ts);
    p.cop.b = 0.5 * m * std::exp(-w * ts);
  } else {
    p.cop.a = rng.uniform(-0.5, 0.5);
    p.cop.b = rng.uniform(-0.5, 0.5) * std::exp(-w * T * rng.uniform(0.0, 1.0));
  }
  p.cop.u_min = rng.uniform(-0.3, 0.05);
  p.cop.u_max = p.cop.u_min + rng.uniform(0.02, 0.4);
  return p;
}

AxisState rk4Reference(const Profile& p) {
  auto u = [&](double t) { return clipped(p.cop, p.omega, t); };
  std::vector<double> breaks = ref::signChanges(
      [&](double t) {
        return p.cop.a * std::exp(-p.omega * t) + p.cop.b * std::exp(p.omega * t) - p.cop.u_max;
      },
      0.0, p.duration, 3000);
  const std::vector<double> low = ref::signChanges(
      [&](double t) {
        return p.cop.a * std::exp(-p.omega * t) + p.cop.b * std::exp(p.omega * t) - p.cop.u_min;
      },
      0.0, p.duration, 3000);
  breaks.insert(breaks.end(), low.begin(), low.end());
  const int steps = std::max(200, static_cast<int>(std::ceil(4000.0 * p.duration)));
  return ref::rk4Piecewise(p.start, u, p.omega, p.duration, breaks, steps);
}

double uAbs(const SaturatedExponentialCop& cop) {
  return std::max(std::abs(cop.u_min), std::abs(cop.u_max));
}

TEST(NaturalFrequency, IsSqrtOfGravityOverHeight) {
  EXPECT_NEAR(lip::naturalFrequency(0.8), std::sqrt(9.81 / 0.8), 1e-14);
  EXPECT_NEAR(lip::naturalFrequency(0.72), std::sqrt(9.81 / 0.72), 1e-14);
  EXPECT_NEAR(lip::naturalFrequency(1.0, 9.0), 3.0, 1e-14);
}

TEST(Components, DefinitionsAndInverse) {
  static_assert(lip::comAcceleration(0.3, 0.1, 2.0) == 4.0 * (0.3 - 0.1));
  ref::Rng rng(11);
  for (int i = 0; i < 10'000; ++i) {
    const double w = rng.uniform(2.5, 4.5);
    const AxisState s{rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)};
    const double xi = lip::divergentComponent(s, w);
    const double zeta = lip::convergentComponent(s, w);
    ASSERT_NEAR(xi, s.position + s.velocity / w, 1e-15);
    ASSERT_NEAR(zeta, s.position - s.velocity / w, 1e-15);
    const AxisState back = lip::stateFromComponents(xi, zeta, w);
    ASSERT_NEAR(back.position, s.position, 1e-15) << "w=" << num(w);
    ASSERT_NEAR(back.velocity, s.velocity, 1e-14) << "w=" << num(w);
  }
}

// propagateConstantCop against the cosh/sinh solution and, on a subset, against RK4.
TEST(PropagateConstantCop, MatchesExactSolutionAndRk4) {
  ref::Rng rng(12);
  for (int i = 0; i < 10'000; ++i) {
    const double w = rng.uniform(2.5, 4.5);
    const double T = i < 50 ? 0.0 : rng.uniform(0.0, 3.0);
    const AxisState s{rng.uniform(-0.5, 0.5), rng.uniform(-1.0, 1.0)};
    const double u = rng.uniform(-0.3, 0.3);
    const AxisState got = lip::propagateConstantCop(s, u, w, T);
    const AxisState exact = ref::constantCopExact(s, u, w, T);
    const double tol = 1e-13 * magnitude(s, std::abs(u), w, T);
    const std::string where = "start={" + num(s.position) + ", " + num(s.velocity) +
                              "} u=" + num(u) + " omega=" + num(w) + " T=" + num(T);
    ASSERT_NEAR(got.position, exact.position, tol) << where;
    ASSERT_NEAR(got.velocity, exact.velocity, w * tol) << where;
    if (T == 0.0) {  // identity, to rounding of the component round trip
      ASSERT_NEAR(got.position, s.position, 1e-15) << where;
      ASSERT_NEAR(got.velocity, s.velocity, 1e-15 * w) << where;
    }
    if (i % 50 == 0 && T > 0.0) {
      const AxisState rk = ref::rk4(
          s, [u](double) { return u; }, w, 0.0, T, std::max(100, static_cast<int>(4000.0 * T)));
      const double rk_tol = 1e-9 * magnitude(s, std::abs(u), w, T);
      ASSERT_NEAR(got.position, rk.position, rk_tol) << where;
      ASSERT_NEAR(got.velocity, rk.velocity, w * rk_tol) << where;
    }
    // The header's component laws: xi(t) = u + e^{wt}(xi0 - u), zeta(t) = u + e^{-wt}(zeta0 - u).
    const double xi = lip::divergentComponent(got, w);
    const double zeta = lip::convergentComponent(got, w);
    ASSERT_NEAR(xi, u + std::exp(w * T) * (lip::divergentComponent(s, w) - u), 2 * tol) << where;
    // zeta = c - c'/w cancels the grown mode: its rounding scales with the state's size.
    ASSERT_NEAR(zeta, u + std::exp(-w * T) * (lip::convergentComponent(s, w) - u), 2 * tol)
        << where;
  }
}

TEST(EvaluateCop, IsTheClippedExponentialProfile) {
  ref::Rng rng(13);
  for (int i = 0; i < 10'000; ++i) {
    const Profile p = randomProfile(rng);
    const double t = rng.uniform(0.0, p.duration);
    const double want = clipped(p.cop, p.omega, t);
    const double got = lip::evaluateCop(p.cop, p.omega, t);
    ASSERT_NEAR(got, want, 1e-14 * (1.0 + std::abs(want)))
        << describe(p.start, p.cop, p.omega, p.duration) << " t=" << num(t);
    ASSERT_GE(got, p.cop.u_min);
    ASSERT_LE(got, p.cop.u_max);
  }
}

// The closed-form piecewise propagation against RK4 split at the kinks found by a scan.
TEST(PropagateSaturatedExponentialCop, MatchesPiecewiseRk4) {
  ref::Rng rng(14);
  int crossings_seen[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 1'500; ++i) {
    Profile p = randomProfile(rng);
    if (i % 5 == 0) {
      // Bounds tight around an interior minimum above zero: up to four crossings.
      const double ts = rng.uniform(0.2, 0.8) * p.duration;
      const double m = rng.uniform(0.02, 0.2);
      p.cop.a = 0.5 * m * std::exp(p.omega * ts);
      p.cop.b = 0.5 * m * std::exp(-p.omega * ts);
      const double top = std::min(clipped({p.cop.a, p.cop.b, -1e9, 1e9}, p.omega, 0.0),
                                  clipped({p.cop.a, p.cop.b, -1e9, 1e9}, p.omega, p.duration));
      p.cop.u_min = m + rng.uniform(0.0, 1.0) * (top - m) * 0.5;
      p.cop.u_max = p.cop.u_min + rng.uniform(0.1, 1.0) * (top - p.cop.u_min);
    }
    const AxisState got =
        lip::propagateSaturatedExponentialCop(p.start, p.cop, p.omega, p.duration);
    const AxisState want = rk4Reference(p);
    const double tol = 1e-9 * magnitude(p.start, uAbs(p.cop), p.omega, p.duration);
    ASSERT_NEAR(got.position, want.position, tol) << describe(p.start, p.cop, p.omega, p.duration);
    ASSERT_NEAR(got.velocity, want.velocity, p.omega * tol)
        << describe(p.start, p.cop, p.omega, p.duration);
    const auto profile = [&](double level) {
      return ref::signChanges(
          [&](double t) {
            return p.cop.a * std::exp(-p.omega * t) + p.cop.b * std::exp(p.omega * t) - level;
          },
          0.0, p.duration, 400);
    };
    const std::size_t n = profile(p.cop.u_min).size() + profile(p.cop.u_max).size();
    ++crossings_seen[std::min<std::size_t>(n, 4)];
  }
  // The sample exercises every piece structure, four crossings included.
  for (int n = 0; n <= 4; ++n) EXPECT_GT(crossings_seen[n], 0) << n << " crossings";
}

// Propagating over T1 then T2 (with the profile shifted by T1) equals propagating over T1 + T2.
TEST(PropagateSaturatedExponentialCop, SemigroupProperty) {
  ref::Rng rng(15);
  for (int i = 0; i < 10'000; ++i) {
    const Profile p = randomProfile(rng);
    const double split = rng.uniform(0.0, p.duration);
    const double w = p.omega;
    const SaturatedExponentialCop shifted{p.cop.a * std::exp(-w * split),
                                          p.cop.b * std::exp(w * split), p.cop.u_min, p.cop.u_max};
    const AxisState whole = lip::propagateSaturatedExponentialCop(p.start, p.cop, w, p.duration);
    const AxisState half = lip::propagateSaturatedExponentialCop(p.start, p.cop, w, split);
    const AxisState both =
        lip::propagateSaturatedExponentialCop(half, shifted, w, p.duration - split);
    const double tol = 1e-11 * magnitude(p.start, uAbs(p.cop), w, p.duration);
    ASSERT_NEAR(whole.position, both.position, tol)
        << describe(p.start, p.cop, w, p.duration) << " split=" << num(split);
    ASSERT_NEAR(whole.velocity, both.velocity, w * tol)
        << describe(p.start, p.cop, w, p.duration) << " split=" << num(split);
  }
}

// Hand-built structures: none saturated, always saturated, zero profile clipped to a bound,
// tangency to a bound, pure e^{-wt} and pure e^{wt}, zero duration.
TEST(PropagateSaturatedExponentialCop, CornerCases) {
  const double w = 3.4, T = 1.3;
  const AxisState s{0.05, -0.3};
  struct Case {
    const char* name;
    SaturatedExponentialCop cop;
  };
  const double ts = 0.6;  // minimum of the tangent profile
  const double m = 0.08;  // its value
  const double at = 0.5 * m * std::exp(w * ts), bt = 0.5 * m * std::exp(-w * ts);
  const std::vector<Case> cases = {
      {"never saturated", {0.02, 0.0004, -10.0, 10.0}},
      {"always at u_max", {0.5, 0.5, -0.1, 0.1}},
      {"always at u_min", {-0.5, -0.5, -0.1, 0.1}},
      {"zero profile clipped to u_min > 0", {0.0, 0.0, 0.02, 0.1}},
      {"zero profile clipped to u_max < 0", {0.0, 0.0, -0.1, -0.02}},
      {"zero profile inside", {0.0, 0.0, -0.1, 0.1}},
      {"tangent to u_min from above", {at, bt, m, 1.0}},
      {"tangent to u_max from above", {at, bt, -1.0, m}},
      {"pure decaying", {0.3, 0.0, -0.1, 0.1}},
      {"pure growing", {0.0, 0.3 * std::exp(-w * T), -0.1, 0.1}},
      {"degenerate bounds", {0.01, 0.001, 0.03, 0.03}},
  };
  for (const Case& c : cases) {
    const Profile p{s, c.cop, w, T};
    const AxisState got = lip::propagateSaturatedExponentialCop(s, c.cop, w, T);
    const AxisState want = rk4Reference(p);
    const double tol = 1e-9 * magnitude(s, uAbs(c.cop), w, T);
    EXPECT_NEAR(got.position, want.position, tol) << c.name << ": " << describe(s, c.cop, w, T);
    EXPECT_NEAR(got.velocity, want.velocity, w * tol) << c.name << ": " << describe(s, c.cop, w, T);
    const AxisState zero = lip::propagateSaturatedExponentialCop(s, c.cop, w, 0.0);
    EXPECT_NEAR(zero.position, s.position, 1e-15) << c.name;
    EXPECT_NEAR(zero.velocity, s.velocity, 1e-15 * w) << c.name;
  }
  // A profile clipped to a constant everywhere is the constant-CoP propagation.
  const AxisState constant = lip::propagateConstantCop(s, 0.1, w, T);
  const AxisState saturated = lip::propagateSaturatedExponentialCop(s, {0.5, 0.5, -0.1, 0.1}, w, T);
  EXPECT_NEAR(saturated.position, constant.position, 1e-12 * magnitude(s, 0.1, w, T));
  EXPECT_NEAR(saturated.velocity, constant.velocity, 1e-12 * w * magnitude(s, 0.1, w, T));
}

}  // namespace
