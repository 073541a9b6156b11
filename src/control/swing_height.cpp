#include "exorehab/control/swing_height.hpp"

#include <algorithm>
#include <cmath>

namespace exorehab::control {

double filteredSwingHeightGap(const SwingHeightConfig& config, double dt, double filtered,
                              double gap) noexcept {
  if (!std::isfinite(gap)) return filtered;
  const double blend = dt / (config.filter_time + dt);
  return filtered + blend * (gap - filtered);
}

double rateLimitedSwingHeight(const SwingHeightConfig& config, double dt, double current,
                              double wanted) noexcept {
  const double largest = config.max_rate * dt;
  return current + std::clamp(wanted - current, -largest, largest);
}

bool supportTiltTrusted(const SwingHeightConfig& config, double rotation_zz) noexcept {
  return std::acos(std::clamp(rotation_zz, -1.0, 1.0)) <= config.max_support_tilt;
}

double swingHeightCorrection(const SwingHeightConfig& config, double path_share,
                             double filtered_gap) noexcept {
  if (!config.enabled || !std::isfinite(filtered_gap)) return 0.0;
  const double into = path_share - config.from_path_share;
  const double weight =
      config.ramp_share > 0.0 ? std::clamp(into / config.ramp_share, 0.0, 1.0) : (into >= 0.0);
  if (!(weight > 0.0)) return 0.0;  // also a NaN share
  return weight * config.gain *
         std::clamp(filtered_gap, -config.max_correction, config.max_correction);
}

}  // namespace exorehab::control
