// CSV output of the nominal gait.
#include "exorehab/gait/gait_csv.hpp"

#include <cstdio>
#include <ostream>

#include "exorehab/common/atomic_file.hpp"

namespace exorehab::gait {

GaitSample gaitSample(const NominalGait& gait, int k) {
  GaitSample sample;
  sample.time = gait.sampleTime(k);
  const GaitPhase& phase = gait.footsteps().phaseAt(sample.time);
  sample.single_support = phase.kind == PhaseKind::single_support;
  sample.support = phase.support;
  sample.step = phase.step;
  sample.com = gait.plannedCom(sample.time);
  sample.cop = gait.com().sample(sample.time).cop;
  const FeetState feet = gait.feet(sample.time);
  sample.left_foot = feet.left.position;
  sample.right_foot = feet.right.position;
  sample.joints = gait.configurations().col(k).tail<12>();
  return sample;
}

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
    const GaitSample sample = gaitSample(gait, k);
    std::snprintf(line, sizeof line, "%.6f", sample.time);
    out << line << ',' << (sample.single_support ? "ss" : "ds") << ','
        << (sample.single_support ? toString(sample.support) : "both") << ',' << sample.step;
    for (int i = 0; i < 3; ++i) number(sample.com(i));
    for (int i = 0; i < 2; ++i) number(sample.cop(i));
    for (int i = 0; i < 3; ++i) number(sample.left_foot(i));
    for (int i = 0; i < 3; ++i) number(sample.right_foot(i));
    for (int j = 0; j < 12; ++j) number(sample.joints(j));
    out << '\n';
  }
}

void writeGaitCsvFile(const NominalGait& gait, const std::string& path) {
  common::writeFileAtomically(path, [&gait](std::ostream& out) { writeGaitCsv(gait, out); });
}

}  // namespace exorehab::gait
