// The nominal gait: plans, whole-body IK per sample, per-step data for planner and guide.
#include "exorehab/gait/nominal_gait.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "exorehab/control/joint_names.hpp"
#include "exorehab/gait/whole_body_ik.hpp"

namespace exorehab::gait {
namespace {

constexpr int kBaseConfiguration = 7;  // q: pelvis position (3) and quaternion (4), then joints
constexpr int kBaseVelocity = 6;       // v: pelvis linear (3) and angular (3), then joints

using Vector12d = Eigen::Matrix<double, 12, 1>;

// Cubic Hermite basis at u in [0, 1] over an interval of length h: the value weights of
// (y0, h m0, y1, h m1) and those of the derivative (divided by h).
struct HermiteWeights {
  double y0, m0, y1, m1;
};
HermiteWeights valueWeights(double u, double h) noexcept {
  const double u2 = u * u;
  const double u3 = u2 * u;
  return {2 * u3 - 3 * u2 + 1, h * (u3 - 2 * u2 + u), -2 * u3 + 3 * u2, h * (u3 - u2)};
}
HermiteWeights rateWeights(double u, double h) noexcept {
  const double u2 = u * u;
  return {(6 * u2 - 6 * u) / h, 3 * u2 - 4 * u + 1, (-6 * u2 + 6 * u) / h, 3 * u2 - 2 * u};
}

// The sample interval [k, k+1] holding `time` (clamped to the samples), and where in it, u.
struct SampleInterval {
  Eigen::Index k = 0;
  double u = 0.0;
  double time = 0.0;  ///< the clamped time [s]
};
SampleInterval sampleInterval(double time, double h, Eigen::Index samples) noexcept {
  const Eigen::Index last = samples - 1;
  SampleInterval i;
  i.time = std::clamp(std::isnan(time) ? 0.0 : time, 0.0, static_cast<double>(last) * h);
  i.k = std::min<Eigen::Index>(static_cast<Eigen::Index>(i.time / h), last - 1);
  i.u = std::clamp(i.time / h - static_cast<double>(i.k), 0.0, 1.0);
  return i;
}

// w.y0 y_a + w.m0 m_a + w.y1 y_b + w.m1 m_b over N rows, from row `row_y` of the values and
// row `row_m` of the slopes, between columns a and b (the interval the weights were made for).
template <int N>
Eigen::Matrix<double, N, 1> hermite(const HermiteWeights& w, const Eigen::MatrixXd& values,
                                    const Eigen::MatrixXd& slopes, Eigen::Index a, Eigen::Index b,
                                    Eigen::Index row_y, Eigen::Index row_m) noexcept {
  return w.y0 * values.col(a).segment<N>(row_y) + w.m0 * slopes.col(a).segment<N>(row_m) +
         w.y1 * values.col(b).segment<N>(row_y) + w.m1 * slopes.col(b).segment<N>(row_m);
}

// The level pelvis's quaternion (q rows 3-6) at u in [0, 1] between columns a and b: the
// normalised blend (1 - u) q_a + u q_b (both are level up to the IK's tolerance).
Eigen::Vector4d pelvisQuaternion(const Eigen::MatrixXd& q, Eigen::Index a, Eigen::Index b,
                                 double u) noexcept {
  return ((1.0 - u) * q.col(a).segment<4>(3) + u * q.col(b).segment<4>(3)).normalized();
}

std::string formatTime(double t) {
  std::ostringstream out;
  out << t << " s";
  return out.str();
}

// The samples the IK solves: every stride-th, every phase boundary (where the feet's and the
// CoM's motion change law, so that no interpolation spans one) and the last; increasing.
std::vector<Eigen::Index> ikKnots(const FootstepPlan& plan, int stride, double rate,
                                  Eigen::Index count) {
  std::vector<Eigen::Index> knots;
  for (Eigen::Index k = 0; k < count; k += stride) knots.push_back(k);
  for (const GaitPhase& phase : plan.phases) {
    knots.push_back(std::clamp<Eigen::Index>(std::lround(phase.end * rate), 0, count - 1));
  }
  knots.push_back(count - 1);
  std::sort(knots.begin(), knots.end());
  knots.erase(std::unique(knots.begin(), knots.end()), knots.end());
  return knots;
}

// Samples a+1 .. b-1 from the solved samples a and b, over H = (b - a) h, u = (k - a) / (b - a):
// pelvis position and joints by the cubic Hermite of (q, v) at both ends,
//   y(u) = h00 y_a + H h10 m_a + h01 y_b + H h11 m_b,  y'(u) its derivative / H,
// the pelvis quaternion by the normalised blend (1 - u) q_a + u q_b and its angular velocity
// by (1 - u) w_a + u w_b (the gait keeps the pelvis level: both are constant up to the IK's
// tolerance). Columns are q (19) and v (18).
void interpolateSamples(Eigen::Index a, Eigen::Index b, double h, Eigen::MatrixXd& q,
                        Eigen::MatrixXd& v) {
  const double span = static_cast<double>(b - a) * h;
  for (Eigen::Index k = a + 1; k < b; ++k) {
    const double u = static_cast<double>(k - a) / static_cast<double>(b - a);
    const HermiteWeights value = valueWeights(u, span);
    const HermiteWeights rate = rateWeights(u, span);
    q.col(k).head<3>() = hermite<3>(value, q, v, a, b, 0, 0);
    q.col(k).segment<4>(3) = pelvisQuaternion(q, a, b, u);
    q.col(k).tail<12>() = hermite<12>(value, q, v, a, b, kBaseConfiguration, kBaseVelocity);
    v.col(k).head<3>() = hermite<3>(rate, q, v, a, b, 0, 0);
    v.col(k).tail<12>() = hermite<12>(rate, q, v, a, b, kBaseConfiguration, kBaseVelocity);
    v.col(k).segment<3>(3) = (1.0 - u) * v.col(a).segment<3>(3) + u * v.col(b).segment<3>(3);
  }
}

// Every sample's joints within their limits; throws naming the joint and the time.
void checkJointLimits(const Eigen::MatrixXd& q, const JointLimits& limits, double h) {
  const auto& names = jointNames();
  for (Eigen::Index k = 0; k < q.cols(); ++k) {
    for (int j = 0; j < control::RobotModel::kJointCount; ++j) {
      const double angle = q(kBaseConfiguration + j, k);
      if (angle < limits.lower(j) || angle > limits.upper(j)) {
        throw std::runtime_error("gait: joint " + names[static_cast<std::size_t>(j)] + " at " +
                                 std::to_string(angle) + " rad leaves its range [" +
                                 std::to_string(limits.lower(j)) + ", " +
                                 std::to_string(limits.upper(j)) +
                                 "] rad at t = " + formatTime(static_cast<double>(k) * h));
      }
    }
  }
}

}  // namespace

const std::vector<std::string>& jointNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (std::size_t k = 0; k < control::kModelJointCount; ++k)
      out.push_back(control::jointName(k));
    return out;
  }();
  return names;
}

