#pragma once
// Non-negative least squares (Lawson & Hanson, "Solving Least Squares Problems", 1974, ch. 23):
//   minimize ‖A x − b‖₂  subject to  x ≥ 0,     A ∈ R^(m x n), b ∈ R^m, x ∈ R^n.
// Active-set method: the passive set P (x_j > 0) grows by the column of largest dual
// w = Aᵀ(b − A x) while max_{j∉P} w_j > tolerance; each step solves the unconstrained least
// squares on P (column-pivoted QR, so a rank-deficient A_P still gives a solution) and, where
// that solution leaves the feasible region, moves back along the segment to its boundary and
// drops the columns that reached zero. At the solution: x ≥ 0, w ≤ tolerance off P, w = 0 on P.
#include <Eigen/Core>

namespace flexplan {

struct NnlsOptions {
  /// Dual threshold: a column enters only while w_j exceeds it. <= 0: 10 ε ‖A‖₁ max(m, n),
  /// round-off on w relative to the size of A (the choice of Lawson & Hanson's own code).
  double tolerance = 0.0;
  /// Outer iterations (columns entering) allowed; <= 0: 3 n. Each is cheap; the limit only
  /// guards against cycling on degenerate data.
  int max_iterations = 0;
};

struct NnlsResult {
  Eigen::VectorXd x;          ///< n, ≥ 0
  double residual_norm = 0.0; ///< ‖A x − b‖₂
  int iterations = 0;         ///< outer iterations used
  bool converged = false;     ///< false: max_iterations reached first (x is still feasible)
};

/// Throws std::invalid_argument when b.size() != A.rows() or A or b holds NaN or inf.
NnlsResult nonNegativeLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                   const NnlsOptions& options = {});

}  // namespace flexplan
