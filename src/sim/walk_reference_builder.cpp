#include "exorehab/sim/walk_reference_builder.hpp"

namespace exorehab::sim {
namespace {

control::Side toSide(gait::SupportSide side) noexcept {
  return side == gait::SupportSide::left ? control::Side::left : control::Side::right;
}

}  // namespace

control::WalkReference makeWalkReference(const gait::NominalGait& gait) {
  control::WalkReference r;
  r.period = gait.samplePeriod();
  r.com_height = gait.com().height();
  r.omega = gait.com().omega();
  const int n = gait.sampleCount();
  r.joints.resize(12, n);
  r.joint_velocities.resize(12, n);
  r.com.resize(2, n);
  r.com_velocity.resize(2, n);
  r.cop.resize(2, n);
  r.pelvis.resize(3, n);
  for (int k = 0; k < n; ++k) {
    const double t = gait.sampleTime(k);
    r.joints.col(k) = gait.configurations().col(k).tail<12>();
    r.joint_velocities.col(k) = gait.velocities().col(k).tail<12>();
    const gait::ComSample c = gait.com().sample(t);
    r.com.col(k) = c.position;
    r.com_velocity.col(k) = c.velocity;
    r.cop.col(k) = c.cop;
    r.pelvis.col(k) = gait.configurations().col(k).head<3>();
  }
  for (const gait::GaitPhase& phase : gait.footsteps().phases) {
    control::ReferencePhase p;
    p.kind = phase.kind == gait::PhaseKind::single_support ? control::PhaseKind::single_support
                                                           : control::PhaseKind::double_support;
    p.start = phase.start;
    p.end = phase.end;
    p.step = phase.step;
    p.support = toSide(phase.support);
    r.phases.push_back(p);
  }
  for (const gait::StepGait& step : gait.steps()) {
    control::ReferenceStep s;
    s.support = toSide(step.support);
    s.take_off = step.take_off;
    s.touch_down = step.touch_down;
    s.support_sole = step.support_sole;
    s.swing_path = step.swing_path;
    s.start = step.start;
    s.goal = step.goal;
    s.polygon = step.polygon;
    r.steps.push_back(s);
  }
  if (!gait.steps().empty()) r.sole_polygon = gait.steps().front().polygon;
  r.final_soles = {gait.footsteps().final_left, gait.footsteps().final_right};
  return r;
}

}  // namespace exorehab::sim
