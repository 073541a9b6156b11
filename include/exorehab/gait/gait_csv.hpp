// The nominal gait as a CSV table, one row per sample (what `exorehab gait` writes and
// python/plot_gait.py reads). Configuration-time code: allocates and throws.
#pragma once

#include <iosfwd>
#include <string>

#include "exorehab/gait/nominal_gait.hpp"

namespace exorehab::gait {

/// One sample of the gait as a row of the CSV (and the Python module's arrays) gives it.
struct GaitSample {
  double time = 0.0;                                     ///< [s]
  bool single_support = false;                           ///< else double support
  SupportSide support = SupportSide::left;               ///< the support foot (single support)
  int step = 0;                                          ///< index of the current or next step
  Eigen::Vector3d com = Eigen::Vector3d::Zero();         ///< planned CoM [m]
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();         ///< planned CoP [m]
  Eigen::Vector3d left_foot = Eigen::Vector3d::Zero();   ///< left sole frame [m]
  Eigen::Vector3d right_foot = Eigen::Vector3d::Zero();  ///< right sole frame [m]
  Eigen::Matrix<double, 12, 1> joints = Eigen::Matrix<double, 12, 1>::Zero();  ///< [rad]
};

/// Sample k (0 <= k < gait.sampleCount()) of the gait. Cost: one phase look-up and the feet.
GaitSample gaitSample(const NominalGait& gait, int k);

/// Writes the header and one row per sample:
///   time [s], phase (ss | ds), support (left | right | both), step (index of the current or
///   next step), com_x, com_y, com_z (planned CoM [m]; the model's CoM follows it within the IK
///   tolerance), cop_x, cop_y [m], left_foot_x/y/z, right_foot_x/y/z (sole frames [m]), and the
///   12 joint angles [rad] named as jointNames(). Cost: O(samples).
void writeGaitCsv(const NominalGait& gait, std::ostream& out);

/// writeGaitCsv() into `path`, atomically: a temporary file in the same directory, renamed
/// over `path` once complete. Throws std::runtime_error naming the path on an I/O error.
void writeGaitCsvFile(const NominalGait& gait, const std::string& path);

}  // namespace exorehab::gait
