#include "exorehab/control/dcm_admittance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace exorehab::control {

void validate(const AdmittanceGains& gains, double omega) {
  const auto check = [](double value, const char* name) {
    if (!std::isfinite(value) || value < 0.0) {
      throw std::invalid_argument(std::string("admittance gain ") + name +
                                  " must be finite and >= 0, got " + std::to_string(value));
    }
  };
  check(gains.kp, "kp");
  check(gains.ki, "ki");
  check(gains.kd, "kd");
  check(gains.integral_leak, "integral_leak");
  check(gains.integral_limit, "integral_limit");
  if (!(omega > 0.0) || !std::isfinite(omega)) {
    throw std::invalid_argument("admittance: omega must be finite and > 0");
  }
  if (gains.convention == DerivativeConvention::published && gains.kd * omega >= 1.0) {
    throw std::invalid_argument("admittance gain kd = " + std::to_string(gains.kd) +
                                " s must be below 1/omega = " + std::to_string(1.0 / omega) +
                                " s with the published sign of eq. (4)");
  }
}

double commandedCop(const AdmittanceGains& gains, double omega, double reference_cop,
                    double reference_dcm, double measured_dcm, double dt,
                    AdmittanceState& state) noexcept {
  const double error = reference_dcm - measured_dcm;  // xi* - xi
  const double leak = std::exp(-gains.integral_leak * dt);
  state.integral =
      std::clamp(leak * state.integral + error * dt, -gains.integral_limit, gains.integral_limit);
  const double error_rate =
      state.has_previous && dt > 0.0 ? (error - state.previous_error) / dt : 0.0;
  state.previous_error = error;
  state.has_previous = true;
  const double derivative_sign = gains.convention == DerivativeConvention::published ? 1.0 : -1.0;
  return reference_cop - (1.0 + gains.kp / omega) * error - (gains.ki / omega) * state.integral +
         derivative_sign * gains.kd * error_rate;
}

}  // namespace exorehab::control
