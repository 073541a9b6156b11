// Strict-priority stack of tasks (docs/design.md, "Stack of tasks"): a hierarchy of least-squares
// problems on the joint accelerations, floating base included, solved by null-space projection.
#pragma once

#include <Eigen/Core>
#include <array>
#include <initializer_list>

namespace exorehab::control {

/// Capacities of the stack: enough for the 18 velocities of the floating-base model and the
/// largest level of SoT2 (support foot 6 + swing leg 6 rows, or a 12-row posture).
inline constexpr int kMaxTaskVariables = 24;
inline constexpr int kMaxTaskRows = 24;
inline constexpr int kMaxTaskLevels = 6;

/// Fixed-capacity dynamic matrices: every temporary lives on the stack, so solve() never
/// touches the heap.
using TaskMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTaskRows, kMaxTaskVariables>;
using TaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTaskRows, 1>;
using VariableVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTaskVariables, 1>;
using ProjectorMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTaskVariables, kMaxTaskVariables>;
/// M M^T of a level's projected matrix (rows x rows).
using TaskGram =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTaskRows, kMaxTaskRows>;

/// One level: minimise || A x - b ||^2 without disturbing the levels above.
struct TaskLevel {
  TaskMatrix matrix;    ///< A (rows x variables)
  TaskVector target;    ///< b (rows)
  double residual = 0;  ///< || A x - b || after solve()
};

/// Status of one solve.
enum class StackStatus { solved, invalid };

/// Strict-priority hierarchy of least-squares levels by null-space projection:
///   x_0 = 0, N_0 = I;  M_k = A_k N_{k-1} = U S V^T,
///   x_k = x_{k-1} + V S_damped^+ U^T (b_k - A_k x_{k-1}),  N_k = N_{k-1} - V V^T,
/// over the singular directions with s_i >= kRemovalThreshold ||A_k||. Where s_i falls below
/// kDampingThreshold ||A_k|| the inverse is damped, s / (s^2 + lambda^2) with lambda growing
/// smoothly as s shrinks, so a nearly singular level cannot throw the solution; the direction
/// is still removed from N, so no lower level ever disturbs a higher one.
/// Sized at construction; solve() allocates nothing, throws nothing.
/// Cost per level: a Cholesky factor of rows x rows plus O(rows variables^2); where a level
/// is rank deficient, an eigen-decomposition of min(rows, r) x min(rows, r), r the number of
/// directions still free.
class StackOfTasks {
 public:
  static constexpr double kRemovalThreshold = 1e-6;
  static constexpr double kDampingThreshold = 1e-3;

  /// A stack over `variables` unknowns with levels of the given row counts, highest priority
  /// first. Throws std::invalid_argument beyond the capacities. Configuration time.
  StackOfTasks(int variables, std::initializer_list<int> rows_per_level);

  int variableCount() const noexcept { return variables_; }
  int levelCount() const noexcept { return levels_; }

  /// Level k (0 = highest priority): fill matrix and target before solve().
  TaskLevel& level(int k) noexcept { return level_[static_cast<std::size_t>(k)]; }
  const TaskLevel& level(int k) const noexcept { return level_[static_cast<std::size_t>(k)]; }

  /// Solves the hierarchy; the solution is in solution(), the residuals in each level.
  /// Returns invalid (and a zero solution) when an entry is NaN or Inf.
  StackStatus solve() noexcept;

  const VariableVector& solution() const noexcept { return solution_; }

 private:
  /// x += v gain(sigma) (u^T e), N -= v v^T: one singular direction, damped below the threshold.
  void removeDirection(const VariableVector& direction, double sigma, double projected_error,
                       double damping_start) noexcept;
  /// Whether every level's matrix and target are finite.
  bool levelsFinite() const noexcept;
  /// The fast path of a level: when 1 / ||L^-1||_F^2 (a lower bound of lambda_min(M M^T), from
  /// the Cholesky factor M M^T = L L^T) is at least the damping threshold squared, the level is
  /// an ordinary least-norm step with W = L^-1 M: x += W^T L^-1 e, N -= W^T W. Returns false
  /// (and changes nothing) when it does not apply.
  bool whitenedLevel(const TaskMatrix& projected, const TaskGram& gram, const TaskVector& error,
                     double damping_start) noexcept;
  /// The general path: M = U S V^T from M M^T = U S^2 U^T, v_i = M^T u_i / s_i, every direction
  /// above `removal` removed with damping below `damping_start`. Returns how many it removed.
  int dampedLevel(const TaskMatrix& projected, const TaskGram& gram, const TaskVector& error,
                  double removal, double damping_start) noexcept;
  /// A level with more rows than free directions, solved on an orthonormal basis of range(N).
  /// Returns the number of directions it removed.
  int smallNullSpaceLevel(const TaskMatrix& matrix, const TaskVector& error, int free_dimension,
                          double removal, double damping_start) noexcept;

  int variables_ = 0;
  int levels_ = 0;
  std::array<TaskLevel, kMaxTaskLevels> level_;
  VariableVector solution_;
  ProjectorMatrix projector_;     ///< N_k of the level being solved
  bool update_projector_ = true;  ///< false at the last level, after which N is not read
};

}  // namespace exorehab::control
