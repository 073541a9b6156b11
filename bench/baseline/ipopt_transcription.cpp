#include "baseline/ipopt_transcription.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

// Ipopt's headers are not written for our warning flags.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
#pragma GCC diagnostic ignored "-Woverloaded-virtual"
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>
#pragma GCC diagnostic pop

namespace exorehab::baseline {
namespace {

using Ipopt::Index;
using Ipopt::Number;

/// Boundary data of one axis in (xi, zeta) coordinates [m].
struct AxisBoundary {
  double xi_start = 0.0;
  double zeta_start = 0.0;
  double xi_goal = 0.0;
  double zeta_goal = 0.0;
};

AxisBoundary axisBoundary(const lip::AxisState& start, const lip::AxisState& goal, double w) {
  return {lip::divergentComponent(start, w), lip::convergentComponent(start, w),
          lip::divergentComponent(goal, w), lip::convergentComponent(goal, w)};
}

/// Cell weights of the terminal moments and their first two derivatives in T:
///   weight[k] = e^{-a_k T} (1 - e^{-w T/N}),  a_k = w k / N,
/// written with expm1 so that short cells do not cancel.
struct CellWeights {
  std::vector<double> value, first, second;
  double decay = 0.0;  ///< e^{-w T}
  void evaluate(double omega, int cells, double duration) {
    const auto n = static_cast<std::size_t>(cells);
    value.resize(n);
    first.resize(n);
    second.resize(n);
    const double rate = omega / cells;  // d(w h)/dT
    const double e_cell = std::exp(-rate * duration);
    const double m = -std::expm1(-rate * duration);  // 1 - e^{-w h}
    const double m1 = rate * e_cell;                 // dm/dT
    const double m2 = -rate * rate * e_cell;         // d2m/dT2
    for (std::size_t k = 0; k < n; ++k) {
      const double a = rate * static_cast<double>(k);
      const double e = std::exp(-a * duration);
      value[k] = e * m;
      first[k] = e * (m1 - a * m);
      second[k] = e * (a * a * m - 2.0 * a * m1 + m2);
    }
    decay = std::exp(-omega * duration);
  }
};

/// The NLP of IpoptTranscription, in Ipopt's TNLP interface. Variables z = (T, u_x, u_y);
/// constraints (xi_x, zeta_x, xi_y, zeta_y) moments, all equalities.
class TranscriptionNlp final : public Ipopt::TNLP {
 public:
  TranscriptionNlp(double omega, const TranscriptionOptions& options)
      : omega_(omega), options_(options), cells_(options.cells) {}

  void setQuery(const planning::PlanRequest& request) {
    request_ = request;
    x_ = axisBoundary(request.start.x, request.goal.x, omega_);
    y_ = axisBoundary(request.start.y, request.goal.y, omega_);
    result_ = TranscriptionResult{};
  }
  TranscriptionResult& result() { return result_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = 1 + 2 * cells_;
    m = 4;
    nnz_jac_g = 4 * (1 + cells_);
    nnz_h_lag = 1 + 4 * cells_;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* z_l, Number* z_u, Index, Number* g_l, Number* g_u) override {
    z_l[0] = options_.min_duration;
    z_u[0] = options_.horizon;
    for (Index k = 0; k < cells_; ++k) {
      z_l[1 + k] = request_.polygon.x_min;
      z_u[1 + k] = request_.polygon.x_max;
      z_l[1 + cells_ + k] = request_.polygon.y_min;
      z_u[1 + cells_ + k] = request_.polygon.y_max;
    }
    for (Index i = 0; i < 4; ++i) g_l[i] = g_u[i] = 0.0;
    return true;
  }

  bool get_starting_point(Index, bool, Number* z, bool, Number*, Number*, Index, bool,
                          Number*) override {
    z[0] = std::clamp(request_.target_time, options_.min_duration, options_.horizon);
    const double cx = 0.5 * (request_.polygon.x_min + request_.polygon.x_max);
    const double cy = 0.5 * (request_.polygon.y_min + request_.polygon.y_max);
    for (Index k = 0; k < cells_; ++k) {
      z[1 + k] = cx;
      z[1 + cells_ + k] = cy;
    }
    return true;
  }

  bool eval_f(Index, const Number* z, bool, Number& f) override {
    const double dt = z[0] - request_.target_time;
    f = options_.time_weight * dt * dt + z[0] / cells_ * sumOfSquares(z);
    return true;
  }

