#include "exorehab/control/support_hull.hpp"

#include <algorithm>
#include <limits>

namespace exorehab::control {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

SupportHull convexHull(const Eigen::Vector2d* points, int count) noexcept {
  SupportHull hull;
  count = std::min(count, SupportHull::kCapacity);
  std::array<Eigen::Vector2d, SupportHull::kCapacity> p{};
  for (int i = 0; i < count; ++i) p[i] = points[i];
  // Insertion sort by (x, y).
  for (int i = 1; i < count; ++i) {
    const Eigen::Vector2d v = p[i];
    int j = i - 1;
    while (j >= 0 && (p[j].x() > v.x() || (p[j].x() == v.x() && p[j].y() > v.y()))) {
      p[j + 1] = p[j];
      --j;
    }
    p[j + 1] = v;
  }
  if (count < 3) {
    for (int i = 0; i < count; ++i) hull.vertex[i] = p[i];
    hull.count = count;
    return hull;
  }
  std::array<Eigen::Vector2d, 2 * SupportHull::kCapacity> h{};
  int k = 0;
  for (int i = 0; i < count; ++i) {  // lower chain
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (int i = count - 2, lower = k + 1; i >= 0; --i) {  // upper chain
    while (k >= lower && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  hull.count = std::min(k - 1, SupportHull::kCapacity);
  for (int i = 0; i < hull.count; ++i) hull.vertex[i] = h[i];
  return hull;
}

Eigen::Vector2d projectOntoHull(const SupportHull& hull, const Eigen::Vector2d& p) noexcept {
  if (hull.count == 0) return p;
  if (hull.count == 1) return hull.vertex[0];
  bool inside = hull.count >= 3;
  for (int i = 0; i < hull.count && inside; ++i) {
    inside = cross(hull.vertex[i], hull.vertex[(i + 1) % hull.count], p) >= 0.0;
  }
  if (inside) return p;
  Eigen::Vector2d best = hull.vertex[0];
  double best_distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < hull.count; ++i) {
    const Eigen::Vector2d& a = hull.vertex[i];
    const Eigen::Vector2d& b = hull.vertex[(i + 1) % hull.count];
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    const Eigen::Vector2d q = a + t * ab;
    const double d = (p - q).squaredNorm();
    if (d < best_distance) {
      best_distance = d;
      best = q;
    }
  }
  return best;
}

bool hullContains(const SupportHull& hull, const Eigen::Vector2d& p) noexcept {
  if (hull.count < 3) return false;
  for (int i = 0; i < hull.count; ++i) {
    if (cross(hull.vertex[i], hull.vertex[(i + 1) % hull.count], p) < 0.0) return false;
  }
  return true;
}

double widestRectangleHalfWidth(const SupportHull& hull, const Eigen::Vector2d& origin,
                                const Eigen::Vector2d& axis, double back, double front) noexcept {
  const Eigen::Vector2d across(-axis.y(), axis.x());
  const auto fits = [&](double half_width) {
    for (const double along : {-back, front}) {
      for (const double side : {-1.0, 1.0}) {
        if (!hullContains(hull, origin + along * axis + side * half_width * across)) return false;
      }
    }
    return true;
  };
  if (!fits(0.0)) return 0.0;
  // The hull is convex and the rectangle grows monotonically: bisection on the half-width.
  double inside = 0.0;
  double outside = 1.0;  // [m], wider than any pair of soles
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (inside + outside);
    (fits(mid) ? inside : outside) = mid;
  }
  return inside;
}

planning::SupportPolygon placedSole(const planning::SupportPolygon& sole,
                                    const Eigen::Vector3d& origin, SoleMargin margin) noexcept {
  return {origin.x() + sole.x_min + margin.forward, origin.x() + sole.x_max - margin.forward,
          origin.y() + sole.y_min + margin.lateral, origin.y() + sole.y_max - margin.lateral};
}

Eigen::Vector2d soleCentre(const planning::SupportPolygon& sole,
                           const FramePlacement& hold) noexcept {
  const Eigen::Vector3d centre(0.5 * (sole.x_min + sole.x_max), 0.5 * (sole.y_min + sole.y_max),
                               0.0);
  return (hold.position + hold.rotation * centre).head<2>();
}

planning::SupportPolygon boundingBox(const planning::SupportPolygon& a,
                                     const planning::SupportPolygon& b) noexcept {
  return {std::min(a.x_min, b.x_min), std::max(a.x_max, b.x_max), std::min(a.y_min, b.y_min),
          std::max(a.y_max, b.y_max)};
}

Eigen::Vector2d clampToPolygon(const Eigen::Vector2d& p,
                               const planning::SupportPolygon& u) noexcept {
  return {std::clamp(p.x(), u.x_min, u.x_max), std::clamp(p.y(), u.y_min, u.y_max)};
}

}  // namespace exorehab::control
