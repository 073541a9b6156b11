#include "exorehab/lip/pendulum.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "exorehab/lip/cop_pieces.hpp"

namespace exorehab::lip {

double naturalFrequency(double com_height, double gravity) noexcept {
  if (!(com_height > 0.0) || !(gravity > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(gravity / com_height);
}

AxisState propagateConstantCop(AxisState start, double cop, double omega,
                               double duration) noexcept {
  const double xi = cop + std::exp(omega * duration) * (divergentComponent(start, omega) - cop);
  const double zeta = cop + std::exp(-omega * duration) * (convergentComponent(start, omega) - cop);
  return stateFromComponents(xi, zeta, omega);
}

double evaluateCop(const SaturatedExponentialCop& cop, double omega, double t) noexcept {
  const double u = cop.a * std::exp(-omega * t) + cop.b * std::exp(omega * t);
  return std::clamp(u, cop.u_min, cop.u_max);
}

AxisState propagateSaturatedExponentialCop(AxisState start, const SaturatedExponentialCop& cop,
                                           double omega, double duration) noexcept {
  if (!(duration > 0.0)) return start;
  const AnchoredExponentialCop anchored{cop.a, cop.b * std::exp(omega * duration), cop.u_min,
                                        cop.u_max, duration};
  CopPieces pieces;
  splitIntoPieces(anchored, omega, pieces);
  double xi = divergentComponent(start, omega);
  double zeta = convergentComponent(start, omega);
  for (int k = 0; k < pieces.count; ++k) {
    const double t0 = pieces.knot[k];
    const double t1 = pieces.knot[k + 1];
    xi = propagateDivergentForward(anchored, pieces.regime[k], omega, t0, xi, t1);
    zeta = propagateConvergentForward(anchored, pieces.regime[k], omega, t0, zeta, t1);
  }
  return stateFromComponents(xi, zeta, omega);
}

}  // namespace exorehab::lip
