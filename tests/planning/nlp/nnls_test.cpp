// Lawson–Hanson non-negative least squares against solutions known in closed form and against
// a brute-force search over every passive set.
#include "planning/nlp/nnls.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/QR>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

using ::testing::HasSubstr;

TEST(Nnls, IdentityClipsTheNegativeEntries) {
  const Eigen::Vector4d b(1.5, -2.0, 0.0, 3.0);
  const NnlsResult r = nonNegativeLeastSquares(Eigen::Matrix4d::Identity(), b);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.x.isApprox(Eigen::Vector4d(1.5, 0.0, 0.0, 3.0)));
  EXPECT_NEAR(r.residual_norm, 2.0, 1e-14);
}

TEST(Nnls, OverdeterminedWithAPositiveSolution) {
  // Rows x0 = 2, x0 = 1, x1 = 1: x = (1.5, 1), residual √0.5.
  Eigen::MatrixXd A(3, 2);
  A << 1, 0, 1, 0, 0, 1;
  const NnlsResult r = nonNegativeLeastSquares(A, Eigen::Vector3d(2, 1, 1));
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x[0], 1.5, 1e-14);
  EXPECT_NEAR(r.x[1], 1.0, 1e-14);
  EXPECT_NEAR(r.residual_norm, std::sqrt(0.5), 1e-14);
}

TEST(Nnls, ABoundReachedInsideTheInnerLoop) {
  // Unconstrained least squares gives (1, -1); with x1 = 0 the best x0 is 0.5 (dual of x1: -1.5).
  Eigen::MatrixXd A(3, 2);
  A << 1, 0, 0, 1, 1, 1;
  const Eigen::Vector3d b(1, -1, 0);
  const NnlsResult r = nonNegativeLeastSquares(A, b);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x[0], 0.5, 1e-14);
  EXPECT_EQ(r.x[1], 0.0);
  EXPECT_NEAR(r.residual_norm, std::sqrt(1.5), 1e-14);
}

TEST(Nnls, ATargetInTheNegativeConeGivesZero) {
  Eigen::MatrixXd A(2, 3);
  A << 1, 2, 0.5, 0.3, 1, 2;
  const Eigen::Vector2d b = -A * Eigen::Vector3d(1, 1, 1);
  const NnlsResult r = nonNegativeLeastSquares(A, b);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.x, Eigen::Vector3d::Zero());
  EXPECT_EQ(r.iterations, 0);
}

TEST(Nnls, RepeatedColumnsStillReachTheTarget) {
  // Rank-deficient: any x0 + x1 = 2 with x ≥ 0 is a solution.
  const Eigen::MatrixXd A = Eigen::MatrixXd::Ones(2, 2);
  const NnlsResult r = nonNegativeLeastSquares(A, Eigen::Vector2d(2, 2));
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x.sum(), 2.0, 1e-12);
  EXPECT_GE(r.x.minCoeff(), 0.0);
  EXPECT_LT(r.residual_norm, 1e-12);
}

/// The optimum by exhaustion: every passive set's least squares, kept when non-negative.
double bruteForceResidual(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  double best = b.norm();  // the empty set, x = 0
  for (unsigned mask = 1; mask < (1u << A.cols()); ++mask) {
    Eigen::MatrixXd Ap(A.rows(), 0);
    for (Eigen::Index j = 0; j < A.cols(); ++j) {
      if (mask & (1u << j)) Ap.conservativeResize(Eigen::NoChange, Ap.cols() + 1), Ap.col(Ap.cols() - 1) = A.col(j);
    }
    const Eigen::VectorXd x = Ap.colPivHouseholderQr().solve(b);
    if (x.minCoeff() >= 0.0) best = std::min(best, (Ap * x - b).norm());
  }
  return best;
}

TEST(Nnls, MatchesExhaustiveSearchOnRandomProblems) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (const auto& [m, n] : {std::pair{6, 4}, std::pair{3, 7}, std::pair{5, 5}}) {
    for (int trial = 0; trial < 30; ++trial) {
      Eigen::MatrixXd A(m, n);
      Eigen::VectorXd b(m);
      for (double& a : A.reshaped()) a = normal(rng);
      for (double& v : b) v = normal(rng);
      const NnlsResult r = nonNegativeLeastSquares(A, b);
      ASSERT_TRUE(r.converged) << m << "x" << n << " trial " << trial;
      EXPECT_GE(r.x.minCoeff(), 0.0);
      EXPECT_NEAR(r.residual_norm, bruteForceResidual(A, b), 1e-10) << m << "x" << n << " trial " << trial;
      // The optimality conditions themselves: dual ≤ 0 off the passive set, 0 on it.
      const Eigen::VectorXd w = A.transpose() * (b - A * r.x);
      for (Eigen::Index j = 0; j < n; ++j) {
        if (r.x[j] > 0.0) EXPECT_NEAR(w[j], 0.0, 1e-10);
        else EXPECT_LE(w[j], 1e-10);
      }
    }
  }
}

TEST(Nnls, AnIterationLimitLeavesAFeasiblePoint) {
  NnlsOptions options;
  options.max_iterations = 1;
  const NnlsResult r = nonNegativeLeastSquares(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2, 3), options);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_TRUE(r.x.isApprox(Eigen::Vector3d(0, 0, 3)));  // the largest dual entered first
}

std::string nnlsError(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  try {
    nonNegativeLeastSquares(A, b);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(Nnls, BadInputNamesExpectedAndActual) {
  EXPECT_THAT(nnlsError(Eigen::MatrixXd::Ones(3, 2), Eigen::Vector2d(1, 1)),
              HasSubstr("expected b of size A.rows() = 3, got 2"));
  EXPECT_THAT(nnlsError(Eigen::MatrixXd::Ones(2, 2), Eigen::Vector2d(1, std::nan(""))), HasSubstr("finite"));
}

}  // namespace
}  // namespace flexplan
