// The comparison baseline of `exorehab bench plan`: Problem 1 (docs/design.md, "Online planning")
// as a direct transcription solved by a generic NLP solver (Ipopt). Not on the real-time path.
#pragma once

#include <memory>
#include <vector>

#include "exorehab/planning/online_planner.hpp"

namespace exorehab::baseline {

/// Size and weights of the transcription.
struct TranscriptionOptions {
  int cells = 50;                       ///< N cells of piecewise-constant CoP per axis
  double time_weight = 1e5;             ///< W of W (T - T_t)^2, far above the energy term [m^2/s]
  double min_duration = 1e-3;           ///< lower bound of T [s]
  double horizon = 5.0;                 ///< upper bound of T, T_max [s]
  int max_iterations = 500;             ///< Ipopt max_iter
  double tolerance = 1e-9;              ///< Ipopt tol (overall NLP error)
  double constraint_tolerance = 1e-10;  ///< Ipopt constr_viol_tol [m]
};

/// What one Ipopt solve returned.
struct TranscriptionResult {
  bool converged = false;       ///< Ipopt reported Solve_Succeeded or Solved_To_Acceptable_Level
  int ipopt_status = 0;         ///< Ipopt::ApplicationReturnStatus, as an integer
  int iterations = 0;           ///< Ipopt iterations
  double time = 0.0;            ///< T_opt [s]
  double cost = 0.0;            ///< energy int_0^T (u_x^2 + u_y^2) dt [m^2 s]
  double objective = 0.0;       ///< W (T - T_t)^2 + cost
  double terminal_error = 0.0;  ///< max |x(T) - x_f| over c [m] and c'/omega [m], both axes
  std::vector<double> cop_x;    ///< u_x per cell [m]
  std::vector<double> cop_y;    ///< u_y per cell [m]
};

/// Problem 1 transcribed on N cells of duration h = T/N with decision variables
///   z = (T, u_x[0..N-1], u_y[0..N-1]),   T in [min_duration, horizon],  u in U (box),
///   minimise   W (T - T_t)^2 + h sum_k (u_x[k]^2 + u_y[k]^2).
/// The LIP is propagated exactly on each cell: in (xi, zeta) coordinates the transition of a
/// cell is diag(e^{w h}, e^{-w h}) plus (1 - e^{w h}, 1 - e^{-w h}) u_k. The 4 terminal
/// equalities x(T) = x_f are imposed in the equivalent, well-conditioned form of xi propagated
/// backward and zeta forward (per axis):
///   sum_k E^k (1 - E) u_k = xi_0 - e^{-w T} xi_f,  sum_k E^{N-1-k} (1 - E) u_k = zeta_f - e^{-w T}
///   zeta_0,
/// with E = e^{-w h}. Exact gradient, Jacobian and Hessian of the Lagrangian (in T and u).
/// Cold start from T = clamp(T_t) and the polygon's centre; Ipopt defaults otherwise, silent.
/// Cost: milliseconds per solve (tens of Ipopt iterations with MUMPS).
class IpoptTranscription {
 public:
  IpoptTranscription(double omega, const TranscriptionOptions& options = {});
  ~IpoptTranscription();
  IpoptTranscription(const IpoptTranscription&) = delete;
  IpoptTranscription& operator=(const IpoptTranscription&) = delete;

  /// Solves one query (its remaining_path is ignored). Throws std::runtime_error if Ipopt
  /// cannot be initialised; a failed solve is reported in the result, not thrown.
  TranscriptionResult solve(const planning::PlanRequest& request);

  const TranscriptionOptions& options() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace exorehab::baseline
