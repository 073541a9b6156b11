#include "exorehab/planning/time_intervals.hpp"

#include <algorithm>
#include <cmath>

namespace exorehab::planning {

bool TimeIntervals::append(double lower, double upper) noexcept {
  if (count > 0 && lower <= interval[count - 1].upper) {
    interval[count - 1].upper = std::max(interval[count - 1].upper, upper);
    return true;
  }
  if (count == kCapacity) return false;
  interval[count++] = {lower, upper};
  return true;
}

bool TimeIntervals::contains(double t) const noexcept {
  for (int i = 0; i < count; ++i) {
    if (t >= interval[i].lower && t <= interval[i].upper) return true;
  }
  return false;
}

double TimeIntervals::nearest(double t) const noexcept {
  double best = interval[0].lower;
  double best_distance = std::abs(t - best);
  for (int i = 0; i < count; ++i) {
    const double candidate = std::clamp(t, interval[i].lower, interval[i].upper);
    const double distance = std::abs(t - candidate);
    if (distance <= best_distance) {  // '<=': ties go to the later interval
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

void intersect(const TimeIntervals& a, const TimeIntervals& b, TimeIntervals& out) noexcept {
  out.count = 0;
  int i = 0;
  int j = 0;
  while (i < a.count && j < b.count) {
    const double lower = std::max(a.interval[i].lower, b.interval[j].lower);
    const double upper = std::min(a.interval[i].upper, b.interval[j].upper);
    if (lower <= upper) out.append(lower, upper);
    if (a.interval[i].upper < b.interval[j].upper) {
      ++i;
    } else {
      ++j;
    }
  }
}

}  // namespace exorehab::planning
