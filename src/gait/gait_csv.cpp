// CSV output of the nominal gait.
#include "exorehab/gait/gait_csv.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <system_error>

namespace exorehab::gait {

void writeGaitCsv(const NominalGait& gait, std::ostream& out) {
  out << "time,phase,support,step,com_x,com_y,com_z,cop_x,cop_y,left_foot_x,left_foot_y,"
         "left_foot_z,right_foot_x,right_foot_y,right_foot_z";
  for (const std::string& name : jointNames()) out << ',' << name;
  out << '\n';
  char line[64];
  const auto number = [&out, &line](double value) {
    std::snprintf(line, sizeof line, ",%.9g", value);
    out << line;
  };
  for (int k = 0; k < gait.sampleCount(); ++k) {
    const double t = gait.sampleTime(k);
    const GaitPhase& phase = gait.footsteps().phaseAt(t);
    const bool single = phase.kind == PhaseKind::single_support;
    std::snprintf(line, sizeof line, "%.6f", t);
    out << line << ',' << (single ? "ss" : "ds") << ','
        << (single ? toString(phase.support) : "both") << ',' << phase.step;
    const Eigen::Vector3d com = gait.plannedCom(t);
    const Eigen::Vector2d cop = gait.com().sample(t).cop;
    const FeetState feet = gait.feet(t);
    for (int i = 0; i < 3; ++i) number(com(i));
    for (int i = 0; i < 2; ++i) number(cop(i));
    for (int i = 0; i < 3; ++i) number(feet.left.position(i));
    for (int i = 0; i < 3; ++i) number(feet.right.position(i));
    const auto joints = gait.configurations().col(k).tail<12>();
    for (int j = 0; j < 12; ++j) number(joints(j));
    out << '\n';
  }
}

void writeGaitCsvFile(const NominalGait& gait, const std::string& path) {
  const std::filesystem::path target(path);
  std::filesystem::path temporary = target;
  temporary += ".tmp." + std::to_string(::getpid());
  {
    std::ofstream file(temporary);
    if (!file) throw std::runtime_error("gait: cannot write '" + temporary.string() + "'");
    writeGaitCsv(gait, file);
    file.flush();
    if (!file) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw std::runtime_error("gait: error while writing '" + temporary.string() + "'");
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, target, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw std::runtime_error("gait: cannot rename '" + temporary.string() + "' to '" + path +
                             "': " + error.message());
  }
}

}  // namespace exorehab::gait
