#include "exorehab/lip/cop_pieces.hpp"

#include <algorithm>
#include <cmath>

#include "exorehab/detail/small_sort.hpp"

namespace exorehab::lip {
namespace {

/// Roots y in (y_low, y_high) of alpha y^2 + beta y + gamma = 0, by the cancellation-free
/// quadratic formula. Returns how many were written (0..2).
int quadraticRootsIn(double alpha, double beta, double gamma, double y_low, double y_high,
                     double roots[2]) noexcept {
  int n = 0;
  auto keep = [&](double y) {
    if (y > y_low && y < y_high) roots[n++] = y;
  };
  if (alpha == 0.0) {
    if (beta != 0.0) keep(-gamma / beta);
    return n;
  }
  const double disc = beta * beta - 4.0 * alpha * gamma;
  if (disc < 0.0) return 0;
  const double q = -0.5 * (beta + std::copysign(std::sqrt(disc), beta));
  if (q == 0.0) {  // beta = 0 and gamma = 0: double root at 0
    return 0;
  }
  keep(q / alpha);
  keep(gamma / q);
  return n;
}

double levelOf(const AnchoredExponentialCop& cop, CopRegime regime) noexcept {
  return regime == CopRegime::at_min ? cop.u_min : cop.u_max;
}

}  // namespace

double unsaturatedCop(const AnchoredExponentialCop& cop, double omega, double t) noexcept {
  return cop.start_coefficient * std::exp(-omega * t) +
         cop.end_coefficient * std::exp(-omega * (cop.duration - t));
}

void splitIntoPieces(const AnchoredExponentialCop& cop, double omega, CopPieces& pieces) noexcept {
  const double T = cop.duration;
  const double E = std::exp(-omega * T);
  // p(y) = A y + B E / y with y = e^{-omega t} in [E, 1];  p = level  <=>  A y^2 - level y + B E =
  // 0.
  double crossing[4];
  int n = 0;
  for (const double level : {cop.u_min, cop.u_max}) {
    double roots[2];
    const int m =
        quadraticRootsIn(cop.start_coefficient, -level, cop.end_coefficient * E, E, 1.0, roots);
    for (int i = 0; i < m; ++i) crossing[n++] = -std::log(roots[i]) / omega;
  }
  detail::insertionSort(crossing, n);
  pieces.knot[0] = 0.0;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    const double t = crossing[i];
    if (t > pieces.knot[count] && t < T) pieces.knot[++count] = t;
  }
  pieces.knot[++count] = T;
  pieces.count = count;
  for (int k = 0; k < count; ++k) {
    const double mid = 0.5 * (pieces.knot[k] + pieces.knot[k + 1]);
    const double p = unsaturatedCop(cop, omega, mid);
    pieces.regime[k] = p <= cop.u_min   ? CopRegime::at_min
                       : p >= cop.u_max ? CopRegime::at_max
                                        : CopRegime::free;
  }
}

double propagateConvergentForward(const AnchoredExponentialCop& cop, CopRegime regime, double omega,
                                  double t0, double zeta0, double t1) noexcept {
  const double L = t1 - t0;
  const double decay = std::exp(-omega * L);
  if (regime != CopRegime::free) {
    const double u = levelOf(cop, regime);
    return u + decay * (zeta0 - u);
  }
  // omega int_{t0}^{t1} e^{-omega (t1 - s)} (A e^{-omega s} + B e^{-omega (T - s)}) ds
  //   = A omega L e^{-omega t1} + (B / 2) e^{-omega (T - t1)} (1 - e^{-2 omega L}).
  const double forced =
      cop.start_coefficient * omega * L * std::exp(-omega * t1) +
      0.5 * cop.end_coefficient * std::exp(-omega * (cop.duration - t1)) * (1.0 - decay * decay);
  return decay * zeta0 + forced;
}

double propagateDivergentBackward(const AnchoredExponentialCop& cop, CopRegime regime, double omega,
                                  double t0, double t1, double xi1) noexcept {
  const double L = t1 - t0;
  const double decay = std::exp(-omega * L);
  if (regime != CopRegime::free) {
    const double u = levelOf(cop, regime);
    return u + decay * (xi1 - u);
  }
  // xi(t0) = e^{-omega L} xi(t1) + omega int_{t0}^{t1} e^{-omega (s - t0)} u(s) ds
  //   = ... + (A / 2) e^{-omega t0} (1 - e^{-2 omega L}) + B omega L e^{-omega (T - t0)}.
  const double forced =
      0.5 * cop.start_coefficient * std::exp(-omega * t0) * (1.0 - decay * decay) +
      cop.end_coefficient * omega * L * std::exp(-omega * (cop.duration - t0));
  return decay * xi1 + forced;
}

double propagateDivergentForward(const AnchoredExponentialCop& cop, CopRegime regime, double omega,
                                 double t0, double xi0, double t1) noexcept {
  const double L = t1 - t0;
  const double growth = std::exp(omega * L);
  if (regime != CopRegime::free) {
    const double u = levelOf(cop, regime);
    return u + growth * (xi0 - u);
  }
  // xi(t1) = e^{omega L} xi(t0) - omega int_{t0}^{t1} e^{omega (t1 - s)} u(s) ds
  //   = ... - (A / 2) e^{-omega t1} (e^{2 omega L} - 1) - B omega L e^{-omega (T - t1)}.
  const double forced =
      0.5 * cop.start_coefficient * std::exp(-omega * t1) * (growth * growth - 1.0) +
      cop.end_coefficient * omega * L * std::exp(-omega * (cop.duration - t1));
  return growth * xi0 - forced;
}

}  // namespace exorehab::lip
