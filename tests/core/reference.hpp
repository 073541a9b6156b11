// Independent references for the tests of the lip and planning modules.
//
// Nothing here calls the code under test, and nothing uses its closed forms: the references
// are brute force (fine RK4, composite Simpson) and time discretisations (piecewise-constant
// controls on a grid, decided exactly as a point-in-zonotope test; a discretised QP solved by
// Newton on its dual). Where a discretisation cannot decide, the reference says so: every
// verdict carries an inner (sure) and an outer (possible) residual, and the tests compare only
// where both agree.
//
// Notation (docs/design.md, "LIP and DCM"): c'' = w^2 (c - u), xi = c + c'/w,
// zeta = c - c'/w, so that xi' = w (xi - u) and zeta' = -w (zeta - u). Integrating both over
// [0, T]:
//   xi(T)   = e^{wT} xi0 - w int_0^T e^{w(T-t)} u dt  =>  w int e^{-wt} u dt      = xi0 - E xi_f
//   zeta(T) = E zeta0 + w int_0^T e^{-w(T-t)} u dt    =>  w int e^{-w(T-t)} u dt  = zeta_f - E
//   zeta0
// with E = e^{-wT}: the terminal state fixes two linear moments of u. (The first test of
// feasible_times_test.cpp checks this derivation against RK4.)
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "exorehab/lip/pendulum.hpp"
#include "exorehab/planning/axis_problem.hpp"
#include "exorehab/planning/online_planner.hpp"

namespace exorehab::reference {

using lip::AxisState;
using planning::AxisProblem;

// ---------------------------------------------------------------------------------------------
// Random numbers and printing.

/// Seeded generator: every test names its seed, so a failure is reproducible.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

 private:
  std::mt19937_64 engine_;
};

/// Shortest decimal that reads back to the same double.
inline std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

inline std::string describe(const AxisProblem& p) {
  return "AxisProblem{omega=" + num(p.omega) + ", start={" + num(p.start.position) + ", " +
         num(p.start.velocity) + "}, goal={" + num(p.goal.position) + ", " + num(p.goal.velocity) +
         "}, u_min=" + num(p.u_min) + ", u_max=" + num(p.u_max) + "}";
}

/// The request as a line of `exorehab plan` input, so that a failure can be replayed there.
inline std::string describe(const planning::PlannerModel& m, const planning::PlanRequest& r) {
  return "{\"omega\": " + num(m.omega) + ", \"horizon\": " + num(m.horizon) + ", \"x0\": [" +
         num(r.start.x.position) + ", " + num(r.start.y.position) + ", " + num(r.start.x.velocity) +
         ", " + num(r.start.y.velocity) + "], \"xf\": [" + num(r.goal.x.position) + ", " +
         num(r.goal.y.position) + ", " + num(r.goal.x.velocity) + ", " + num(r.goal.y.velocity) +
         "], \"polygon\": [" + num(r.polygon.x_min) + ", " + num(r.polygon.x_max) + ", " +
         num(r.polygon.y_min) + ", " + num(r.polygon.y_max) +
         "], \"target_time\": " + num(r.target_time) + "}  remaining_path=" + num(r.remaining_path);
}

inline AxisProblem axisX(const planning::PlannerModel& m, const planning::PlanRequest& r) {
  return {m.omega, r.start.x, r.goal.x, r.polygon.x_min, r.polygon.x_max};
}
inline AxisProblem axisY(const planning::PlannerModel& m, const planning::PlanRequest& r) {
  return {m.omega, r.start.y, r.goal.y, r.polygon.y_min, r.polygon.y_max};
}

// ---------------------------------------------------------------------------------------------
// The pendulum by brute force.

/// Exact solution of c'' = w^2 (c - u) for a constant u, in the cosh/sinh form.
inline AxisState constantCopExact(AxisState s, double u, double w, double t) {
  const double ch = std::cosh(w * t);
  const double sh = std::sinh(w * t);
  return {u + (s.position - u) * ch + s.velocity / w * sh,
          (s.position - u) * w * sh + s.velocity * ch};
}