  bool eval_grad_f(Index, const Number* z, bool, Number* grad) override {
    grad[0] = 2.0 * options_.time_weight * (z[0] - request_.target_time) + sumOfSquares(z) / cells_;
    const double h = z[0] / cells_;
    for (Index k = 0; k < 2 * cells_; ++k) grad[1 + k] = 2.0 * h * z[1 + k];
    return true;
  }

  bool eval_g(Index, const Number* z, bool, Index, Number* g) override {
    weights_.evaluate(omega_, cells_, z[0]);
    axisConstraints(z + 1, x_, g);
    axisConstraints(z + 1 + cells_, y_, g + 2);
    return true;
  }

  bool eval_jac_g(Index, const Number* z, bool, Index, Index, Index* row, Index* col,
                  Number* values) override {
    if (values == nullptr) {
      Index e = 0;
      for (Index i = 0; i < 4; ++i) {
        const Index first_control = 1 + (i / 2) * cells_;
        row[e] = i;
        col[e++] = 0;
        for (Index k = 0; k < cells_; ++k) {
          row[e] = i;
          col[e++] = first_control + k;
        }
      }
      return true;
    }
    weights_.evaluate(omega_, cells_, z[0]);
    Index e = 0;
    for (int axis = 0; axis < 2; ++axis) {
      const Number* u = z + 1 + axis * cells_;
      const AxisBoundary& b = axis == 0 ? x_ : y_;
      // Row "xi": sum_k weight[k] u_k + e^{-wT} xi_f - xi_0.
      values[e++] = weightedSum(weights_.first, u, false) - omega_ * weights_.decay * b.xi_goal;
      for (Index k = 0; k < cells_; ++k) values[e++] = weight(weights_.value, k, false);
      // Row "zeta": sum_k weight[N-1-k] u_k + e^{-wT} zeta_0 - zeta_f.
      values[e++] = weightedSum(weights_.first, u, true) - omega_ * weights_.decay * b.zeta_start;
      for (Index k = 0; k < cells_; ++k) values[e++] = weight(weights_.value, k, true);
    }
    return true;
  }

  bool eval_h(Index, const Number* z, bool, Number sigma, Index, const Number* lambda, bool, Index,
              Index* row, Index* col, Number* values) override {
    // Lower triangle: (T, T), then (u_k, T) for the 2N controls, then (u_k, u_k).
    if (values == nullptr) {
      Index e = 0;
      row[e] = 0;
      col[e++] = 0;
      for (Index k = 0; k < 2 * cells_; ++k) {
        row[e] = 1 + k;
        col[e++] = 0;
      }
      for (Index k = 0; k < 2 * cells_; ++k) {
        row[e] = 1 + k;
        col[e++] = 1 + k;
      }
      return true;
    }
    weights_.evaluate(omega_, cells_, z[0]);
    const double w2 = omega_ * omega_ * weights_.decay;
    double tt = sigma * 2.0 * options_.time_weight;
    Index e = 1;
    for (int axis = 0; axis < 2; ++axis) {
      const Number* u = z + 1 + axis * cells_;
      const AxisBoundary& b = axis == 0 ? x_ : y_;
      const double l_xi = lambda[2 * axis];
      const double l_zeta = lambda[2 * axis + 1];
      tt += l_xi * (weightedSum(weights_.second, u, false) + w2 * b.xi_goal);
      tt += l_zeta * (weightedSum(weights_.second, u, true) + w2 * b.zeta_start);
      for (Index k = 0; k < cells_; ++k) {
        values[e++] = sigma * 2.0 * u[k] / cells_ + l_xi * weight(weights_.first, k, false) +
                      l_zeta * weight(weights_.first, k, true);
      }
    }
    values[0] = tt;
    const double diagonal = sigma * 2.0 * z[0] / cells_;
    for (Index k = 0; k < 2 * cells_; ++k) values[e++] = diagonal;
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number* z, const Number*, const Number*,
                         Index, const Number*, const Number*, Number objective,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    const auto n = static_cast<std::size_t>(cells_);
    result_.time = z[0];
    result_.objective = objective;
    result_.cost = z[0] / cells_ * sumOfSquares(z);
    result_.cop_x.assign(z + 1, z + 1 + n);
    result_.cop_y.assign(z + 1 + n, z + 1 + 2 * n);
    result_.terminal_error =
        std::max(terminalError(request_.start.x, request_.goal.x, result_.cop_x, z[0]),
                 terminalError(request_.start.y, request_.goal.y, result_.cop_y, z[0]));
  }

