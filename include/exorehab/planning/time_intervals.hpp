// Fixed-capacity sets of durations, as unions of closed intervals: the feasible-time sets TT.
#pragma once

#include <array>

namespace exorehab::planning {

/// One closed interval of durations [lower, upper] [s].
struct TimeInterval {
  double lower = 0.0;  ///< [s]
  double upper = 0.0;  ///< [s]
};

/// A union of disjoint closed intervals sorted by increasing time, with fixed capacity so it
/// lives on the real-time path without allocation. TT per axis is a union of at most two
/// intervals (docs/design.md, "Online planning"); the capacity leaves room for the intersection
/// of two such sets.
struct TimeIntervals {
  static constexpr int kCapacity = 8;
  std::array<TimeInterval, kCapacity> interval{};
  int count = 0;

  bool empty() const noexcept { return count == 0; }
  /// Appends [lower, upper], merging with the last interval when they touch. Returns false
  /// (and leaves the set unchanged) when the capacity is exhausted.
  bool append(double lower, double upper) noexcept;
  /// Whether t [s] lies in the set.
  bool contains(double t) const noexcept;
  /// The point of the set nearest to t [s]; requires a non-empty set. Ties go to the later time.
  double nearest(double t) const noexcept;
};

/// Intersection of two sorted interval sets, written into `out` (merge of sorted lists).
/// Cost: O(a.count + b.count).
void intersect(const TimeIntervals& a, const TimeIntervals& b, TimeIntervals& out) noexcept;

}  // namespace exorehab::planning
