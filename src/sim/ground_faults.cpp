#include "exorehab/sim/ground_faults.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace exorehab::sim {
namespace {

/// Steepest slope accepted [deg]: far beyond the 3 degrees of a fault campaign, still a ground
/// a walk could be tried on.
constexpr double kMaxSlopeDeg = 10.0;
/// Highest bump accepted [m]: a stair's rise is about 0.17 m; a bump is well below.
constexpr double kMaxBumpHeight = 0.1;

double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

/// MuJoCo euler angles (radians, the compiler's unit; sequence xyz) of the tilted floor: roll
/// about x by +roll (rises toward +y), pitch about y by -pitch (rises along +x).
std::string floorEuler(const GroundFaults& ground) {
  return number(radians(ground.slope_roll_deg)) + " " + number(-radians(ground.slope_pitch_deg)) +
         " 0";
}

void check(const GroundFaults& ground) {
  const auto slope_ok = [](double deg) {
    return std::isfinite(deg) && std::abs(deg) <= kMaxSlopeDeg;
  };
  if (!slope_ok(ground.slope_pitch_deg) || !slope_ok(ground.slope_roll_deg)) {
    throw std::invalid_argument(
        "ground faults: slope_pitch_deg and slope_roll_deg must be within "
        "+-10 [deg]");
  }
  const GroundBump& b = ground.bump;
  if (!(b.height >= 0.0 && b.height <= kMaxBumpHeight) || !std::isfinite(b.x) ||
      !std::isfinite(b.y) || !(b.length > 0.0 && b.length <= 10.0) ||
      !(b.width > 0.0 && b.width <= 10.0)) {
    throw std::invalid_argument(
        "ground faults: bump height must be in [0, 0.1] m, x and y finite, length and width in "
        "(0, 10] m");
  }
}

}  // namespace

bool GroundFaults::any() const noexcept {
  return slope_pitch_deg != 0.0 || slope_roll_deg != 0.0 || bump.height > 0.0;
}

Eigen::Matrix3d floorRotation(const GroundFaults& ground) noexcept {
  return (Eigen::AngleAxisd(radians(ground.slope_roll_deg), Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(-radians(ground.slope_pitch_deg), Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

double groundHeight(const GroundFaults& ground, double x, double y) noexcept {
  // The plane through the origin with the floor's normal n = R e_z: n . (x, y, z) = 0.
  const Eigen::Vector3d normal = floorRotation(ground).col(2);
  return -(normal.x() * x + normal.y() * y) / normal.z();
}

namespace {

/// The model checks only its predefined contact pairs: the bump touches every geom the floor
/// touches, with the same settings (it copies the floor's friction), its pairs after the
/// floor's.
std::string withBumpContacts(const std::string& mjcf) {
  const std::string floor_pair = "<pair geom1=\"floor\"";
  const std::size_t end = mjcf.find("</contact>");
  if (end == std::string::npos) {
    throw std::invalid_argument("ground faults: the plant's MJCF has no contact pairs");
  }
  std::string bump_pairs;
  for (std::size_t at = mjcf.find(floor_pair); at != std::string::npos && at < end;
       at = mjcf.find(floor_pair, at + 1)) {
    const std::size_t line_start = mjcf.rfind('\n', at) + 1;
    const std::size_t line_end = mjcf.find('\n', at) + 1;
    std::string pair = mjcf.substr(line_start, line_end - line_start);
    pair.replace(pair.find("floor"), std::string("floor").size(), kBumpGeomName);
    bump_pairs += pair;
  }
  std::string out = mjcf;
  out.insert(mjcf.rfind('\n', end) + 1, bump_pairs);
  return out;
}

}  // namespace

std::string withGroundFaults(const std::string& mjcf, const GroundFaults& ground) {
  if (!ground.any()) return mjcf;
  check(ground);
  const std::string floor_tag = "<geom name=\"floor\"";
  const std::size_t floor = mjcf.find(floor_tag);
  const std::size_t floor_end = floor == std::string::npos ? floor : mjcf.find("/>", floor);
  if (floor_end == std::string::npos) {
    throw std::invalid_argument("ground faults: the plant's MJCF has no floor geom");
  }
  const std::string euler = floorEuler(ground);
  std::string floor_line = mjcf.substr(floor, floor_end + 2 - floor);
  // The bump copies the floor's contact settings (contype, conaffinity, friction).
  const std::size_t friction = floor_line.find("friction=");
  const std::size_t friction_end = floor_line.find('"', floor_line.find('"', friction) + 1);
  const std::string friction_attribute = floor_line.substr(friction, friction_end + 1 - friction);
  std::string edited = floor_line;
  edited.insert(floor_tag.size(), " euler=\"" + euler + "\"");
  const GroundBump& b = ground.bump;
  if (b.height > 0.0) {
    const double base = groundHeight(ground, b.x, b.y);
    edited += "\n    <geom name=\"" + std::string(kBumpGeomName) + "\" type=\"box\" size=\"" +
              number(0.5 * b.length) + " " + number(0.5 * b.width) + " " + number(0.5 * b.height) +
              "\" pos=\"" + number(b.x) + " " + number(b.y) + " " + number(base + 0.5 * b.height) +
              "\" euler=\"" + euler + "\" contype=\"1\" conaffinity=\"0\" rgba=\"0.8 0.5 0.2 1\" " +
              friction_attribute + "/>";
  }
  std::string out = mjcf;
  out.replace(floor, floor_line.size(), edited);
  if (b.height > 0.0) out = withBumpContacts(out);
  return out;
}

}  // namespace exorehab::sim
