#include "exorehab/control/walk_reference.hpp"

#include <algorithm>
#include <cmath>

namespace exorehab::control {

int WalkReference::sampleIndex(double t, double& weight) const noexcept {
  const int last = static_cast<int>(joints.cols()) - 1;
  if (last <= 0 || !(t > 0.0)) {
    weight = 0.0;
    return 0;
  }
  const double position = t / period;
  if (position >= last) {
    weight = 0.0;
    return last;
  }
  const int k = static_cast<int>(std::floor(position));
  weight = position - k;
  return std::min(k, last - 1);
}

}  // namespace exorehab::control
