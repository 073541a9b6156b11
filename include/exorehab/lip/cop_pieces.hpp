// Pieces of a saturated exponential CoP profile, and the exact LIP propagation across them.
// Shared by lip (propagation) and planning (minimum-energy control, plan evaluation).
#pragma once

#include <array>

namespace exorehab::lip {

/// A CoP profile anchored at both ends of [0, T]:
///   u(t) = clip(start_coefficient e^{-omega t} + end_coefficient e^{-omega (T - t)}, u_min,
///   u_max).
/// Anchoring the growing exponential at t = T keeps both basis functions in (0, 1] on [0, T],
/// which is what makes long horizons well conditioned. It equals clip(a e^{-wt} + b e^{wt})
/// with a = start_coefficient, b = end_coefficient e^{-omega T}.
struct AnchoredExponentialCop {
  double start_coefficient = 0.0;  ///< [m]
  double end_coefficient = 0.0;    ///< [m]
  double u_min = 0.0;              ///< [m]
  double u_max = 0.0;              ///< [m]
  double duration = 0.0;           ///< T [s]
};

/// Regime of the CoP on one piece.
enum class CopRegime : signed char { at_min = -1, free = 0, at_max = 1 };

/// [0, T] split where the unsaturated profile crosses u_min or u_max: at most 4 crossings
/// (the profile a y + b / y, y = e^{-omega t}, has at most one extremum), so at most 5 pieces.
struct CopPieces {
  static constexpr int kMaxPieces = 5;
  std::array<double, kMaxPieces + 1> knot{};  ///< 0 = knot[0] < ... < knot[count] = T [s]
  std::array<CopRegime, kMaxPieces> regime{};
  int count = 0;
};

/// Unsaturated value start e^{-omega t} + end e^{-omega (T - t)} at t [s].
double unsaturatedCop(const AnchoredExponentialCop& cop, double omega, double t) noexcept;

/// Splits [0, T] into the pieces of `cop`. Crossing times are roots of quadratics in
/// y = e^{-omega t}, solved in closed form. Cost: two quadratics, up to four logarithms.
void splitIntoPieces(const AnchoredExponentialCop& cop, double omega, CopPieces& pieces) noexcept;

/// Convergent component zeta = c - c'/omega at t1 from its value at t0, across a part
/// [t0, t1] of one piece (zeta' = -omega (zeta - u): stable forward in time).
double propagateConvergentForward(const AnchoredExponentialCop& cop, CopRegime regime, double omega,
                                  double t0, double zeta0, double t1) noexcept;

/// DCM xi = c + c'/omega at t0 from its value at t1 across [t0, t1] of one piece
/// (xi' = omega (xi - u): stable backward in time).
double propagateDivergentBackward(const AnchoredExponentialCop& cop, CopRegime regime, double omega,
                                  double t0, double t1, double xi1) noexcept;

/// DCM at t1 from its value at t0 (forward: errors grow as e^{omega (t1 - t0)}; used to report
/// what open-loop playback of a plan would do).
double propagateDivergentForward(const AnchoredExponentialCop& cop, CopRegime regime, double omega,
                                 double t0, double xi0, double t1) noexcept;

}  // namespace exorehab::lip
