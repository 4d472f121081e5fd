#include "planning/nlp/nnls.hpp"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace flexplan {
namespace {

void checkNnlsInput(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  if (b.size() != A.rows()) {
    throw std::invalid_argument("nonNegativeLeastSquares: expected b of size A.rows() = " +
                                std::to_string(A.rows()) + ", got " + std::to_string(b.size()));
  }
  if (!A.allFinite() || !b.allFinite()) {
    throw std::invalid_argument("nonNegativeLeastSquares: expected finite A and b, got NaN or inf");
  }
}

/// The least-squares solution on the passive columns, zero elsewhere.
Eigen::VectorXd passiveSolution(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                const std::vector<bool>& passive) {
  std::vector<Eigen::Index> columns;
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    if (passive[std::size_t(j)]) columns.push_back(j);
  }
  Eigen::MatrixXd Ap(A.rows(), Eigen::Index(columns.size()));
  for (std::size_t k = 0; k < columns.size(); ++k) Ap.col(Eigen::Index(k)) = A.col(columns[k]);
  const Eigen::VectorXd sp = Ap.colPivHouseholderQr().solve(b);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(A.cols());
  for (std::size_t k = 0; k < columns.size(); ++k) s[columns[k]] = sp[Eigen::Index(k)];
  return s;
}

/// The inner loop: from feasible x with `passive` just grown, to a feasible x whose passive
/// least-squares solution is positive. Each pass drops at least one column, so it ends.
void solvePassive(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, std::vector<bool>& passive,
                  Eigen::VectorXd& x) {
  for (;;) {
    const Eigen::VectorXd s = passiveSolution(A, b, passive);
    double alpha = 1.0;
    bool outside = false;
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      if (passive[std::size_t(j)] && s[j] <= 0.0) {
        outside = true;
        alpha = std::min(alpha, x[j] / (x[j] - s[j]));
      }
    }
    if (!outside) {
      x = s;
      return;
    }
    x += alpha * (s - x);
    bool dropped = false;
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      // The column that stopped the step is exactly at its bound in exact arithmetic; round-off
      // may leave it at ±1e-17, so anything not clearly positive leaves P.
      if (passive[std::size_t(j)] && x[j] <= std::numeric_limits<double>::epsilon() * std::abs(s[j])) {
        passive[std::size_t(j)] = false, x[j] = 0.0, dropped = true;
      }
    }
    if (!dropped) return;  // cannot happen in exact arithmetic; never loop forever on round-off
  }
}

double defaultTolerance(const Eigen::MatrixXd& A) {
  const double norm1 = A.size() == 0 ? 0.0 : A.cwiseAbs().colwise().sum().maxCoeff();
  return 10.0 * std::numeric_limits<double>::epsilon() * norm1 * double(std::max(A.rows(), A.cols()));
}

}  // namespace

NnlsResult nonNegativeLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                   const NnlsOptions& options) {
  checkNnlsInput(A, b);
  const Eigen::Index n = A.cols();
  const double tol = options.tolerance > 0.0 ? options.tolerance : defaultTolerance(A);
  const int max_iterations = options.max_iterations > 0 ? options.max_iterations : int(3 * n);
  NnlsResult r;
  r.x = Eigen::VectorXd::Zero(n);
  std::vector<bool> passive(std::size_t(n), false);
  // A column whose entry round-off undid at once (its passive solution not positive although
  // w_j > tol) would be chosen again and again: it waits until another column changes x.
  std::vector<bool> refused(std::size_t(n), false);
  for (;;) {
    const Eigen::VectorXd w = A.transpose() * (b - A * r.x);
    Eigen::Index entering = -1;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!passive[std::size_t(j)] && !refused[std::size_t(j)] && w[j] > tol && (entering < 0 || w[j] > w[entering])) entering = j;
    }
    if (entering < 0) {
      r.converged = true;
      break;
    }
    if (r.iterations == max_iterations) break;
    ++r.iterations;
    passive[std::size_t(entering)] = true;
    solvePassive(A, b, passive, r.x);
    if (passive[std::size_t(entering)]) std::fill(refused.begin(), refused.end(), false);
    else refused[std::size_t(entering)] = true;
  }
  r.residual_norm = (A * r.x - b).norm();
  return r;
}

}  // namespace flexplan