/// Classical RK4 on (c, c') over [t0, t0 + duration] with `steps` equal steps; cop(t) [m].
template <class Cop>
AxisState rk4(AxisState s, const Cop& cop, double w, double t0, double duration, int steps) {
  const double h = duration / steps;
  const double w2 = w * w;
  double c = s.position;
  double v = s.velocity;
  for (int i = 0; i < steps; ++i) {
    const double t = t0 + h * i;
    const double u0 = cop(t);
    const double um = cop(t + 0.5 * h);
    const double u1 = cop(t + h);
    const double k1c = v, k1v = w2 * (c - u0);
    const double k2c = v + 0.5 * h * k1v, k2v = w2 * (c + 0.5 * h * k1c - um);
    const double k3c = v + 0.5 * h * k2v, k3v = w2 * (c + 0.5 * h * k2c - um);
    const double k4c = v + h * k3v, k4v = w2 * (c + h * k3c - u1);
    c += h / 6.0 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  return {c, v};
}

/// Times in (t0, t1) where f changes sign, from a scan of `grid` cells refined by bisection.
template <class F>
std::vector<double> signChanges(const F& f, double t0, double t1, int grid) {
  std::vector<double> out;
  double a = t0;
  double fa = f(a);
  for (int i = 1; i <= grid; ++i) {
    const double b = i == grid ? t1 : t0 + (t1 - t0) * i / grid;
    const double fb = f(b);
    if ((fa < 0.0) != (fb < 0.0)) {
      double lo = a, hi = b;
      for (int k = 0; k < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(hi)); ++k) {
        const double mid = 0.5 * (lo + hi);
        if ((f(mid) < 0.0) == (fa < 0.0)) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      out.push_back(0.5 * (lo + hi));
    }
    a = b;
    fa = fb;
  }
  return out;
}

/// RK4 split at the given breakpoints (kinks or jumps of the CoP), each piece with steps
/// proportional to its length: the classical order is kept across the kinks.
template <class Cop>
AxisState rk4Piecewise(AxisState s, const Cop& cop, double w, double duration,
                       std::vector<double> breaks, int steps_total) {
  breaks.push_back(0.0);
  breaks.push_back(duration);
  std::sort(breaks.begin(), breaks.end());
  for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double len = breaks[i + 1] - breaks[i];
    if (len <= 0.0) continue;
    const int steps = std::max(8, static_cast<int>(std::ceil(steps_total * len / duration)));
    s = rk4(s, cop, w, breaks[i], len, steps);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Moments fixed by the boundary conditions (derived in the header comment).

struct Moments {
  double first = 0.0;   ///< w int_0^T e^{-wt} u dt [m]
  double second = 0.0;  ///< w int_0^T e^{-w(T-t)} u dt [m]
};

inline Moments boundaryMoments(const AxisProblem& p, double T) {
  const double w = p.omega;
  const double E = std::exp(-w * T);
  const double xi0 = p.start.position + p.start.velocity / w;
  const double zeta0 = p.start.position - p.start.velocity / w;
  const double xif = p.goal.position + p.goal.velocity / w;
  const double zetaf = p.goal.position - p.goal.velocity / w;
  return {xi0 - E * xif, zetaf - E * zeta0};
}

// ---------------------------------------------------------------------------------------------
// Reachability at a fixed duration: an exact decision for piecewise-constant controls.
//
// With u = u_min + (u_max - u_min) s(t), s in [0, 1], the normalised moments
//   x = (first - u_min (1 - E)) / W,  y = (second - u_min (1 - E)) / W
// must be those of some s. For s constant on N cells, (x, y) ranges over the zonotope
// sum_i [0, 1] g_i with g_i = (w int_cell e^{-wt}, w int_cell e^{-w(T-t)}): an exact LP. All g_i
// lie in the open first quadrant with angles increasing in i, so the zonotope's boundary is the
// chain of partial sums V_k = g_0 + ... + g_{k-1} (s = 1 on the first k cells, "lower" chain)
// and its mirror image (x, y) -> (y, x) (s = 1 on the last k cells). V_k telescopes to
//   V_k = (1 - e^{-w t_k}, e^{-w (T - t_k)} - E).
// The zonotope is inside the reachable set of all measurable controls (inner bound). An outer
// bound is the intersection of the supporting lines through each V_k with direction g(t_k):
// for the normal n perpendicular to g(t_k), the support function max_s int s (n . g(t)) is
// attained by the control switching at t_k, whose moments are V_k (LP duality). The true set
// lies between the two polygons, which differ by O(w^2 h^2).
//
// Residuals are signed perpendicular distances (>= 0 inside) in normalised units; only the few
// edges and supporting lines around the point are evaluated, the cell being located from the
// better-conditioned coordinate, so a test costs O(1) whatever N.

struct Residual {
  double inner = 0.0;  ///< >= 0: a piecewise-constant control on the grid reaches x_f (sure)
  double outer = 0.0;  ///< < 0: no measurable control reaches x_f (sure)
};

/// Rounding allowance of the residuals (normalised units).
inline constexpr double kResidualRoundoff = 1e-12;

/// Default grid of the fast decision: 2^20 cells put the two polygons about 1e-10 apart.
inline constexpr long kFineCells = 1L << 20;

class ZonotopeReach {
 public:
  ZonotopeReach(double omega, double duration, long cells)
      : w_(omega),
        T_(duration),
        n_(cells),
        h_(duration / static_cast<double>(cells)),
        E_(std::exp(-omega * duration)),
        span_(-std::expm1(-omega * duration)) {}

  double span() const { return span_; }

  /// Residuals of the normalised moments (x, y).
  Residual residual(double x, double y) const {
    const double domain = std::min(std::min(x, span_ - x), std::min(y, span_ - y));
    const Residual lower = lowerChain(x, y);
    const Residual upper = lowerChain(y, x);  // the mirror chain
    return {std::min(domain, std::min(lower.inner, upper.inner)),
            std::min(domain, std::min(lower.outer, upper.outer))};
  }

 private:
  struct Vertex {
    double x, y;    // V_k
    double gx, gy;  // tangent direction g(t_k)
  };

  Vertex vertex(long k) const {
    const double t = k >= n_ ? T_ : h_ * static_cast<double>(k);
    const double em = std::expm1(-w_ * t);       // e^{-wt} - 1
    const double e2 = std::exp(-w_ * (T_ - t));  // e^{-w(T-t)}
    return {-em, e2 - E_, 1.0 + em, e2};
  }

  long locate(double x, double y) const {
    const double cx = std::clamp(x, 0.0, span_);
    const double cy = std::clamp(y, 0.0, span_);
    const double tx = -std::log1p(-cx) / w_;        // the chain has abscissa x at t = tx
    const double ty = T_ + std::log(cy + E_) / w_;  // and ordinate y at t = ty
    // Slope of the chain at t is e^{-w(T - 2t)}: below 1 for t < T/2, where x resolves t.
    const double t = tx <= 0.5 * T_ ? tx : ty;
    const double k = std::floor(t / h_);
    return std::clamp(static_cast<long>(std::clamp(k, 0.0, static_cast<double>(n_))), 0L, n_ - 1);
  }

  // Lower chain: the set lies to the left of the chain travelled from (0, 0) to (span, span).
  Residual lowerChain(double x, double y) const {
    const long k = locate(x, y);
    const long first = std::max(0L, k - 1);
    const long last = std::min(n_, k + 2);
    Residual r{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    Vertex prev = vertex(first);
    r.outer = std::min(r.outer, lineDistance(prev.x, prev.y, prev.gx, prev.gy, x, y));
    for (long j = first + 1; j <= last; ++j) {
      const Vertex next = vertex(j);
      r.inner =
          std::min(r.inner, lineDistance(prev.x, prev.y, next.x - prev.x, next.y - prev.y, x, y));
      r.outer = std::min(r.outer, lineDistance(next.x, next.y, next.gx, next.gy, x, y));
      prev = next;
    }
    return r;
  }

  // Signed distance of (x, y) to the line through (px, py) with direction (dx, dy); > 0 left.
  static double lineDistance(double px, double py, double dx, double dy, double x, double y) {
    const double norm = std::sqrt(dx * dx + dy * dy);  // |d| <= e^{wT}: no overflow
    if (!(norm > 0.0)) return std::numeric_limits<double>::infinity();
    return (dx * (y - py) - dy * (x - px)) / norm;
  }

  double w_, T_;
  long n_;
  double h_, E_, span_;
};

/// Normalised moments (x, y) of the problem at duration T.
struct NormalisedMoments {
  double x = 0.0;
  double y = 0.0;
};

inline NormalisedMoments normalisedMoments(const AxisProblem& p, double T) {
  const Moments m = boundaryMoments(p, T);
  const double span = -std::expm1(-p.omega * T);
  const double width = p.u_max - p.u_min;
  return {(m.first - p.u_min * span) / width, (m.second - p.u_min * span) / width};
}

/// Inner/outer residuals of reaching p.goal from p.start in exactly T.
inline Residual reachability(const AxisProblem& p, double T, long cells = kFineCells) {
  const NormalisedMoments m = normalisedMoments(p, T);
  return ZonotopeReach(p.omega, T, cells).residual(m.x, m.y);
}

/// Verdict of the reference at one duration.
enum class Verdict { reachable, unreachable, undecided };

inline Verdict verdict(const Residual& r) {
  if (r.inner > kResidualRoundoff) return Verdict::reachable;
  if (r.outer < -kResidualRoundoff) return Verdict::unreachable;
  return Verdict::undecided;
}

/// The plainest form of the same LP, for checking the fast one: the zonotope of N generators
/// each computed from its own cell integral, its vertices by sorting the generators by angle,
/// then point-in-convex-polygon over all 2N edges. O(N log N). Returns the smallest signed
/// distance to an edge (>= 0 inside).
inline double zonotopeResidualBruteForce(const AxisProblem& p, double T, int cells) {
  const double w = p.omega;
  const double h = T / cells;
  struct Gen {
    double x, y;
  };
  std::vector<Gen> g(static_cast<std::size_t>(cells));
  for (int i = 0; i < cells; ++i) {
    const double t0 = h * i;
    const double t1 = i + 1 == cells ? T : h * (i + 1);
    g[static_cast<std::size_t>(i)] = {std::exp(-w * t0) - std::exp(-w * t1),
                                      std::exp(-w * (T - t1)) - std::exp(-w * (T - t0))};
  }
  std::sort(g.begin(), g.end(),
            [](const Gen& a, const Gen& b) { return std::atan2(a.y, a.x) < std::atan2(b.y, b.x); });
  // Counter-clockwise boundary: increasing angle from the origin, then the same generators
  // negated from the far corner.
  std::vector<Gen> poly;
  poly.reserve(2 * g.size());
  Gen v{0.0, 0.0};
  for (const Gen& e : g) {
    poly.push_back(v);
    v = {v.x + e.x, v.y + e.y};
  }
  for (const Gen& e : g) {
    poly.push_back(v);
    v = {v.x - e.x, v.y - e.y};
  }
  const NormalisedMoments m = normalisedMoments(p, T);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Gen a = poly[i];
    const Gen b = poly[(i + 1) % poly.size()];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double norm = std::hypot(dx, dy);
    if (norm <= 0.0) continue;
    best = std::min(best, (dx * (m.y - a.y) - dy * (m.x - a.x)) / norm);
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// The feasible-time set by scanning durations.

struct Span {
  double lower = 0.0;
  double upper = 0.0;
};

/// The reference's picture of TT on (0, horizon]: `inner` intervals are made of durations the
/// inner residual certifies (their end points are certified too), `outer` intervals contain
/// every duration the outer residual does not exclude, as far as the scan sees.
struct FeasibleTimesReference {
  std::vector<Span> inner;
  std::vector<Span> outer;
  std::vector<double> grid;      ///< the scanned durations
  std::vector<Residual> values;  ///< the residuals there
};

/// Scans `grid` durations (plus three short ones) with residual(T) -> Residual, and bisects
/// each sign change of each residual. Isolated points are not intervals.
template <class F>
FeasibleTimesReference scanFeasibleTimes(const F& residual, double horizon, int grid) {
  FeasibleTimesReference out;
  out.grid = {1e-5 * horizon, 1e-4 * horizon, 1e-3 * horizon};
  for (int j = 1; j <= grid; ++j) {
    const double t = j == grid ? horizon : horizon * j / grid;
    if (t > out.grid.back()) out.grid.push_back(t);
  }
  std::vector<Residual>& r = out.values;
  r.reserve(out.grid.size());
  for (double t : out.grid) r.push_back(residual(t));

  auto build = [&](bool inner_side, std::vector<Span>& spans) {
    auto ok = [&](const Residual& v) { return inner_side ? v.inner >= 0.0 : v.outer >= 0.0; };
    // The feasible-side end of a bisected bracket is kept for inner (certified), the
    // infeasible-side one for outer (conservative).
    auto bisect = [&](double lo, double hi, bool lo_ok) {
      for (int k = 0; k < 60 && hi - lo > 1e-13; ++k) {
        const double mid = 0.5 * (lo + hi);
        if (ok(residual(mid)) == lo_ok) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      const bool keep_ok_side = inner_side;
      return (lo_ok == keep_ok_side) ? lo : hi;
    };
    bool open = false;
    double start = 0.0;
    for (std::size_t i = 0; i < out.grid.size(); ++i) {
      const bool now = ok(r[i]);
      if (i == 0) {
        if (now) {
          open = true;
          start = inner_side ? out.grid[0] : 0.0;
        }
        continue;
      }
      const bool before = ok(r[i - 1]);
      if (now && !before) {
        open = true;
        start = bisect(out.grid[i - 1], out.grid[i], false);
      } else if (!now && before) {
        const double end = bisect(out.grid[i - 1], out.grid[i], true);
        if (end > start) spans.push_back({start, end});
        open = false;
      }
    }
    if (open && horizon > start) spans.push_back({start, horizon});
  };
  build(true, out.inner);
  build(false, out.outer);
  return out;
}

/// Residual of the 2-D problem: both axes at once.
struct PlanarReach {
  AxisProblem x, y;
  long cells = kFineCells;
  Residual operator()(double T) const {
    const Residual rx = reachability(x, T, cells);
    const Residual ry = reachability(y, T, cells);
    // Sign is what matters; both are in their own normalised units.
    return {std::min(rx.inner, ry.inner), std::min(rx.outer, ry.outer)};
  }
};

struct AxisReach {
  AxisProblem p;
  long cells = kFineCells;
  Residual operator()(double T) const { return reachability(p, T, cells); }
};

/// Point of a set of spans nearest to t; ties to the later time. NaN when empty.
inline double nearestPoint(const std::vector<Span>& spans, double t) {
  double best = std::numeric_limits<double>::quiet_NaN();
  double best_d = std::numeric_limits<double>::infinity();
  for (const Span& s : spans) {
    const double p = std::clamp(t, s.lower, s.upper);
    const double d = std::abs(p - t);
    if (d < best_d || (d == best_d && p > best)) {
      best = p;
      best_d = d;
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Minimum energy: a discretised QP, solved by Newton's method on its two-multiplier dual.
//
//   min  h sum u_i^2   s.t.  sum u_i g_i = m (two moments),  u_min <= u_i <= u_max
// Dual: u_i(l) = clip(l . g_i / (2h)), D(l) = h sum (u_i^2 - u_i l . g_i / h) + l . m, concave,
// grad = m - sum u_i g_i. Its optimum J_N is an upper bound of the continuous optimum J*
// (piecewise-constant controls are a subset); the continuous dual at the same multipliers,
// integrated by Simpson, is a lower bound (weak duality). J* lies in between.

struct EnergyReference {
  bool converged = false;
  double cost = 0.0;         ///< J_N: discrete optimum (upper bound of J*) [m^2 s]
  double lower_bound = 0.0;  ///< continuous dual at the discrete multipliers (<= J*) [m^2 s]
  double residual = 0.0;     ///< |sum u_i g_i - m| at the end [m]
  int iterations = 0;
  std::vector<double> control;  ///< u_i on the cells [m]
  double lambda1 = 0.0, lambda2 = 0.0;
};

template <class F>
double simpsonPiecewise(const F& f, double a, double b, const std::vector<double>& breaks,
                        int panels_per_second, int min_panels = 16);

inline EnergyReference minimumEnergyQp(const AxisProblem& p, double T, int cells) {
  EnergyReference out;
  const double w = p.omega;
  const double h = T / cells;
  const Moments m = boundaryMoments(p, T);
  const double one_minus_r = -std::expm1(-w * h);
  std::vector<double> g1(static_cast<std::size_t>(cells)), g2(g1.size());
  for (int i = 0; i < cells; ++i) {
    g1[static_cast<std::size_t>(i)] = std::exp(-w * h * i) * one_minus_r;
    g2[static_cast<std::size_t>(i)] = std::exp(-w * (T - h * (i + 1))) * one_minus_r;
  }
  std::vector<double> u(g1.size());
  struct Eval {
    double dual, grad1, grad2, h11, h12, h22;
  };
  auto evaluate = [&](double l1, double l2, bool store) {
    Eval e{l1 * m.first + l2 * m.second, m.first, m.second, 0.0, 0.0, 0.0};
    for (std::size_t i = 0; i < g1.size(); ++i) {
      const double q = (l1 * g1[i] + l2 * g2[i]) / h;
      const double free_u = 0.5 * q;
      const double ui = std::clamp(free_u, p.u_min, p.u_max);
      e.dual += h * (ui * ui - ui * q);
      e.grad1 -= ui * g1[i];
      e.grad2 -= ui * g2[i];
      if (free_u > p.u_min && free_u < p.u_max) {
        e.h11 -= g1[i] * g1[i] / (2.0 * h);
        e.h12 -= g1[i] * g2[i] / (2.0 * h);
        e.h22 -= g2[i] * g2[i] / (2.0 * h);
      }
      if (store) u[i] = ui;
    }
    return e;
  };
  // Start from the unconstrained optimum (every cell free).
  double a11 = 0.0, a12 = 0.0, a22 = 0.0;
  for (std::size_t i = 0; i < g1.size(); ++i) {
    a11 += g1[i] * g1[i] / (2.0 * h);
    a12 += g1[i] * g2[i] / (2.0 * h);
    a22 += g2[i] * g2[i] / (2.0 * h);
  }
  const double det0 = a11 * a22 - a12 * a12;
  double l1 = (a22 * m.first - a12 * m.second) / det0;
  double l2 = (a11 * m.second - a12 * m.first) / det0;
  const double scale = std::max({1e-3, std::abs(p.u_min), std::abs(p.u_max)});
  Eval e = evaluate(l1, l2, false);
  for (int it = 0; it < 300; ++it) {
    out.iterations = it;
    const double gnorm = std::hypot(e.grad1, e.grad2);
    if (gnorm <= 1e-15 * scale) break;
    // Newton direction on the concave dual; gradient direction when the Hessian is singular.
    double d1 = e.grad1, d2 = e.grad2;
    const double det = e.h11 * e.h22 - e.h12 * e.h12;
    if (det > 1e-300 && e.h11 < 0.0) {
      d1 = -(e.h22 * e.grad1 - e.h12 * e.grad2) / det;
      d2 = -(e.h11 * e.grad2 - e.h12 * e.grad1) / det;
    } else {
      const double step = 1.0 / std::max(1e-12, std::abs(a11) + std::abs(a22));
      d1 *= step;
      d2 *= step;
    }
    const double slope = d1 * e.grad1 + d2 * e.grad2;
    double alpha = 1.0;
    bool moved = false;
    for (int ls = 0; ls < 60; ++ls) {
      const Eval trial = evaluate(l1 + alpha * d1, l2 + alpha * d2, false);
      if (trial.dual >= e.dual + 1e-4 * alpha * slope) {
        l1 += alpha * d1;
        l2 += alpha * d2;
        moved = trial.dual > e.dual || std::hypot(trial.grad1, trial.grad2) < gnorm;
        e = trial;
        break;
      }
      alpha *= 0.5;
    }
    if (!moved) break;
  }
  e = evaluate(l1, l2, true);
  out.residual = std::hypot(e.grad1, e.grad2);
  out.converged = out.residual <= 1e-12 * scale;
  out.lambda1 = l1;
  out.lambda2 = l2;
  out.control = u;
  double cost = 0.0;
  for (double ui : u) cost += h * ui * ui;
  out.cost = cost;
  // Continuous dual at (l1, l2): q(t) = w (l1 e^{-wt} + l2 e^{-w(T-t)}), by Simpson on the
  // pieces between the kinks of min_u (u^2 - u q) (where q/2 crosses a bound).
  auto q_of = [&](double t) { return w * (l1 * std::exp(-w * t) + l2 * std::exp(-w * (T - t))); };
  auto phi = [&](double t) {
    const double q = q_of(t);
    const double ui = std::clamp(0.5 * q, p.u_min, p.u_max);
    return ui * ui - ui * q;
  };
  std::vector<double> kinks =
      signChanges([&](double t) { return 0.5 * q_of(t) - p.u_max; }, 0.0, T, 2000);
  const std::vector<double> low =
      signChanges([&](double t) { return 0.5 * q_of(t) - p.u_min; }, 0.0, T, 2000);
  kinks.insert(kinks.end(), low.begin(), low.end());
  std::sort(kinks.begin(), kinks.end());
  out.lower_bound = simpsonPiecewise(phi, 0.0, T, kinks, static_cast<int>(4.0 * cells / T)) +
                    l1 * m.first + l2 * m.second;
  return out;
}

/// Checks a solver's cost against the QP bracket; "" when inside. A control that meets the
/// moments only to r undercuts the dual bound by up to |l . r|: the plan-end tolerance
/// (1e-9 m) is allowed on each moment, on top of rounding.
inline std::string costBracketError(double cost, const EnergyReference& qp, double tolerance) {
  const double rounding = 1e-12 + 1e-10 * qp.cost;
  const double lower =
      qp.lower_bound - rounding - (std::abs(qp.lambda1) + std::abs(qp.lambda2)) * tolerance;
  const double upper = qp.cost + rounding;
  if (cost >= lower && cost <= upper) return "";
  return "cost " + num(cost) + " outside the reference bracket [" + num(qp.lower_bound) + ", " +
         num(qp.cost) + "] (continuous dual bound, discretised QP optimum; allowed [" + num(lower) +
         ", " + num(upper) + "])";
}

// ---------------------------------------------------------------------------------------------
// Independent propagation of a sampled control u(t).

/// Times in (0, T) where u(t) enters or leaves a bound (a kink) or jumps, found by a scan of
/// `grid` cells and bisection. Between two of them u is smooth.
template <class U>
std::vector<double> controlBreaks(const U& u, double T, double u_min, double u_max, int grid) {
  const double tol = 1e-12 * std::max(1.0, u_max - u_min);
  auto state = [&](double t) {
    const double v = u(t);
    return v >= u_max - tol ? 1 : (v <= u_min + tol ? -1 : 0);
  };
  std::vector<double> out;
  double a = 0.0;
  int sa = state(a);
  for (int i = 1; i <= grid; ++i) {
    const double b = i == grid ? T : T * i / grid;
    const int sb = state(b);
    // Every change of state in the cell: a kink (bound <-> free) or a switch (bound <-> bound);
    // a cell may hold several (a short free piece between the two bounds).
    double from = a;
    int s_from = sa;
    for (int guard = 0; guard < 8 && s_from != sb; ++guard) {
      double lo = from, hi = b;
      for (int k = 0; k < 80 && hi - lo > 1e-15; ++k) {
        const double mid = 0.5 * (lo + hi);
        if (state(mid) == s_from) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      out.push_back(0.5 * (lo + hi));
      from = hi;
      s_from = state(hi);
    }
    a = b;
    sa = sb;
  }
  return out;
}

/// Composite Simpson of f on [a, b] with `panels` (even) panels. The end values are taken a
/// hair inside [a, b] (one-sided limits), so that a jump located at a or b by bisection is
/// not sampled on the wrong side.
template <class F>
double simpson(const F& f, double a, double b, int panels) {
  if (!(b > a)) return 0.0;
  if (panels % 2) ++panels;
  const double h = (b - a) / panels;
  const double hair = std::min(1e-3 * h, 1e-12 * std::max(1.0, std::abs(b)));
  double s = f(a + hair) + f(b - hair);
  for (int i = 1; i < panels; ++i) s += (i % 2 == 1 ? 4.0 : 2.0) * f(a + h * i);
  return s * h / 3.0;
}

/// Simpson over the smooth pieces between sorted `breaks` in [a, b].
template <class F>
double simpsonPiecewise(const F& f, double a, double b, const std::vector<double>& breaks,
                        int panels_per_second, int min_panels) {
  std::vector<double> pts{a};
  for (double t : breaks) {
    if (t > a && t < b) pts.push_back(t);
  }
  pts.push_back(b);
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const int panels = std::max(
        min_panels, static_cast<int>(std::ceil((pts[i + 1] - pts[i]) * panels_per_second)));
    s += simpson(f, pts[i], pts[i + 1], panels);
  }
  return s;
}

/// State at time t of the pendulum driven by u from the plan's end points, each component in
/// its stable direction: zeta forward from x0, xi backward from x_f.
///   zeta(t) = e^{-wt} zeta0 + w int_0^t e^{-w(t-s)} u ds,
///   xi(t)   = e^{-w(T-t)} xi_f + w int_t^T e^{-w(s-t)} u ds.
/// At t = 0, xi(0) must equal xi0; at t = T, zeta(T) must equal zeta_f: these two residuals
/// are the independent terminal check of a control.
struct Components {
  double xi = 0.0;
  double zeta = 0.0;
};

template <class U>
Components componentsAt(const U& u, const AxisProblem& p, double T, double t,
                        const std::vector<double>& breaks, int panels_per_second) {
  const double w = p.omega;
  const double xif = p.goal.position + p.goal.velocity / w;
  const double zeta0 = p.start.position - p.start.velocity / w;
  const double fwd = simpsonPiecewise([&](double s) { return w * std::exp(-w * (t - s)) * u(s); },
                                      0.0, t, breaks, panels_per_second);
  const double bwd = simpsonPiecewise([&](double s) { return w * std::exp(-w * (s - t)) * u(s); },
                                      t, T, breaks, panels_per_second);
  return {std::exp(-w * (T - t)) * xif + bwd, std::exp(-w * t) * zeta0 + fwd};
}

// ---------------------------------------------------------------------------------------------
// Random problems of realistic scale (docs/design.md, "The plant"): soles 0.1-0.4 m, omega
// 2.5-4.5 rad/s.

struct Sole {
  double u_min = 0.0;
  double u_max = 0.0;
};

/// A sole 0.1-0.4 m long, 10-50 % of it behind the ankle (the frame origin).
inline Sole randomSole(Rng& rng) {
  const double length = rng.uniform(0.1, 0.4);
  const double behind = rng.uniform(0.1, 0.5);
  return {-behind * length, (1.0 - behind) * length};
}

/// A state with position within `margin` of the sole (inside or outside it) and |c'| <= vmax.
inline AxisState randomState(Rng& rng, Sole sole, double margin, double vmax) {
  return {rng.uniform(sole.u_min - margin, sole.u_max + margin), rng.uniform(-vmax, vmax)};
}

/// A goal reached from `start` in exactly `duration` by a piecewise-constant CoP inside the
/// sole that keeps the DCM near the sole (levels chosen near the current DCM, exact
/// propagation per piece). Returns false when the DCM escaped (the caller draws again).
inline bool reachableGoal(Rng& rng, double w, AxisState start, Sole sole, double duration,
                          AxisState& goal) {
  AxisState s = start;
  double t = 0.0;
  const bool bang = rng.chance(0.2);
  while (t < duration) {
    const double piece = std::min(duration - t, rng.uniform(0.03, 0.4));
    const double xi = s.position + s.velocity / w;
    double u;
    if (bang) {
      u = rng.chance(0.5) ? sole.u_min : sole.u_max;
    } else {
      const double spread = rng.uniform(0.0, 0.08);
      const double lo = std::clamp(xi - spread, sole.u_min, sole.u_max);
      const double hi = std::clamp(xi + spread, sole.u_min, sole.u_max);
      u = rng.uniform(0.0, 1.0) * (hi - lo) + lo;
    }
    s = constantCopExact(s, u, w, piece);
    t += piece;
  }
  goal = s;
  return std::abs(s.velocity) <= 1.5 && s.position >= sole.u_min - 0.3 &&
         s.position <= sole.u_max + 0.3;
}

/// One axis problem: half of them reachable by construction at some duration in 0.05-3 s,
/// the others with start and goal drawn independently (inside and outside the sole).
inline AxisProblem randomAxisProblem(Rng& rng, double w, Sole sole, double duration) {
  AxisProblem p{w, randomState(rng, sole, 0.15, 1.0), {}, sole.u_min, sole.u_max};
  if (rng.chance(0.5)) {
    for (int tries = 0; tries < 20; ++tries) {
      p.start = randomState(rng, sole, 0.1, 0.8);
      if (reachableGoal(rng, w, p.start, sole, duration, p.goal)) return p;
    }
  }
  p.start = randomState(rng, sole, 0.15, 1.0);
  p.goal = randomState(rng, sole, 0.08, 0.6);
  return p;
}

inline AxisProblem randomAxisProblem(Rng& rng) {
  const double w = rng.uniform(2.5, 4.5);
  const Sole sole = randomSole(rng);
  return randomAxisProblem(rng, w, sole, rng.uniform(0.05, 3.0));
}

/// A 2-D request: both axes share the duration of the constructed ones.
inline planning::PlanRequest randomRequest(Rng& rng, planning::PlannerModel& model) {
  model.omega = rng.uniform(2.5, 4.5);
  model.horizon = 5.0;
  const double duration = rng.uniform(0.05, 3.0);
  const Sole sx = randomSole(rng);
  Sole sy = randomSole(rng);
  if (rng.chance(0.5)) {  // lateral frame origin off the sole centre
    const double shift = rng.uniform(-0.5, 0.5) * (sy.u_max - sy.u_min);
    sy = {sy.u_min + shift, sy.u_max + shift};
  }
  const bool together = rng.chance(0.7);
  const AxisProblem px = randomAxisProblem(rng, model.omega, sx, duration);
  const AxisProblem py =
      randomAxisProblem(rng, model.omega, sy, together ? duration : rng.uniform(0.05, 3.0));
  planning::PlanRequest r;
  r.start = {px.start, py.start};
  r.goal = {px.goal, py.goal};
  r.polygon = {sx.u_min, sx.u_max, sy.u_min, sy.u_max};
  r.target_time = rng.uniform(0.05, 3.0);
  r.remaining_path = rng.chance(0.8) ? rng.uniform(0.1, 2.0) : 0.0;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Comparison of a solver's TT with the reference.

/// Probe offset around the solver's boundaries: 10x the tolerance it promises (1e-9 s).
inline constexpr double kBoundaryProbe = 1e-8;

inline std::vector<Span> spansOf(const planning::TimeIntervals& s) {
  std::vector<Span> out;
  for (int i = 0; i < s.count && i < planning::TimeIntervals::kCapacity; ++i) {
    out.push_back({s.interval[static_cast<std::size_t>(i)].lower,
                   s.interval[static_cast<std::size_t>(i)].upper});
  }
  return out;
}

inline std::string describe(const std::vector<Span>& v) {
  std::string out = "{";
  for (std::size_t i = 0; i < v.size(); ++i) {
    out += (i ? ", [" : "[") + num(v[i].lower) + ", " + num(v[i].upper) + "]";
  }
  return out + "}";
}

inline double distanceTo(const std::vector<Span>& v, double t) {
  double d = std::numeric_limits<double>::infinity();
  for (const Span& s : v) d = std::min(d, std::abs(std::clamp(t, s.lower, s.upper) - t));
  return d;
}

/// Distance from t to the complement of the set (0 when t is outside it).
inline double depthIn(const std::vector<Span>& v, double t) {
  for (const Span& s : v) {
    if (s.lower <= t && t <= s.upper) return std::min(t - s.lower, s.upper - t);
  }
  return 0.0;
}

/// Whether the reference sees t as an isolated feasible point: it cannot exclude t (within
/// 2e-9 s), and it excludes t - 1e-8 and t + 1e-8.
template <class F>
bool isolatedPoint(const F& residual, double t) {
  double best = -std::numeric_limits<double>::infinity();
  for (double s : {t - 2e-9, t, t + 2e-9}) best = std::max(best, residual(s).outer);
  return best >= -kResidualRoundoff && residual(t - kBoundaryProbe).outer < -kResidualRoundoff &&
         residual(t + kBoundaryProbe).outer < -kResidualRoundoff;
}

/// Checks a solver's feasible-time set against the reference residual; "" when consistent.
/// Every check is one-sided and made only where the reference is sure:
///  - inside each solver interval (probes 1e-8 s from its ends, and between) the outer
///    residual must not exclude the duration;
///  - 1e-8 s outside each end, and at every scanned duration outside the set, the inner
///    residual must not certify it;
///  - every scanned duration the outer residual excludes must be outside the set.
/// Durations below `shortest` (the solver's kMinimumDuration) need not be in the set.
template <class F>
std::string compareFeasibleTimes(const planning::TimeIntervals& solver, const F& residual,
                                 double horizon, const FeasibleTimesReference& scan,
                                 double shortest) {
  const std::vector<Span> got = spansOf(solver);
  const std::string set = "solver TT=" + describe(got) +
                          ", reference inner=" + describe(scan.inner) +
                          " outer=" + describe(scan.outer);
  if (solver.count < 0 || solver.count > planning::TimeIntervals::kCapacity) {
    return "bad count " + std::to_string(solver.count);
  }
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (!(got[i].lower >= 0.0 && got[i].lower <= got[i].upper &&
          got[i].upper <= horizon * (1 + 1e-15))) {
      return "malformed interval " + std::to_string(i) + ": " + set;
    }
    if (i > 0 && !(got[i - 1].upper < got[i].lower)) return "unsorted or touching: " + set;
  }
  for (const Span& s : got) {
    std::vector<double> probes;
    const double width = s.upper - s.lower;
    if (width > 4 * kBoundaryProbe) {
      probes = {s.lower + kBoundaryProbe, s.upper - kBoundaryProbe};
      for (int k = 1; k < 8; ++k) probes.push_back(s.lower + width * k / 8.0);
    }
    for (double t : probes) {
      const Residual r = residual(t);
      if (r.outer < -kResidualRoundoff) {
        return "solver says T=" + num(t) + " is feasible, the reference excludes it (outer " +
               "residual " + num(r.outer) + "): " + set;
      }
    }
    if (width <= 4 * kBoundaryProbe) {
      const double mid = 0.5 * (s.lower + s.upper);
      double best = -std::numeric_limits<double>::infinity();
      for (double t : {mid - 2e-9, mid, mid + 2e-9}) best = std::max(best, residual(t).outer);
      if (best < -kResidualRoundoff) {
        return "solver's tiny interval around T=" + num(mid) + " is excluded (outer residual " +
               num(best) + "): " + set;
      }
    }
    for (double t : {s.lower - kBoundaryProbe, s.upper + kBoundaryProbe}) {
      if (t < shortest || t > horizon || distanceTo(got, t) == 0.0) continue;
      const Residual r = residual(t);
      if (r.inner > kResidualRoundoff) {
        return "solver excludes T=" + num(t) + " (1e-8 s outside its boundary), the " +
               "reference reaches x_f then (inner residual " + num(r.inner) + "): " + set;
      }
    }
  }
  for (std::size_t j = 0; j < scan.grid.size(); ++j) {
    const double t = scan.grid[j];
    const Residual& r = scan.values[j];
    if (t >= shortest && r.inner > kResidualRoundoff && distanceTo(got, t) > 2e-9) {
      return "solver excludes T=" + num(t) + ", the reference reaches x_f then (inner " +
             "residual " + num(r.inner) + "): " + set;
    }
    if (r.outer < -kResidualRoundoff && depthIn(got, t) > 2e-9) {
      return "solver includes T=" + num(t) + ", the reference excludes it (outer residual " +
             num(r.outer) + "): " + set;
    }
  }
  for (const Span& s : scan.inner) {
    for (double t : {s.lower, s.upper}) {
      if (t >= shortest && distanceTo(got, t) > 2e-9) {
        return "solver excludes T=" + num(t) + ", a certified end of the reference's " +
               "feasible set: " + set;
      }
    }
  }
  return "";
}

// ---------------------------------------------------------------------------------------------
// Checks of a sampled plan. The plan is seen only through sample(t) -> {com, velocity, cop,
// dcm} (an AxisSample), so the checks use nothing of its internals.

/// Accuracy the plans promise at their ends [m]: a terminal error below 1e-9 m.
inline constexpr double kPlanEndTolerance = 1e-9;

struct PlanCheckOptions {
  bool independent_propagation = false;  ///< integrate the sampled u by Simpson (slower)
  bool finite_differences = false;       ///< c' and c'' of the samples against eq. (3)
};

/// Checks one axis of a plan of duration T for problem p; "" when it passes.
template <class Sample>
std::string checkAxisPlan(const AxisProblem& p, double T, const Sample& sample,
                          double reported_cost, PlanCheckOptions options) {
  const double w = p.omega;
  const double tol = kPlanEndTolerance;
  auto u = [&](double t) { return sample(t).cop; };
  const auto s0 = sample(0.0);
  const auto s1 = sample(T);
  if (!(std::abs(s0.com - p.start.position) <= tol &&
        std::abs(s0.velocity - p.start.velocity) <= w * tol)) {
    return "c*(0) = {" + num(s0.com) + ", " + num(s0.velocity) + "} is not x0";
  }
  if (!(std::abs(s1.com - p.goal.position) <= tol &&
        std::abs(s1.velocity - p.goal.velocity) <= w * tol)) {
    return "c*(T) = {" + num(s1.com) + ", " + num(s1.velocity) + "} is not x_f (errors " +
           num(s1.com - p.goal.position) + ", " + num(s1.velocity - p.goal.velocity) + ")";
  }
  const int samples = options.independent_propagation || options.finite_differences ? 400 : 100;
  for (int i = 0; i <= samples; ++i) {
    const double t = T * i / samples;
    const auto s = sample(t);
    if (!(s.cop >= p.u_min - 1e-12 && s.cop <= p.u_max + 1e-12)) {
      return "u*(" + num(t) + ") = " + num(s.cop) + " outside [u_min, u_max]";
    }
    if (!(std::abs(s.dcm - (s.com + s.velocity / w)) <= 1e-12 * (1.0 + std::abs(s.dcm)))) {
      return "xi*(" + num(t) + ") = " + num(s.dcm) +
             " is not c + c'/omega = " + num(s.com + s.velocity / w);
    }
  }
  const bool fine = options.independent_propagation || options.finite_differences;
  const std::vector<double> breaks = controlBreaks(u, T, p.u_min, p.u_max, 2000);
  auto u2 = [&](double t) {
    const double v = u(t);
    return v * v;
  };
  // Simpson on the smooth pieces at two resolutions; their difference bounds the error.
  const int panels = fine ? 2000 : 400;  // per second
  const double cost = simpsonPiecewise(u2, 0.0, T, breaks, panels, 32);
  const double coarse = simpsonPiecewise(u2, 0.0, T, breaks, panels / 2, 16);
  const double quad_error = 10.0 * std::abs(cost - coarse);
  if (!(std::abs(cost - reported_cost) <= 1e-9 * (1e-3 + std::abs(cost)) + quad_error)) {
    return "reported cost " + num(reported_cost) + " is not int u*^2 = " + num(cost) +
           " (quadrature error ~" + num(quad_error) + ")";
  }
  if (options.independent_propagation) {
    const double xi0 = p.start.position + p.start.velocity / w;
    const double zetaf = p.goal.position - p.goal.velocity / w;
    // Reference error estimated from two resolutions.
    const Components a0 = componentsAt(u, p, T, 0.0, breaks, 2000);
    const Components aT = componentsAt(u, p, T, T, breaks, 2000);
    const Components b0 = componentsAt(u, p, T, 0.0, breaks, 1000);
    const Components bT = componentsAt(u, p, T, T, breaks, 1000);
    const double est = 10.0 * std::max(std::abs(a0.xi - b0.xi), std::abs(aT.zeta - bT.zeta));
    if (!(std::abs(a0.xi - xi0) <= tol + est)) {
      return "integrating u* backward from x_f gives xi(0) - xi0 = " + num(a0.xi - xi0) +
             " (reference error ~" + num(est) + ")";
    }
    if (!(std::abs(aT.zeta - zetaf) <= tol + est)) {
      return "integrating u* forward from x0 gives zeta(T) - zeta_f = " + num(aT.zeta - zetaf) +
             " (reference error ~" + num(est) + ")";
    }
    for (double f : {0.25, 0.5, 0.75}) {
      const double t = f * T;
      const Components c = componentsAt(u, p, T, t, breaks, 2000);
      const auto s = sample(t);
      const double com = 0.5 * (c.xi + c.zeta), vel = 0.5 * w * (c.xi - c.zeta);
      if (!(std::abs(s.com - com) <= tol + est && std::abs(s.velocity - vel) <= w * (tol + est))) {
        return "at t=" + num(t) + " the plan's state {" + num(s.com) + ", " + num(s.velocity) +
               "} differs from the integration of its u* {" + num(com) + ", " + num(vel) + "}";
      }
    }
  }
  if (options.finite_differences) {
    const double d = 1e-5, d2 = 1e-4;
    for (int i = 1; i < 50; ++i) {
      const double t = T * i / 50.0;
      if (t - d2 < 0.0 || t + d2 > T) continue;
      const auto s = sample(t);
      const double v_fd = (sample(t + d).com - sample(t - d).com) / (2 * d);
      if (!(std::abs(v_fd - s.velocity) <= 1e-7 * (1.0 + std::abs(s.velocity)))) {
        return "at t=" + num(t) + " c' = " + num(s.velocity) + " but dc/dt = " + num(v_fd);
      }
      bool near_break = false;
      for (double b : breaks) near_break |= std::abs(b - t) < 3 * d2;
      if (near_break) continue;
      const double a_fd = (sample(t + d).velocity - sample(t - d).velocity) / (2 * d);
      const double a_lip = w * w * (s.com - s.cop);
      if (!(std::abs(a_fd - a_lip) <= 1e-6 * (1.0 + std::abs(a_lip)))) {
        return "at t=" + num(t) + " dc'/dt = " + num(a_fd) + " but omega^2 (c - u) = " + num(a_lip);
      }
      const double c_fd = (sample(t + d2).com - 2.0 * s.com + sample(t - d2).com) / (d2 * d2);
      if (!(std::abs(c_fd - a_lip) <= 1e-5 * (1.0 + std::abs(a_lip)))) {
        return "at t=" + num(t) + " c'' by second differences = " + num(c_fd) +
               " but omega^2 (c - u) = " + num(a_lip);
      }
    }
  }
  return "";
}

}  // namespace exorehab::reference
