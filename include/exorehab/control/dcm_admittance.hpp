// DCM admittance of the support leg (docs/design.md, "DCM admittance"; eq. (4)): the commanded
// CoP.
#pragma once

namespace exorehab::control {

/// Sign convention of the derivative term of eq. (4).
enum class DerivativeConvention {
  /// + kd (xi*' - xi') as published: error dynamics (1 - omega kd) e' = -kp e - ..., so
  /// kd < 1/omega is required (checked by validate()).
  published,
  /// - kd (xi*' - xi'), the HRP-4 stabilizer's sign (Caron et al., 2019): no bound on kd.
  hrp4,
};

/// Gains of one horizontal axis (diagonal kp, ki, kd of eq. (4)) and its integrator.
struct AdmittanceGains {
  double kp = 4.0;               ///< proportional gain [1/s]
  double ki = 10.0;              ///< integral gain [1/s^2]
  double kd = 0.0;               ///< derivative gain [s]
  double integral_leak = 1.0;    ///< leak rate of the integral [1/s]
  double integral_limit = 0.03;  ///< saturation of the integral of (xi* - xi) [m s]
  DerivativeConvention convention = DerivativeConvention::hrp4;
};

/// Memory of one axis: the leaky integral and the last DCM error, for the derivative.
struct AdmittanceState {
  double integral = 0.0;        ///< int (xi* - xi) dt, leaky and saturated [m s]
  double previous_error = 0.0;  ///< xi* - xi at the previous tick [m]
  bool has_previous = false;
};

/// Throws std::invalid_argument when a gain is negative or not finite, or when the published
/// convention is used with kd >= 1/omega. Configuration time.
void validate(const AdmittanceGains& gains, double omega);

/// Eq. (4) for one axis, one tick of `dt` [s]:
///   u_d = u* - (1 + kp/omega)(xi* - xi) - (ki/omega) int(xi* - xi) -/+ kd (xi*' - xi'),
/// with reference CoP u* [m], reference DCM xi* [m], measured DCM xi [m]. The derivative of
/// the error is the backward difference over dt; the integral leaks at integral_leak and is
/// clamped to +-integral_limit. Updates `state`. With e = xi - xi* and the LIP xi' = omega
/// (xi - u), the proportional part alone gives e' = -kp e. Cost: a few flops.
double commandedCop(const AdmittanceGains& gains, double omega, double reference_cop,
                    double reference_dcm, double measured_dcm, double dt,
                    AdmittanceState& state) noexcept;

}  // namespace exorehab::control
