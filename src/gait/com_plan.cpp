// Nominal CoM plan: exact LIP solution under a piecewise-linear CoP.
#include "exorehab/gait/com_plan.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace exorehab::gait {
namespace {

// CoP knots freed inside each of the initial and final transfers, evenly spaced.
constexpr int kFreeKnotsPerTransfer = 3;
// Largest boundary-state error accepted after the correction (a rounding-level check) [m].
constexpr double kBoundaryTolerance = 1e-9;

// Lateral CoP offset, sole frame, toward the other foot: -y on the left sole, +y on the right.
double inwardY(SupportSide support, double inward) {
  return support == SupportSide::left ? -inward : inward;
}

}  // namespace

ComPlan ComPlan::build(const GaitParameters& parameters, const FootstepPlan& footsteps,
                       double com_height) {
  if (!(com_height > 0.0) || !std::isfinite(com_height)) {
    throw std::invalid_argument("gait: CoM height must be positive, got " +
                                std::to_string(com_height) + " m (check com.lowering)");
  }
  const ComParameters& com = parameters.com;
  ComPlan plan;
  plan.height_ = com_height;
  plan.omega_ = std::sqrt(com.gravity / com_height);
  const Eigen::Vector2d standing{com.standing_x, 0.0};
  plan.start_ = 0.5 * (footsteps.initial_left + footsteps.initial_right).head<2>() + standing;
  plan.end_ = 0.5 * (footsteps.final_left + footsteps.final_right).head<2>() + standing;

  std::vector<int> free;
  auto& times = plan.knot_time_;
  auto& cops = plan.knot_cop_;
  // Adds the free knots of a transfer from (t0, u0) to (t1, u1), at their linear nominal.
  const auto add_transfer_knots = [&](double t0, const Eigen::Vector2d& u0, double t1,
                                      const Eigen::Vector2d& u1) {
    for (int i = 1; i <= kFreeKnotsPerTransfer; ++i) {
      const double f = static_cast<double>(i) / (kFreeKnotsPerTransfer + 1);
      free.push_back(static_cast<int>(times.size()));
      times.push_back(t0 + f * (t1 - t0));
      cops.push_back(u0 + f * (u1 - u0));
    }
  };
  const auto sole_point = [&](const Step& step, double x) -> Eigen::Vector2d {
    return step.support_sole.head<2>() + Eigen::Vector2d{x, inwardY(step.support, com.inward_y)};
  };

  times.push_back(0.0);
  cops.push_back(plan.start_);
  const Step& first = footsteps.steps.front();
  add_transfer_knots(0.0, plan.start_, first.take_off, sole_point(first, com.heel_x));
  for (const Step& step : footsteps.steps) {
    // Double support before this step (except the first): a straight line from the previous
    // toe point to this heel point, so no knot in between.
    times.push_back(step.take_off);
    cops.push_back(sole_point(step, com.heel_x));
    times.push_back(step.touch_down);
    // The last step ends on last_step_toe_x: braking on the heel there leaves the DCM on the
    // heel's edge at touch-down, with no margin left for the final transfer.
    const bool last = step.index + 1 == static_cast<int>(footsteps.steps.size());
    cops.push_back(sole_point(step, last ? com.last_step_toe_x : com.toe_x));
  }
  // A copy: add_transfer_knots grows `cops`, which would invalidate a reference to its back.
  const Eigen::Vector2d last_toe = cops.back();
  add_transfer_knots(footsteps.steps.back().touch_down, last_toe, footsteps.duration, plan.end_);
  times.push_back(footsteps.duration);
  cops.push_back(plan.end_);

  // Boundary conditions xi(0) = start, zeta(T) = end are affine in the CoP knots, with the same
  // coefficients for x and y: find the 2 x F map by unit perturbations of the free knots.
  plan.propagate();
  const auto residual = [&plan]() {
    Eigen::Matrix2d r;  // rows: xi(0) - start, zeta(T) - end; columns: x, y
    r.row(0) = (plan.knot_xi_.front() - plan.start_).transpose();
    r.row(1) = (plan.knot_zeta_.back() - plan.end_).transpose();
    return r;
  };
  const Eigen::Matrix2d base = residual();
  const auto count = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd jacobian(2, count);
  for (Eigen::Index i = 0; i < count; ++i) {
    Eigen::Vector2d& knot = cops[static_cast<std::size_t>(free[static_cast<std::size_t>(i)])];
    knot.x() += 1.0;
    plan.propagate();
    jacobian.col(i) = residual().col(0) - base.col(0);
    knot.x() -= 1.0;
  }
  // Minimum-norm correction: delta = J^T (J J^T)^-1 (-r), per axis.
  const Eigen::Matrix2d gram = jacobian * jacobian.transpose();
  const Eigen::MatrixXd delta = jacobian.transpose() * gram.ldlt().solve(-base);
  for (Eigen::Index i = 0; i < count; ++i) {
    cops[static_cast<std::size_t>(free[static_cast<std::size_t>(i)])] += delta.row(i).transpose();
  }
  plan.propagate();
  const double error = residual().cwiseAbs().maxCoeff();
  if (!(error < kBoundaryTolerance)) {
    throw std::runtime_error("gait: the CoM plan does not reach rest at both ends (error " +
                             std::to_string(error) + " m)");
  }
  return plan;
}

