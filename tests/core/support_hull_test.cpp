// Support hull of two soles: containment, projection and the widest inscribed rectangle,
// against brute-force references written here (support functions over many directions).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "exorehab/control/support_hull.hpp"

namespace {

using exorehab::control::convexHull;
using exorehab::control::hullContains;
using exorehab::control::placedSole;
using exorehab::control::projectOntoHull;
using exorehab::control::soleCentre;
using exorehab::control::SoleMargin;
using exorehab::control::SupportHull;
using exorehab::control::widestRectangleHalfWidth;

// p is in the convex hull of the points iff no direction separates it: d.p <= max_i d.p_i.
bool bruteForceContains(const Eigen::Vector2d* points, int count, const Eigen::Vector2d& p) {
  for (int k = 0; k < 3600; ++k) {
    const double angle = 2.0 * M_PI * k / 3600.0;
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    double support = -1e300;
    for (int i = 0; i < count; ++i) support = std::max(support, d.dot(points[i]));
    if (d.dot(p) > support + 1e-12) return false;
  }
  return true;
}

struct TwoSoles {
  Eigen::Vector2d corner[8];
  explicit TwoSoles(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> lateral(0.15, 0.3), forward(-0.3, 0.3);
    const Eigen::Vector2d centre[2] = {{0.0, 0.0}, {forward(rng), lateral(rng)}};
    for (int s = 0; s < 2; ++s) {
      corner[4 * s + 0] = centre[s] + Eigen::Vector2d(-0.06, -0.05);
      corner[4 * s + 1] = centre[s] + Eigen::Vector2d(0.23, -0.05);
      corner[4 * s + 2] = centre[s] + Eigen::Vector2d(0.23, 0.05);
      corner[4 * s + 3] = centre[s] + Eigen::Vector2d(-0.06, 0.05);
    }
  }
};

TEST(SupportHull, ContainmentAndProjectionMatchBruteForce) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> coordinate(-0.2, 0.6);
  for (int trial = 0; trial < 20; ++trial) {
    const TwoSoles soles(rng);
    const SupportHull hull = convexHull(soles.corner, 8);
    EXPECT_GE(hull.count, 4);
    EXPECT_LE(hull.count, 8);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d p(coordinate(rng), coordinate(rng) - 0.1);
      const bool inside = bruteForceContains(soles.corner, 8, p);
      EXPECT_EQ(hullContains(hull, p), inside) << p.transpose();
      const Eigen::Vector2d q = projectOntoHull(hull, p);
      if (inside) {
        EXPECT_EQ(q, p);
      } else {
        EXPECT_TRUE(bruteForceContains(soles.corner, 8, q + 1e-9 * (p - q).normalized() * -1.0));
        // No hull vertex and no point along the hull's edges is closer than q.
        for (int e = 0; e < hull.count; ++e) {
          const Eigen::Vector2d a = hull.vertex[e], b = hull.vertex[(e + 1) % hull.count];
          for (int k = 0; k <= 100; ++k) {
            const Eigen::Vector2d r = a + (b - a) * (k / 100.0);
            EXPECT_LE((p - q).norm(), (p - r).norm() + 1e-12);
          }
        }
      }
    }
  }
}

TEST(SupportHull, WidestRectangleMatchesAGridSearch) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const TwoSoles soles(rng);
    const SupportHull hull = convexHull(soles.corner, 8);
    // From a point of one sole toward a point of the other: the DCM's way in double support.
    const Eigen::Vector2d from = soles.corner[0] + Eigen::Vector2d(0.1 + 0.1 * unit(rng), 0.05);
    const Eigen::Vector2d to = soles.corner[4] + Eigen::Vector2d(0.1 + 0.1 * unit(rng), 0.05);
    const Eigen::Vector2d axis = (to - from).normalized();
    const Eigen::Vector2d across(-axis.y(), axis.x());
    const Eigen::Vector2d origin = 0.5 * (from + to);
    const double half = 0.5 * (to - from).norm();
    const double room = 0.02;
    const double width = widestRectangleHalfWidth(hull, origin, axis, half + room, half + room);
    // Grid search with the brute-force containment: the widest half-width on a 0.5 mm grid.
    double reference = 0.0;
    for (double w = 0.0; w < 0.3; w += 5e-4) {
      bool fits = true;
      for (const double a : {-half - room, half + room}) {
        for (const double b : {-w, w}) {
          fits = fits && bruteForceContains(soles.corner, 8, origin + a * axis + b * across);
        }
      }
      if (!fits) break;
      reference = w;
    }
    EXPECT_NEAR(width, reference, 6e-4) << "trial " << trial;
  }
  // Not even the segment fits: 0.
  const TwoSoles soles(rng);
  const SupportHull hull = convexHull(soles.corner, 8);
  EXPECT_EQ(
      widestRectangleHalfWidth(hull, Eigen::Vector2d(5.0, 5.0), Eigen::Vector2d::UnitX(), 0.1, 0.1),
      0.0);
}

// A placed sole keeps its length less twice the forward margin and its width less twice the
// lateral one, each edge moved inward by its own axis's margin.
TEST(SupportHull, PlacedSoleShrinksEachAxisByItsOwnMargin) {
  const exorehab::planning::SupportPolygon sole{-0.057, 0.293, -0.061, 0.061};
  const Eigen::Vector3d origin(1.0, -0.2, 0.05);
  const exorehab::planning::SupportPolygon u =
      placedSole(sole, origin, SoleMargin{.forward = 0.035, .lateral = 0.01});
  EXPECT_DOUBLE_EQ(u.x_min, 1.0 - 0.057 + 0.035);
  EXPECT_DOUBLE_EQ(u.x_max, 1.0 + 0.293 - 0.035);
  EXPECT_DOUBLE_EQ(u.y_min, -0.2 - 0.061 + 0.01);
  EXPECT_DOUBLE_EQ(u.y_max, -0.2 + 0.061 - 0.01);
  const exorehab::planning::SupportPolygon whole = placedSole(sole, origin, {});
  EXPECT_NEAR((whole.x_max - whole.x_min) - (u.x_max - u.x_min), 0.07, 1e-12);
  EXPECT_NEAR((whole.y_max - whole.y_min) - (u.y_max - u.y_min), 0.02, 1e-12);
}

// The centre of a sole turned by 90 deg about z: the rectangle's mid-point (0.118, 0) in the
// sole frame lands at (x, y) = (1.0, -0.2 + 0.118) in the world.
TEST(SupportHull, SoleCentreIsTheRectanglesMidPointAtTheHold) {
  const exorehab::planning::SupportPolygon sole{-0.057, 0.293, -0.061, 0.061};
  exorehab::control::FramePlacement hold;
  hold.position = {1.0, -0.2, 0.05};
  hold.rotation = Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector2d centre = soleCentre(sole, hold);
  EXPECT_NEAR(centre.x(), 1.0, 1e-12);
  EXPECT_NEAR(centre.y(), -0.2 + 0.118, 1e-12);
  hold.rotation.setIdentity();
  EXPECT_NEAR(soleCentre(sole, hold).x(), 1.0 + 0.118, 1e-12);
}

}  // namespace