 private:
  double sumOfSquares(const Number* z) const {
    double s = 0.0;
    for (Index k = 0; k < 2 * cells_; ++k) s += z[1 + k] * z[1 + k];
    return s;
  }
  /// weights[k], or weights[N-1-k] when `reversed` (the zeta row).
  double weight(const std::vector<double>& weights, Index k, bool reversed) const {
    return weights[static_cast<std::size_t>(reversed ? cells_ - 1 - k : k)];
  }
  double weightedSum(const std::vector<double>& weights, const Number* u, bool reversed) const {
    double s = 0.0;
    for (Index k = 0; k < cells_; ++k) s += weight(weights, k, reversed) * u[k];
    return s;
  }
  void axisConstraints(const Number* u, const AxisBoundary& b, Number* g) const {
    g[0] = weightedSum(weights_.value, u, false) + weights_.decay * b.xi_goal - b.xi_start;
    g[1] = weightedSum(weights_.value, u, true) + weights_.decay * b.zeta_start - b.zeta_goal;
  }
  /// Exact forward propagation over the cells; error in c and c'/w against the goal [m].
  double terminalError(const lip::AxisState& start, const lip::AxisState& goal,
                       const std::vector<double>& cop, double duration) const {
    const double h = duration / cells_;
    const double grow = std::exp(omega_ * h);
    const double shrink = std::exp(-omega_ * h);
    double xi = lip::divergentComponent(start, omega_);
    double zeta = lip::convergentComponent(start, omega_);
    for (double u : cop) {
      xi = u + grow * (xi - u);
      zeta = u + shrink * (zeta - u);
    }
    const lip::AxisState end = lip::stateFromComponents(xi, zeta, omega_);
    return std::max(std::abs(end.position - goal.position),
                    std::abs(end.velocity - goal.velocity) / omega_);
  }

  double omega_;
  TranscriptionOptions options_;
  Index cells_;
  planning::PlanRequest request_;
  AxisBoundary x_, y_;
  CellWeights weights_;
  TranscriptionResult result_;
};

}  // namespace

struct IpoptTranscription::Impl {
  TranscriptionOptions options;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<TranscriptionNlp> nlp;
};

IpoptTranscription::IpoptTranscription(double omega, const TranscriptionOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!(omega > 0.0) || !std::isfinite(omega)) {
    throw std::invalid_argument("Ipopt transcription: omega must be positive, got " +
                                std::to_string(omega));
  }
  if (options.cells < 1) throw std::invalid_argument("Ipopt transcription: cells must be >= 1");
  if (!(options.min_duration > 0.0) || !(options.horizon > options.min_duration)) {
    throw std::invalid_argument("Ipopt transcription: need 0 < min_duration < horizon");
  }
  impl_->options = options;
  impl_->nlp = new TranscriptionNlp(omega, options);
  impl_->app = IpoptApplicationFactory();
  auto& o = *impl_->app->Options();
  o.SetIntegerValue("print_level", 0);
  o.SetStringValue("sb", "yes");
  o.SetStringValue("print_user_options", "no");
  o.SetIntegerValue("max_iter", options.max_iterations);
  o.SetNumericValue("tol", options.tolerance);
  o.SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  // Otherwise Ipopt's defaults (monotone barrier update, MUMPS): the generic optimiser as
  // shipped; the adaptive barrier update was measured 15 % slower on these problems.
  o.SetStringValue("hessian_approximation", "exact");
  if (impl_->app->Initialize() != Ipopt::Solve_Succeeded) {
    throw std::runtime_error("Ipopt transcription: Ipopt failed to initialise");
  }
}

IpoptTranscription::~IpoptTranscription() = default;

const TranscriptionOptions& IpoptTranscription::options() const noexcept {
  return impl_->options;
}

TranscriptionResult IpoptTranscription::solve(const planning::PlanRequest& request) {
  impl_->nlp->setQuery(request);
  const Ipopt::ApplicationReturnStatus status = impl_->app->OptimizeTNLP(impl_->nlp);
  TranscriptionResult& result = impl_->nlp->result();
  result.ipopt_status = static_cast<int>(status);
  result.converged =
      status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = impl_->app->Statistics();
  result.iterations = Ipopt::IsValid(statistics) ? statistics->IterationCount() : 0;
  return result;
}

}  // namespace exorehab::baseline
