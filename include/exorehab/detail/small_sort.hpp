// Insertion sort for the handful of roots the planner sorts per tick (at most ten): faster
// than std::sort at that size, allocation-free, and free of GCC 12's -Warray-bounds false
// positive on std::sort over small arrays.
#pragma once

namespace exorehab::detail {

/// Sorts values[0..count) ascending in place. Cost: O(count^2), count <= ~10.
inline void insertionSort(double* values, int count) noexcept {
  for (int i = 1; i < count; ++i) {
    const double v = values[i];
    int j = i - 1;
    while (j >= 0 && values[j] > v) {
      values[j + 1] = values[j];
      --j;
    }
    values[j + 1] = v;
  }
}

}  // namespace exorehab::detail