void ComPlan::propagate() {
  const std::size_t n = knot_time_.size();
  knot_xi_.assign(n, Eigen::Vector2d::Zero());
  knot_zeta_.assign(n, Eigen::Vector2d::Zero());
  const double w = omega_;
  knot_zeta_.front() = start_;
  for (std::size_t j = 0; j + 1 < n; ++j) {
    const double d = knot_time_[j + 1] - knot_time_[j];
    const Eigen::Vector2d rate = (knot_cop_[j + 1] - knot_cop_[j]) / d;
    knot_zeta_[j + 1] =
        knot_cop_[j + 1] - rate / w + std::exp(-w * d) * (knot_zeta_[j] - knot_cop_[j] + rate / w);
  }
  knot_xi_.back() = end_;
  for (std::size_t j = n - 1; j > 0; --j) {
    const double d = knot_time_[j] - knot_time_[j - 1];
    const Eigen::Vector2d rate = (knot_cop_[j] - knot_cop_[j - 1]) / d;
    knot_xi_[j - 1] =
        knot_cop_[j - 1] + rate / w + std::exp(-w * d) * (knot_xi_[j] - knot_cop_[j] - rate / w);
  }
}

ComSample ComPlan::sample(double time) const noexcept {
  const double t = std::clamp(std::isnan(time) ? 0.0 : time, 0.0, duration());
  const auto it = std::upper_bound(knot_time_.begin(), knot_time_.end(), t);
  const auto last = static_cast<std::ptrdiff_t>(knot_time_.size()) - 2;
  const auto j =
      static_cast<std::size_t>(std::clamp<std::ptrdiff_t>((it - knot_time_.begin()) - 1, 0, last));
  const double w = omega_;
  const double d = knot_time_[j + 1] - knot_time_[j];
  const double tau = t - knot_time_[j];
  const Eigen::Vector2d rate = (knot_cop_[j + 1] - knot_cop_[j]) / d;
  ComSample s;
  s.cop = knot_cop_[j] + rate * tau;
  const Eigen::Vector2d zeta =
      s.cop - rate / w + std::exp(-w * tau) * (knot_zeta_[j] - knot_cop_[j] + rate / w);
  const Eigen::Vector2d xi =
      s.cop + rate / w + std::exp(-w * (d - tau)) * (knot_xi_[j + 1] - knot_cop_[j + 1] - rate / w);
  s.dcm = xi;
  s.position = 0.5 * (xi + zeta);
  s.velocity = 0.5 * w * (xi - zeta);
  s.acceleration = w * w * (s.position - s.cop);
  return s;
}

}  // namespace exorehab::gait
