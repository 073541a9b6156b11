#include "exorehab/control/stack_of_tasks.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace exorehab::control {

StackOfTasks::StackOfTasks(int variables, std::initializer_list<int> rows_per_level) {
  if (variables <= 0 || variables > kMaxTaskVariables) {
    throw std::invalid_argument("stack of tasks: variables must be in 1.." +
                                std::to_string(kMaxTaskVariables) + ", got " +
                                std::to_string(variables));
  }
  if (rows_per_level.size() == 0 || rows_per_level.size() > kMaxTaskLevels) {
    throw std::invalid_argument("stack of tasks: 1.." + std::to_string(kMaxTaskLevels) +
                                " levels expected, got " + std::to_string(rows_per_level.size()));
  }
  variables_ = variables;
  levels_ = static_cast<int>(rows_per_level.size());
  int k = 0;
  for (const int rows : rows_per_level) {
    if (rows <= 0 || rows > kMaxTaskRows) {
      throw std::invalid_argument("stack of tasks: level " + std::to_string(k) + " must have 1.." +
                                  std::to_string(kMaxTaskRows) + " rows, got " +
                                  std::to_string(rows));
    }
    TaskLevel& l = level_[static_cast<std::size_t>(k++)];
    l.matrix.setZero(rows, variables);
    l.target.setZero(rows);
  }
  solution_.setZero(variables);
  projector_.setIdentity(variables, variables);
}

bool StackOfTasks::levelsFinite() const noexcept {
  for (int k = 0; k < levels_; ++k) {
    const TaskLevel& l = level_[static_cast<std::size_t>(k)];
    if (!l.matrix.allFinite() || !l.target.allFinite()) return false;
  }
  return true;
}

StackStatus StackOfTasks::solve() noexcept {
  const int n = variables_;
  solution_.setZero(n);
  projector_.setIdentity(n, n);
  if (!levelsFinite()) {
    solution_.setZero(n);
    return StackStatus::invalid;
  }
  int free_dimension = n;  // rank of N_{k-1}: n minus the directions removed so far
  bool identity = true;    // N_{k-1} = I (nothing removed yet): M_k = A_k, no product
  for (int k = 0; k < levels_; ++k) {
    TaskLevel& l = level_[static_cast<std::size_t>(k)];
    // No level reads N_k after the last one: its update would be wasted work.
    update_projector_ = k + 1 < levels_;
    const double scale = l.matrix.norm();
    if (!(scale > 0.0) || free_dimension == 0) continue;
    const int rows = static_cast<int>(l.matrix.rows());
    TaskVector error = l.target;
    error.noalias() -= l.matrix * solution_;
    const double removal = kRemovalThreshold * scale;
    const double damping_start = kDampingThreshold * scale;
    if (free_dimension < rows) {
      // More rows than free directions: work in an orthonormal basis Z of range(N_{k-1})
      // (N = Z Z^T), on B = A_k Z, whose r x r Gram matrix is the small side of the SVD.
      free_dimension -=
          smallNullSpaceLevel(l.matrix, error, free_dimension, removal, damping_start);
      identity = false;
      continue;
    }
    TaskMatrix projected;
    if (identity) {
      projected = l.matrix;
    } else {
      // Coefficient-wise (lazy) products: at these sizes they beat Eigen's blocked GEMM.
      projected.noalias() = l.matrix.lazyProduct(projector_);  // M_k = A_k N_{k-1}
    }
    TaskGram gram;
    gram.noalias() = projected.lazyProduct(projected.transpose());
    identity = false;
    if (whitenedLevel(projected, gram, error, damping_start)) {
      free_dimension -= rows;
      continue;
    }
    free_dimension -= dampedLevel(projected, gram, error, removal, damping_start);
  }
  for (int k = 0; k < levels_; ++k) {
    TaskLevel& l = level_[static_cast<std::size_t>(k)];
    l.residual = (l.matrix * solution_ - l.target).norm();
  }
  return StackStatus::solved;
}

