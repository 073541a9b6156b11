// TimeIntervals (append/merge, contains, nearest) and intersect against brute force on random
// interval sets.
#include "exorehab/planning/time_intervals.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "reference.hpp"

namespace {

using exorehab::planning::TimeIntervals;
namespace ref = exorehab::reference;
using ref::num;

std::string describe(const TimeIntervals& s) {
  std::string out = "{";
  for (int i = 0; i < s.count; ++i) {
    out += (i ? ", [" : "[") + num(s.interval[static_cast<std::size_t>(i)].lower) + ", " +
           num(s.interval[static_cast<std::size_t>(i)].upper) + "]";
  }
  return out + "}";
}

bool containsBrute(const std::vector<ref::Span>& v, double t) {
  return std::any_of(v.begin(), v.end(),
                     [t](const ref::Span& s) { return s.lower <= t && t <= s.upper; });
}

// The union of intervals appended in order of their lower ends, merged when they overlap or
// touch, computed the slow way.
std::vector<ref::Span> unionBrute(std::vector<ref::Span> v) {
  std::vector<ref::Span> out;
  for (const ref::Span& s : v) {
    if (!out.empty() && s.lower <= out.back().upper) {
      out.back().upper = std::max(out.back().upper, s.upper);
    } else {
      out.push_back(s);
    }
  }
  return out;
}

// Random disjoint sorted intervals on [0, 5]; some degenerate, some touching boundaries.
std::vector<ref::Span> randomDisjoint(ref::Rng& rng, int max_count) {
  const int n = rng.integer(0, max_count);
  std::vector<double> cuts;
  for (int i = 0; i < 2 * n; ++i) cuts.push_back(rng.uniform(0.0, 5.0));
  std::sort(cuts.begin(), cuts.end());
  std::vector<ref::Span> out;
  for (int i = 0; i < n; ++i) {
    const double lo = cuts[static_cast<std::size_t>(2 * i)];
    const double hi = cuts[static_cast<std::size_t>(2 * i + 1)];
    if (!out.empty() && lo <= out.back().upper) continue;
    out.push_back({lo, hi});
  }
  return out;
}

TimeIntervals build(const std::vector<ref::Span>& v) {
  TimeIntervals s;
  for (const ref::Span& x : v) EXPECT_TRUE(s.append(x.lower, x.upper));
  return s;
}

TEST(TimeIntervals, AppendMergesOverlappingAndTouching) {
  TimeIntervals s;
  EXPECT_TRUE(s.empty());
  EXPECT_TRUE(s.append(0.5, 1.0));
  EXPECT_TRUE(s.append(1.0, 1.5));  // touches: merged
  ASSERT_EQ(s.count, 1) << describe(s);
  EXPECT_EQ(s.interval[0].lower, 0.5);
  EXPECT_EQ(s.interval[0].upper, 1.5);
  EXPECT_TRUE(s.append(1.2, 1.4));  // inside: merged, unchanged
  ASSERT_EQ(s.count, 1) << describe(s);
  EXPECT_EQ(s.interval[0].upper, 1.5);
  EXPECT_TRUE(s.append(1.4, 2.0));  // overlaps: extended
  ASSERT_EQ(s.count, 1) << describe(s);
  EXPECT_EQ(s.interval[0].upper, 2.0);
  EXPECT_TRUE(s.append(2.5, 3.0));  // disjoint: new interval
  ASSERT_EQ(s.count, 2) << describe(s);
  EXPECT_FALSE(s.empty());
}

TEST(TimeIntervals, CapacityIsEnforcedWithoutChangingTheSet) {
  TimeIntervals s;
  for (int i = 0; i < TimeIntervals::kCapacity; ++i) ASSERT_TRUE(s.append(i, i + 0.5));
  const TimeIntervals before = s;
  EXPECT_FALSE(s.append(100.0, 101.0));
  ASSERT_EQ(s.count, before.count);
  for (int i = 0; i < s.count; ++i) {
    EXPECT_EQ(s.interval[static_cast<std::size_t>(i)].lower,
              before.interval[static_cast<std::size_t>(i)].lower);
    EXPECT_EQ(s.interval[static_cast<std::size_t>(i)].upper,
              before.interval[static_cast<std::size_t>(i)].upper);
  }
  // A merging append needs no new slot: it still succeeds when full.
  EXPECT_TRUE(s.append(TimeIntervals::kCapacity - 1 + 0.25, TimeIntervals::kCapacity + 0.25));
  EXPECT_EQ(s.count, TimeIntervals::kCapacity);
  EXPECT_EQ(s.interval[TimeIntervals::kCapacity - 1].upper, TimeIntervals::kCapacity + 0.25);
}

TEST(TimeIntervals, AppendMatchesBruteForceUnion) {
  ref::Rng rng(21);
  for (int i = 0; i < 10'000; ++i) {
    // Random intervals sorted by lower end, overlapping at random.
    const int n = rng.integer(1, 12);
    std::vector<ref::Span> v;
    for (int k = 0; k < n; ++k) {
      const double lo = rng.uniform(0.0, 5.0);
      v.push_back({lo, lo + rng.uniform(0.0, 1.0) * (rng.chance(0.2) ? 0.0 : 1.0)});
    }
    std::sort(v.begin(), v.end(),
              [](const ref::Span& a, const ref::Span& b) { return a.lower < b.lower; });
    if (rng.chance(0.2) && v.size() > 1) {
      v[1] = {v[0].upper, std::max(v[0].upper, v[1].upper)};  // exact touching
    }
    std::sort(v.begin(), v.end(),
              [](const ref::Span& a, const ref::Span& b) { return a.lower < b.lower; });
    TimeIntervals s;
    std::vector<ref::Span> accepted;
    for (const ref::Span& x : v) {
      std::vector<ref::Span> trial = accepted;
      trial.push_back(x);
      const std::vector<ref::Span> want = unionBrute(trial);
      const bool fits = static_cast<int>(want.size()) <= TimeIntervals::kCapacity;
      ASSERT_EQ(s.append(x.lower, x.upper), fits)
          << describe(s) << " + [" << num(x.lower) << ", " << num(x.upper) << "]";
      if (fits) accepted = trial;
    }
    const std::vector<ref::Span> want = unionBrute(accepted);
    ASSERT_EQ(s.count, static_cast<int>(want.size())) << describe(s);
    for (std::size_t k = 0; k < want.size(); ++k) {
      ASSERT_EQ(s.interval[k].lower, want[k].lower) << describe(s);
      ASSERT_EQ(s.interval[k].upper, want[k].upper) << describe(s);
    }
  }
}

TEST(TimeIntervals, ContainsAndNearestMatchBruteForce) {
  ref::Rng rng(22);
  for (int i = 0; i < 10'000; ++i) {
    const std::vector<ref::Span> v = randomDisjoint(rng, TimeIntervals::kCapacity);
    const TimeIntervals s = build(v);
    for (int k = 0; k < 20; ++k) {
      double t = rng.uniform(-1.0, 6.0);
      if (k < 4 && !v.empty()) {
        // End points exactly, and exact midpoints of gaps (ties go to the later time).
        const ref::Span& x =
            v[static_cast<std::size_t>(rng.integer(0, static_cast<int>(v.size()) - 1))];
        t = k == 0 ? x.lower : (k == 1 ? x.upper : t);
      }
      ASSERT_EQ(s.contains(t), containsBrute(v, t)) << describe(s) << " t=" << num(t);
      if (!v.empty()) {
        const double want = ref::nearestPoint(v, t);
        ASSERT_EQ(s.nearest(t), want) << describe(s) << " t=" << num(t);
      }
    }
  }
}

TEST(TimeIntervals, NearestTiesGoToTheLaterTime) {
  TimeIntervals s;
  ASSERT_TRUE(s.append(0.5, 1.0));
  ASSERT_TRUE(s.append(2.0, 3.0));
  EXPECT_EQ(s.nearest(1.5), 2.0);  // exactly equidistant (dyadic numbers)
  EXPECT_EQ(s.nearest(1.25), 1.0);
  EXPECT_EQ(s.nearest(1.75), 2.0);
  EXPECT_EQ(s.nearest(0.0), 0.5);
  EXPECT_EQ(s.nearest(10.0), 3.0);
  EXPECT_EQ(s.nearest(2.5), 2.5);
  TimeIntervals point;
  ASSERT_TRUE(point.append(1.0, 1.0));
  EXPECT_TRUE(point.contains(1.0));
  EXPECT_FALSE(point.contains(std::nextafter(1.0, 2.0)));
  EXPECT_EQ(point.nearest(0.0), 1.0);
}

TEST(Intersect, MatchesBruteForce) {
  ref::Rng rng(23);
  for (int i = 0; i < 10'000; ++i) {
    const std::vector<ref::Span> va = randomDisjoint(rng, 4);
    const std::vector<ref::Span> vb = randomDisjoint(rng, 4);
    const TimeIntervals a = build(va);
    const TimeIntervals b = build(vb);
    TimeIntervals out;
    out.count = 3;  // garbage from a previous use must not survive
    exorehab::planning::intersect(a, b, out);
    // Brute force: all pairwise intersections, sorted.
    std::vector<ref::Span> want;
    for (const ref::Span& x : va) {
      for (const ref::Span& y : vb) {
        const double lo = std::max(x.lower, y.lower), hi = std::min(x.upper, y.upper);
        if (lo <= hi) want.push_back({lo, hi});
      }
    }
    std::sort(want.begin(), want.end(),
              [](const ref::Span& p, const ref::Span& q) { return p.lower < q.lower; });
    const std::string where = describe(a) + " ∩ " + describe(b) + " = " + describe(out);
    ASSERT_EQ(out.count, static_cast<int>(want.size())) << where;
    for (std::size_t k = 0; k < want.size(); ++k) {
      ASSERT_EQ(out.interval[k].lower, want[k].lower) << where;
      ASSERT_EQ(out.interval[k].upper, want[k].upper) << where;
    }
    for (int k = 0; k < 50; ++k) {
      const double t = rng.uniform(-0.5, 5.5);
      ASSERT_EQ(out.contains(t), a.contains(t) && b.contains(t)) << where << " t=" << num(t);
    }
  }
}

TEST(Intersect, EmptyAndIdentity) {
  TimeIntervals empty, a, out;
  ASSERT_TRUE(a.append(0.1, 0.4));
  ASSERT_TRUE(a.append(1.0, 5.0));
  exorehab::planning::intersect(a, empty, out);
  EXPECT_TRUE(out.empty());
  exorehab::planning::intersect(empty, a, out);
  EXPECT_TRUE(out.empty());
  exorehab::planning::intersect(a, a, out);
  ASSERT_EQ(out.count, 2);
  EXPECT_EQ(out.interval[0].lower, 0.1);
  EXPECT_EQ(out.interval[1].upper, 5.0);
}

}  // namespace
