// The online balance planner (OP, docs/design.md, "Online planning"): Problem 1, solved every tick.
#pragma once

#include <array>

#include "exorehab/lip/pendulum.hpp"
#include "exorehab/lip/support_polygon.hpp"
#include "exorehab/planning/minimum_energy.hpp"
#include "exorehab/planning/time_intervals.hpp"

namespace exorehab::planning {

/// What a solve decided about the patient's requested duration.
enum class PlanStatus {
  granted,     ///< the target time is feasible: T_opt = T_t (moved by at most kBoundarySnap
               ///< onto a boundary of TT when that close to it)
  overridden,  ///< the target time is not feasible: T_opt is the nearest feasible duration
  infeasible,  ///< TT is empty on the horizon: the caller keeps its previous plan
  invalid,     ///< NaN/Inf, omega <= 0, empty or inverted polygon, target time <= 0, a
               ///< magnitude beyond kMaxMagnitude, or omega * horizon beyond kMaxOmegaHorizon
};

/// Lower-case name of a status ("granted", ...), as written in logs and JSON.
const char* toString(PlanStatus status) noexcept;

/// The support polygon U of eq. (3), under the planner's name (the type is lip's).
using SupportPolygon = lip::SupportPolygon;

/// A target time within this distance of a boundary of TT is planned on the boundary [s]
/// (still reported granted): the control there is bang-bang and exact, while just inside it
/// is numerically ill-posed. Well below the 1e-6 s that any caller can resolve at 1 kHz.
inline constexpr double kBoundarySnap = 1e-7;

/// Largest magnitude accepted for a position [m] or velocity [m/s] of a request: far beyond
/// any walking robot, and far below where squares of it overflow.
inline constexpr double kMaxMagnitude = 1e4;

/// Largest omega * horizon accepted: e^{omega T} must stay far from overflow (e^709).
inline constexpr double kMaxOmegaHorizon = 300.0;

/// Fixed data of the planner. Built once, at configuration time.
struct PlannerModel {
  double omega = 3.4;    ///< LIP natural frequency sqrt(g / c_z) [rad/s]
  double horizon = 5.0;  ///< longest duration searched, T_max [s]
};

/// One query: from the current LIP state to the nominal end-of-step state.
struct PlanRequest {
  lip::PlanarState start;    ///< x_0 [m, m/s], support-sole frame
  lip::PlanarState goal;     ///< x_f [m, m/s], support-sole frame
  SupportPolygon polygon;    ///< U [m]
  double target_time = 0.0;  ///< T_t = (L_max - sigma) / v_t [s], strictly positive
  /// L_max - sigma [rad] for the feasible-velocity band; <= 0 leaves the band empty.
  double remaining_path = 0.0;
};

/// The feasible-velocity band shown to the user: v = (L_max - sigma) / T over TT [rad/s].
struct VelocityBand {
  static constexpr int kCapacity = TimeIntervals::kCapacity;
  struct Range {
    double lower = 0.0;  ///< [rad/s]
    double upper = 0.0;  ///< [rad/s]
  };
  std::array<Range, kCapacity> range{};  ///< sorted by increasing velocity
  int count = 0;
};

/// The answer of one solve.
struct PlanResult {
  PlanStatus status = PlanStatus::invalid;
  double time = 0.0;                ///< T_opt [s] (0 unless granted or overridden)
  double cost = 0.0;                ///< int_0^T_opt (u_x^2 + u_y^2) dt [m^2 s]
  double terminal_error = 0.0;      ///< largest |x(T_opt) - x_f| over both axes [m]
  int newton_iterations = 0;        ///< of both axes together
  TimeIntervals feasible;           ///< TT = TT_x ∩ TT_y on (0, horizon] [s]
  VelocityBand band;                ///< v = (L_max - sigma) / T over TT [rad/s]
  std::array<char, 160> message{};  ///< empty when granted; says what is wrong otherwise
};

/// Working memory of one planner: everything solve() writes. Sized at construction.
struct PlannerData {
  TimeIntervals feasible_x;
  TimeIntervals feasible_y;
  AxisPlan plan_x;
  AxisPlan plan_y;
  bool has_plan = false;  ///< a granted/overridden plan is stored (and warm-starts the next)
  PlanResult result;
};

/// Sample of the 2-D plan at one instant.
struct PlanSample {
  AxisSample x;
  AxisSample y;
};

/// Problem 1 (docs/design.md, "Online planning"):
///   T_opt = argmin_{T in TT(x0, xf)} |T - T_t|,  u_opt = argmin_{u in Omega(x0, xf, T_opt)} int
///   u^2,
/// with TT = TT_x ∩ TT_y found in closed form per axis and u_opt per axis by Newton.
/// Invalid input gives PlanStatus::invalid with a message naming the field; an empty TT gives
/// PlanStatus::infeasible and leaves the previous plan in `data` untouched. Should the
/// minimum-energy solve of an axis still find the chosen duration outside TT (the two tests
/// disagreeing at rounding), the result is PlanStatus::infeasible too, with no interval, and the
/// stored plan is dropped (data.has_plan false): an axis without a plan is never reported as one.
/// No allocation, no exception, bounded iterations. Cost: about 1-2 us per solve warm.
PlanStatus solve(const PlannerModel& model, const PlanRequest& request, PlannerData& data) noexcept;

/// c*(t), c*'(t), u*(t), xi*(t) of the stored plan at t in [0, T_opt] [s]. O(1).
PlanSample samplePlan(const PlannerData& data, double t) noexcept;

/// The planner as one object: model + data, for the controller's tick.
class OnlinePlanner {
 public:
  explicit OnlinePlanner(const PlannerModel& model = {}) : model_(model) {}

  /// See solve(). Real-time safe.
  const PlanResult& solve(const PlanRequest& request) noexcept {
    planning::solve(model_, request, data_);
    return data_.result;
  }
  /// See samplePlan().
  PlanSample sample(double t) const noexcept { return samplePlan(data_, t); }
  /// Forgets the stored plan (next solve starts cold).
  void reset() noexcept { data_.has_plan = false; }

  const PlanResult& result() const noexcept { return data_.result; }
  const PlannerData& data() const noexcept { return data_; }
  const PlannerModel& model() const noexcept { return model_; }

 private:
  PlannerModel model_;
  PlannerData data_;
};

}  // namespace exorehab::planning
