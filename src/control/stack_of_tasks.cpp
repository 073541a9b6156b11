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

StackStatus StackOfTasks::solve() noexcept {
  const int n = variables_;
  solution_.setZero(n);
  projector_.setIdentity(n, n);
  for (int k = 0; k < levels_; ++k) {
    const TaskLevel& l = level_[static_cast<std::size_t>(k)];
    if (!l.matrix.allFinite() || !l.target.allFinite()) {
      solution_.setZero(n);
      return StackStatus::invalid;
    }
  }
  using Gram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTaskRows, kMaxTaskRows>;
  for (int k = 0; k < levels_; ++k) {
    TaskLevel& l = level_[static_cast<std::size_t>(k)];
    const double scale = l.matrix.norm();
    if (!(scale > 0.0)) continue;
    TaskMatrix projected;
    // Coefficient-wise (lazy) products: at these sizes they beat Eigen's blocked GEMM.
    projected.noalias() = l.matrix.lazyProduct(projector_);  // M_k = A_k N_{k-1}
    Gram gram;
    gram.noalias() = projected.lazyProduct(projected.transpose());
    TaskVector error = l.target;
    error.noalias() -= l.matrix * solution_;
    const double removal = kRemovalThreshold * scale;
    const double damping_start = kDampingThreshold * scale;
    // Fast path: when every singular value of M is above the damping threshold, which the
    // bound lambda_min(M M^T) >= 1 / trace((M M^T)^-1) certifies from a Cholesky factor, the
    // level is an ordinary least-norm step and its exact projector.
    {
      const Eigen::LLT<Gram> factor(gram);
      if (factor.info() == Eigen::Success) {
        Gram inverse_factor = Gram::Identity(gram.rows(), gram.cols());
        factor.matrixL().solveInPlace(inverse_factor);  // L^-1
        const double trace_inverse = inverse_factor.squaredNorm();
        if (trace_inverse > 0.0 && 1.0 / trace_inverse >= damping_start * damping_start) {
          solution_.noalias() += projected.transpose() * factor.solve(error);
          TaskMatrix solved = factor.solve(projected);  // (M M^T)^-1 M
          projector_.noalias() -= projected.transpose().lazyProduct(solved);
          continue;
        }
      }
    }
    // General path: M = U S V^T from the eigen-decomposition of M M^T = U S^2 U^T,
    // v_i = M^T u_i / s_i, with damping below the threshold and removal of every direction used.
    const Eigen::SelfAdjointEigenSolver<Gram> eigen(gram);
    for (int i = 0; i < static_cast<int>(gram.rows()); ++i) {
      const double sigma = std::sqrt(std::max(eigen.eigenvalues()[i], 0.0));
      if (sigma < removal) continue;
      VariableVector direction = projected.transpose() * eigen.eigenvectors().col(i);
      direction /= sigma;  // v_i, unit, in the range of N_{k-1}
      // sigma / (sigma^2 + lambda^2) with lambda^2 = damping_start^2 (1 - (sigma/start)^2)+.
      const double ratio = sigma / damping_start;
      const double lambda2 =
          ratio < 1.0 ? damping_start * damping_start * (1.0 - ratio * ratio) : 0.0;
      const double gain = sigma / (sigma * sigma + lambda2);
      solution_.noalias() += direction * (gain * eigen.eigenvectors().col(i).dot(error));
      projector_.noalias() -= direction * direction.transpose();
    }
  }
  for (int k = 0; k < levels_; ++k) {
    TaskLevel& l = level_[static_cast<std::size_t>(k)];
    l.residual = (l.matrix * solution_ - l.target).norm();
  }
  return StackStatus::solved;
}

}  // namespace exorehab::control
