// CSV output of the nominal gait.
#include "exorehab/gait/gait_csv.hpp"

#include <cstdio>
#include <ostream>

#include "exorehab/common/atomic_file.hpp"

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
  common::writeFileAtomically(path, [&gait](std::ostream& out) { writeGaitCsv(gait, out); });
}

}  // namespace exorehab::gait