NominalGait NominalGait::build(const GaitParameters& parameters, control::RobotModel& model,
                               const Eigen::VectorXd& standing_q, const JointLimits& limits) {
  validate(parameters);
  if (standing_q.size() != model.configurationSize()) {
    throw std::invalid_argument("gait: the standing configuration has " +
                                std::to_string(standing_q.size()) + " entries, the model " +
                                std::to_string(model.configurationSize()));
  }
  NominalGait gait;
  gait.parameters_ = parameters;
  gait.limits_ = limits;
  WholeBodyIk ik(model, parameters.ik);  // checks the frames and sizes

  // The model's own figures at its standing posture: hip width and CoM height.
  const Eigen::VectorXd zero_v = Eigen::VectorXd::Zero(model.velocitySize());
  model.update(standing_q, zero_v);
  const Eigen::Vector3d left = model.framePlacement(model.frameId("left_sole")).position;
  const Eigen::Vector3d right = model.framePlacement(model.frameId("right_sole")).position;
  const double ground = 0.5 * (left.z() + right.z());
  const double spacing = parameters.footsteps.lateral_spacing > 0.0
                             ? parameters.footsteps.lateral_spacing
                             : std::abs(left.y() - right.y());
  const double com_height = model.centerOfMass().z() - ground - parameters.com.lowering;

  gait.footsteps_ = planFootsteps(parameters, spacing);
  gait.com_ = ComPlan::build(parameters, gait.footsteps_, com_height);

  const double rate = parameters.timing.sample_rate;
  gait.period_ = 1.0 / rate;
  const auto count = static_cast<Eigen::Index>(std::lround(gait.footsteps_.duration * rate)) + 1;
  gait.configurations_.resize(model.configurationSize(), count);
  gait.velocities_.resize(model.velocitySize(), count);

  const std::vector<Eigen::Index> knots =
      ikKnots(gait.footsteps_, parameters.ik.stride, rate, count);
  Eigen::VectorXd q = standing_q;
  Eigen::VectorXd v = zero_v;
  Eigen::VectorXd predicted(q.size());
  IkTargets targets;
  IkTargetVelocities rates;
  long total_iterations = 0;
  for (std::size_t n = 0; n < knots.size(); ++n) {
    const Eigen::Index k = knots[n];
    const double t = static_cast<double>(k) * gait.period_;
    if (n > 0) {  // warm start: the previous solution moved on by its velocity
      model.integrate(q, v, t - static_cast<double>(knots[n - 1]) * gait.period_, predicted);
      q = predicted;
    }
    const ComSample com = gait.com_.sample(t);
    const FeetState feet = gait.feet(t);
    targets.com << com.position, com_height;
    targets.left_sole = feet.left.position;
    targets.right_sole = feet.right.position;
    const IkResult result = ik.solve(targets, q);
    if (!result.converged) {
      throw std::runtime_error("gait: inverse kinematics failed at t = " + formatTime(t) +
                               " (task error " + std::to_string(result.error) + " after " +
                               std::to_string(result.iterations) +
                               " iterations): the walk is out of the model's reach; try a "
                               "larger com.lowering or a shorter footsteps.step_length");
    }
    rates.com << com.velocity, 0.0;
    rates.left_sole = feet.left.velocity;
    rates.right_sole = feet.right.velocity;
    ik.velocityAtSolution(rates, v);  // the Jacobian of solve()'s last update, at this q
    gait.configurations_.col(k) = q;
    gait.velocities_.col(k) = v;
    if (n > 0)
      interpolateSamples(knots[n - 1], k, gait.period_, gait.configurations_, gait.velocities_);
    IkStatistics& stats = gait.ik_statistics_;
    stats.max_task_error = std::max(stats.max_task_error, result.error);
    stats.max_com_error =
        std::max(stats.max_com_error, (model.centerOfMass() - targets.com).norm());
    stats.max_iterations = std::max(stats.max_iterations, result.iterations);
    total_iterations += result.iterations;
  }
  gait.ik_statistics_.mean_iterations =
      static_cast<double>(total_iterations) / static_cast<double>(knots.size());
  checkJointLimits(gait.configurations_, limits, gait.period_);

  // Per single-support phase: the swing leg's path and the LIP boundary states.
  for (const Step& step : gait.footsteps_.steps) {
    StepGait s;
    s.index = step.index;
    s.support = step.support;
    s.swing = step.swing;
    s.take_off = step.take_off;
    s.touch_down = step.touch_down;
    s.support_sole = step.support_sole;
    const Eigen::Index first = std::lround(step.take_off * rate);
    const Eigen::Index last = std::lround(step.touch_down * rate);
    const int leg = legOffset(step.swing);
    const guide::JointSamples angles =
        gait.configurations_.block(kBaseConfiguration + leg, first, 6, last - first + 1);
    const guide::JointSamples angle_rates =
        gait.velocities_.block(kBaseVelocity + leg, first, 6, last - first + 1);
    s.swing_path = guide::ArcLengthPath::fromHermite(gait.period_, angles, angle_rates);
    const auto local_state = [&](double t) {
      const ComSample c = gait.com_.sample(t);
      lip::PlanarState state;
      state.x = {c.position.x() - step.support_sole.x(), c.velocity.x()};
      state.y = {c.position.y() - step.support_sole.y(), c.velocity.y()};
      return state;
    };
    s.start = local_state(step.take_off);
    s.goal = local_state(step.touch_down);
    s.polygon = parameters.sole;
    gait.steps_.push_back(std::move(s));
  }
  return gait;
}

