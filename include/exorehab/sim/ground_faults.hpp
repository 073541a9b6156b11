// Ground faults of the simulated plant (docs/faults.md): a sloped floor and a bump under a foot.
// They change the plant's MJCF only, never the controller's model (which keeps its flat ground).
// Configuration time: allocates and throws.
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace exorehab::sim {

/// A box lying on the ground (a step or a bump), its base on the ground at its centre (x, y).
struct GroundBump {
  double height = 0.0;  ///< [m]; 0: no bump
  double x = 0.0;       ///< centre, world frame [m]
  double y = 0.0;       ///< [m]
  double length = 0.3;  ///< along x [m]
  double width = 0.2;   ///< along y [m]
  bool operator==(const GroundBump&) const = default;
};

/// The plant's ground: flat by default.
struct GroundFaults {
  double slope_pitch_deg = 0.0;  ///< > 0: the floor rises along +x (uphill walking) [deg]
  double slope_roll_deg = 0.0;   ///< > 0: the floor rises toward +y (the left) [deg]
  GroundBump bump;
  bool any() const noexcept;
  bool operator==(const GroundFaults&) const = default;
};

/// Name of the bump's geom in the plant's MJCF (the simulator counts it as ground).
inline constexpr const char* kBumpGeomName = "ground_bump";

/// The floor's rotation R = R_x(roll) R_y(-pitch): its normal is R e_z (the MJCF's euler angles).
Eigen::Matrix3d floorRotation(const GroundFaults& ground) noexcept;

/// The ground's height at (x, y) [m]: the floor plane through the origin with the normal
/// floorRotation(ground) e_z, z = -(n_x x + n_y y) / n_z.
double groundHeight(const GroundFaults& ground, double x, double y) noexcept;

/// `mjcf` (model::generateMjcf's text) with its floor plane tilted by the slope (about the world
/// origin) and, when bump.height > 0, a box geom `ground_bump` of the floor's contact settings
/// on it. Returns `mjcf` itself when !ground.any(). Throws std::invalid_argument when the MJCF has
/// no floor geom or a value is out of range (slopes within 10 deg, bump height in (0, 0.1] m).
std::string withGroundFaults(const std::string& mjcf, const GroundFaults& ground);

}  // namespace exorehab::sim
