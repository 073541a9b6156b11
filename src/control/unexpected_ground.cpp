#include "exorehab/control/unexpected_ground.hpp"

#include <algorithm>

namespace exorehab::control {

double lowestCornerHeight(const FramePlacement& sole, const lip::SupportPolygon& shape) noexcept {
  double lowest = 0.0;
  bool first = true;
  for (const double x : {shape.x_min, shape.x_max}) {
    for (const double y : {shape.y_min, shape.y_max}) {
      const double z = sole.position.z() + sole.rotation.row(2).dot(Eigen::Vector3d(x, y, 0.0));
      lowest = first ? z : std::min(lowest, z);
      first = false;
    }
  }
  return lowest;
}

bool raisedTouchDown(const UnexpectedGroundConfig& config, double path_share, bool touched,
                     double lowest_corner_height, double expected_height) noexcept {
  return touched && path_share >= config.min_path_share && path_share < 1.0 &&
         lowest_corner_height - expected_height > config.min_height;
}

}  // namespace exorehab::control