Eigen::Matrix<double, 12, 1> NominalGait::joints(double time) const noexcept {
  const SampleInterval i = sampleInterval(time, period_, configurations_.cols());
  return hermite<12>(valueWeights(i.u, period_), configurations_, velocities_, i.k, i.k + 1,
                     kBaseConfiguration, kBaseVelocity);
}

Eigen::Matrix<double, 12, 1> NominalGait::jointVelocities(double time) const noexcept {
  const SampleInterval i = sampleInterval(time, period_, configurations_.cols());
  return hermite<12>(rateWeights(i.u, period_), configurations_, velocities_, i.k, i.k + 1,
                     kBaseConfiguration, kBaseVelocity);
}

Eigen::VectorXd NominalGait::configuration(double time) const {
  const SampleInterval i = sampleInterval(time, period_, configurations_.cols());
  const Eigen::Index k = i.k;
  Eigen::VectorXd q = configurations_.col(k);
  // Pelvis position: Hermite on the world-frame linear velocity.
  q.head<3>() =
      hermite<3>(valueWeights(i.u, period_), configurations_, velocities_, k, k + 1, 0, 0);
  q.segment<4>(3) = pelvisQuaternion(configurations_, k, k + 1, i.u);
  q.tail<12>() = joints(i.time);
  return q;
}

Eigen::Vector3d NominalGait::plannedCom(double time) const noexcept {
  const ComSample c = com_.sample(time);
  return {c.position.x(), c.position.y(), com_.height()};
}

FeetState NominalGait::feet(double time) const noexcept {
  return feetAt(footsteps_, parameters_.swing, time);
}

const StepGait* NominalGait::stepAt(double time) const noexcept {
  const GaitPhase& phase = footsteps_.phaseAt(time);
  if (phase.kind != PhaseKind::single_support) return nullptr;
  return &steps_[static_cast<std::size_t>(phase.step)];
}

}  // namespace exorehab::gait