bool StackOfTasks::whitenedLevel(const TaskMatrix& projected, const TaskGram& gram,
                                 const TaskVector& error, double damping_start) noexcept {
  const Eigen::LLT<TaskGram> factor(gram);
  if (factor.info() != Eigen::Success) return false;
  const int rows = static_cast<int>(gram.rows());
  TaskGram inverse_factor = TaskGram::Identity(rows, rows);
  factor.matrixL().solveInPlace(inverse_factor);  // L^-1
  const double trace_inverse = inverse_factor.squaredNorm();
  if (!(trace_inverse > 0.0 && 1.0 / trace_inverse >= damping_start * damping_start)) {
    return false;
  }
  TaskMatrix whitened;
  whitened.noalias() = inverse_factor.triangularView<Eigen::Lower>() * projected;  // W = L^-1 M
  TaskVector whitened_error;
  whitened_error.noalias() = inverse_factor.triangularView<Eigen::Lower>() * error;
  solution_.noalias() += whitened.transpose() * whitened_error;
  if (update_projector_) projector_.noalias() -= whitened.transpose().lazyProduct(whitened);
  return true;
}

int StackOfTasks::dampedLevel(const TaskMatrix& projected, const TaskGram& gram,
                              const TaskVector& error, double removal,
                              double damping_start) noexcept {
  const Eigen::SelfAdjointEigenSolver<TaskGram> eigen(gram);
  int removed = 0;
  for (int i = 0; i < static_cast<int>(gram.rows()); ++i) {
    const double sigma = std::sqrt(std::max(eigen.eigenvalues()[i], 0.0));
    if (sigma < removal) continue;
    VariableVector direction = projected.transpose() * eigen.eigenvectors().col(i);
    direction /= sigma;  // v_i, unit, in the range of N_{k-1}
    removeDirection(direction, sigma, eigen.eigenvectors().col(i).dot(error), damping_start);
    ++removed;
  }
  return removed;
}

void StackOfTasks::removeDirection(const VariableVector& direction, double sigma,
                                   double projected_error, double damping_start) noexcept {
  // sigma / (sigma^2 + lambda^2) with lambda^2 = damping_start^2 (1 - (sigma/start)^2)+.
  const double ratio = sigma / damping_start;
  const double lambda2 = ratio < 1.0 ? damping_start * damping_start * (1.0 - ratio * ratio) : 0.0;
  const double gain = sigma / (sigma * sigma + lambda2);
  solution_.noalias() += direction * (gain * projected_error);
  if (update_projector_) projector_.noalias() -= direction * direction.transpose();
}

int StackOfTasks::smallNullSpaceLevel(const TaskMatrix& matrix, const TaskVector& error,
                                      int free_dimension, double removal,
                                      double damping_start) noexcept {
  const int n = variables_;
  // Z by pivoted Gram-Schmidt on the columns of N: ||N e_j||^2 = N_jj for a projector, so the
  // largest remaining diagonal picks the best-conditioned column each time.
  ProjectorMatrix basis(n, free_dimension);
  int found = 0;
  VariableVector diagonal = projector_.diagonal();
  for (; found < free_dimension; ++found) {
    int pivot = 0;
    const double largest = diagonal.maxCoeff(&pivot);
    if (!(largest > kRemovalThreshold)) break;
    VariableVector column = projector_.col(pivot);
    for (int i = 0; i < found; ++i) column -= basis.col(i).dot(column) * basis.col(i);
    const double norm = column.norm();
    if (!(norm > kRemovalThreshold)) break;
    basis.col(found) = column / norm;
    diagonal -= basis.col(found).cwiseAbs2();
  }
  if (found == 0) return 0;
  const auto z = basis.leftCols(found);
  TaskMatrix reduced;  // B = A Z, rows x r
  reduced.noalias() = matrix.lazyProduct(z);
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTaskVariables,
                              kMaxTaskVariables>;
  Small gram;
  gram.noalias() = reduced.transpose().lazyProduct(reduced);  // B^T B = V S^2 V^T
  const Eigen::SelfAdjointEigenSolver<Small> eigen(gram);
  int removed = 0;
  for (int i = 0; i < found; ++i) {
    const double sigma = std::sqrt(std::max(eigen.eigenvalues()[i], 0.0));
    if (sigma < removal) continue;
    // Right singular vector of M = B Z^T: Z v_i; left: u_i = B v_i / sigma.
    VariableVector direction;
    direction.noalias() = z * eigen.eigenvectors().col(i);
    TaskVector left;
    left.noalias() = reduced * eigen.eigenvectors().col(i);
    removeDirection(direction, sigma, left.dot(error) / sigma, damping_start);
    ++removed;
  }
  return removed;
}

}  // namespace exorehab::control
