// Linear Inverted Pendulum (docs/design.md, "LIP and DCM"), per horizontal axis, in closed form.
#pragma once

namespace exorehab::lip {

/// Standard gravity [m/s^2].
inline constexpr double kStandardGravity = 9.81;

/// State of one horizontal axis of the pendulum.
struct AxisState {
  double position = 0.0;  ///< CoM position c [m]
  double velocity = 0.0;  ///< CoM velocity c' [m/s]
};

/// Both horizontal axes, in the support-sole frame.
struct PlanarState {
  AxisState x;
  AxisState y;
};

/// Natural frequency omega = sqrt(g / c_z) [rad/s] of a pendulum of CoM height c_z [m].
double naturalFrequency(double com_height, double gravity = kStandardGravity) noexcept;

/// Eq. (3): c'' = omega^2 (c - u) [m/s^2], for CoM c [m], CoP u [m], omega [rad/s].
constexpr double comAcceleration(double com, double cop, double omega) noexcept {
  return omega * omega * (com - cop);
}

/// Divergent component of motion xi = c + c'/omega [m]; obeys xi' = omega (xi - u).
constexpr double divergentComponent(AxisState s, double omega) noexcept {
  return s.position + s.velocity / omega;
}

/// Convergent component zeta = c - c'/omega [m]; obeys zeta' = -omega (zeta - u).
constexpr double convergentComponent(AxisState s, double omega) noexcept {
  return s.position - s.velocity / omega;
}

/// Inverse of the two maps above: c = (xi + zeta)/2, c' = omega (xi - zeta)/2.
constexpr AxisState stateFromComponents(double xi, double zeta, double omega) noexcept {
  return {0.5 * (xi + zeta), 0.5 * omega * (xi - zeta)};
}

/// Exact propagation of eq. (3) over `duration` [s] under a constant CoP `cop` [m]:
///   xi(t) = u + e^{omega t} (xi0 - u),  zeta(t) = u + e^{-omega t} (zeta0 - u).
/// Cost: two exponentials.
AxisState propagateConstantCop(AxisState start, double cop, double omega, double duration) noexcept;

/// A CoP profile u(t) = clip(a e^{-omega t} + b e^{omega t}, u_min, u_max) on [0, duration]:
/// the shape of every minimum-energy control of Problem 1 (docs/design.md, "Online planning").
struct SaturatedExponentialCop {
  double a = 0.0;      ///< coefficient of e^{-omega t} [m]
  double b = 0.0;      ///< coefficient of e^{+omega t} [m]
  double u_min = 0.0;  ///< lower CoP bound [m]
  double u_max = 0.0;  ///< upper CoP bound [m]
};

/// Value of the profile at time t [s]: clip(a e^{-omega t} + b e^{omega t}, u_min, u_max) [m].
double evaluateCop(const SaturatedExponentialCop& cop, double omega, double t) noexcept;

/// Exact propagation of eq. (3) from `start` over `duration` [s] under the saturated
/// exponential CoP, in closed form: the profile is split where it crosses u_min and u_max
/// (at most four crossings, roots of quadratics in e^{omega t}), and each piece is integrated
/// exactly. No allocation. Cost: a few exponentials per piece, at most five pieces.
AxisState propagateSaturatedExponentialCop(AxisState start, const SaturatedExponentialCop& cop,
                                           double omega, double duration) noexcept;

}  // namespace exorehab::lip
