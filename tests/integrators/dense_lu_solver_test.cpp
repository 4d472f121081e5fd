// The dense LU solver CVODES uses: solutions against Eigen's LU, in-place solves, and the
// recoverable failure on a singular matrix (the whole integrator suite runs on it).
#include "integrators/dense_lu_solver.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <type_traits>

#include <Eigen/LU>
#include <Eigen/QR>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace flexplan {
namespace {

struct Fixture {
  explicit Fixture(sunindextype n) {
    SUNContext_Create(nullptr, &context);
    solver = newDenseLuSolver(n, context);
    A = SUNDenseMatrix(n, n, context);
    x = N_VNew_Serial(n, context);
    b = N_VNew_Serial(n, context);
  }
  ~Fixture() {
    SUNLinSolFree(solver);
    SUNMatDestroy(A);
    N_VDestroy(x);
    N_VDestroy(b);
    SUNContext_Free(&context);
  }
  Eigen::Map<Eigen::MatrixXd> matrix() {
    return {SUNDenseMatrix_Data(A), SUNDenseMatrix_Rows(A), SUNDenseMatrix_Columns(A)};
  }
  static Eigen::Map<Eigen::VectorXd> view(N_Vector v) {
    return {N_VGetArrayPointer(v), N_VGetLength(v)};
  }
  SUNContext context = nullptr;
  SUNLinearSolver solver = nullptr;
  SUNMatrix A = nullptr;
  N_Vector x = nullptr, b = nullptr;
};

TEST(DenseLuSolver, SolvesLikeLuIncludingInPlace) {
  for (const int n : {1, 5, 12, 48}) {
    Fixture f(n);
    ASSERT_NE(f.solver, nullptr);
    EXPECT_EQ(SUNLinSolGetType(f.solver), SUNLINEARSOLVER_DIRECT);
    // A Newton matrix of CVODES' shape: I - gamma J with a nonsymmetric J.
    const Eigen::MatrixXd J = Eigen::MatrixXd::Random(n, n) * 3.0;
    const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n) - 0.2 * J;
    f.matrix() = M;
    ASSERT_EQ(SUNLinSolInitialize(f.solver), SUNLS_SUCCESS);
    ASSERT_EQ(SUNLinSolSetup(f.solver, f.A), SUNLS_SUCCESS);
    const Eigen::VectorXd rhs = Eigen::VectorXd::Random(n);
    const Eigen::VectorXd expected = M.partialPivLu().solve(rhs);
    Fixture::view(f.b) = rhs;
    ASSERT_EQ(SUNLinSolSolve(f.solver, f.A, f.x, f.b, 0.0), SUNLS_SUCCESS);
    EXPECT_LT((Fixture::view(f.x) - expected).norm(), 1e-12 * expected.norm()) << "n = " << n;
    EXPECT_EQ(Fixture::view(f.b), rhs) << "the right-hand side is left alone";
    ASSERT_EQ(SUNLinSolSolve(f.solver, f.A, f.b, f.b, 0.0), SUNLS_SUCCESS);
    EXPECT_LT((Fixture::view(f.b) - expected).norm(), 1e-12 * expected.norm()) << "in place";
    EXPECT_EQ(SUNLinSolLastFlag(f.solver), SUNLS_SUCCESS);
  }
}

// The Newton matrix of a second-order system in first-order form, [I, −γ I; −γ A, I − γ B],
// badly scaled as an element model's is (A ~ −ω² up to 1e8): the Schur-complement solve agrees
// with the full LU, in place too, with elimination on or off.
Eigen::MatrixXd firstOrderNewtonMatrix(int h, double gamma) {
  const Eigen::VectorXd omega2 =
      (Eigen::VectorXd::LinSpaced(h, 1.0, 8.0).array() * std::log(10.0)).exp().matrix();
  const Eigen::MatrixXd A = -(Eigen::MatrixXd::Random(h, h) * 0.1 +
                              Eigen::MatrixXd(omega2.asDiagonal()));
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(h, h);
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(2 * h, 2 * h);
  M.topRightCorner(h, h) = -gamma * Eigen::MatrixXd::Identity(h, h);
  M.bottomLeftCorner(h, h) = -gamma * A;
  M.bottomRightCorner(h, h) -= gamma * B;
  return M;
}

TEST(DenseLuSolver, FirstOrderFormSolvesLikeLuWithOrWithoutElimination) {
  for (const int h : {1, 6, 24}) {
    for (const bool eliminate : {true, false}) {
      Fixture f(2 * h);
      SUNLinSolFree(f.solver);
      f.solver = newDenseLuSolver(2 * h, f.context, eliminate);
      const Eigen::MatrixXd M = firstOrderNewtonMatrix(h, 1e-3);
      f.matrix() = M;
      ASSERT_EQ(SUNLinSolSetup(f.solver, f.A), SUNLS_SUCCESS);
      const Eigen::VectorXd rhs = Eigen::VectorXd::Random(2 * h);
      const Eigen::VectorXd expected = M.fullPivLu().solve(rhs);
      Fixture::view(f.b) = rhs;
      ASSERT_EQ(SUNLinSolSolve(f.solver, f.A, f.x, f.b, 0.0), SUNLS_SUCCESS);
      const std::string which = "h = " + std::to_string(h) + (eliminate ? ", eliminated" : ", full");
      // Backward stable: the residual at round-off of ‖M‖ ‖x‖ (‖M‖ ~ γ ω² = 1e5 here).
      const double scale = M.norm() * Fixture::view(f.x).norm();
      EXPECT_LT((M * Fixture::view(f.x) - rhs).norm(), 1e-14 * scale) << which;
      EXPECT_LT((Fixture::view(f.x) - expected).norm(), 1e-9 * expected.norm()) << which;
      ASSERT_EQ(SUNLinSolSolve(f.solver, f.A, f.b, f.b, 0.0), SUNLS_SUCCESS);
      EXPECT_LT((Fixture::view(f.b) - expected).norm(), 1e-9 * expected.norm())
          << which << ", in place";
    }
  }
}

// A matrix one entry away from the form (a difference-quotient Jacobian's top rows) is solved by
// the full LU, exactly as Eigen's LU solves it; a singular Schur complement is a recoverable
// setup failure like a singular M.
TEST(DenseLuSolver, MatrixNotQuiteInFirstOrderFormTakesTheFullLu) {
  const int h = 5;
  Fixture f(2 * h);
  Eigen::MatrixXd M = firstOrderNewtonMatrix(h, 1e-3);
  M(2, 2) = 1.0 + 1e-15;
  f.matrix() = M;
  ASSERT_EQ(SUNLinSolSetup(f.solver, f.A), SUNLS_SUCCESS);
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(2 * h);
  Fixture::view(f.b) = rhs;
  ASSERT_EQ(SUNLinSolSolve(f.solver, f.A, f.x, f.b, 0.0), SUNLS_SUCCESS);
  EXPECT_EQ(Fixture::view(f.x), M.partialPivLu().solve(rhs));

  Eigen::MatrixXd singular = firstOrderNewtonMatrix(h, 1.0);
  // M22 − c M21 with c = −1: make its row 0 zero.
  singular.row(h).tail(h).setZero();
  singular.row(h).head(h).setZero();
  f.matrix() = singular;
  EXPECT_EQ(SUNLinSolSetup(f.solver, f.A), SUNLS_LUFACT_FAIL);
}

// An ill-conditioned M (a stiff, badly scaled Newton matrix) is solved exactly as Eigen's own LU
// solve does it.
TEST(DenseLuSolver, IllConditionedMatrixKeepsTheLuAccuracy) {
  const int n = 6;
  Fixture f(n);
  Eigen::VectorXd scales(n);
  scales << 1.0, 1e-3, 1e-6, 1e-9, 1e-11, 1e-12;
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Random(n, n).householderQr().householderQ();
  const Eigen::MatrixXd M = Q * scales.asDiagonal() * Q.transpose();
  f.matrix() = M;
  ASSERT_EQ(SUNLinSolSetup(f.solver, f.A), SUNLS_SUCCESS);
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(n);
  const Eigen::VectorXd lu = M.partialPivLu().solve(rhs);
  Fixture::view(f.b) = rhs;
  ASSERT_EQ(SUNLinSolSolve(f.solver, f.A, f.x, f.b, 0.0), SUNLS_SUCCESS);
  EXPECT_EQ(Fixture::view(f.x), lu);
}

TEST(DenseLuSolver, SingularMatrixIsARecoverableSetupFailure) {
  Fixture f(3);
  Eigen::Matrix3d M;
  M << 1, 2, 3, 2, 4, 6, 0, 1, 1;  // row 2 = 2 x row 1
  f.matrix() = M;
  EXPECT_EQ(SUNLinSolSetup(f.solver, f.A), SUNLS_LUFACT_FAIL);
  EXPECT_EQ(SUNLinSolLastFlag(f.solver), SUNLS_LUFACT_FAIL);
  // Recoverable: CVODES retries with a smaller step, and the next setup succeeds.
  f.matrix() = Eigen::Matrix3d::Identity() - 0.1 * M;
  EXPECT_EQ(SUNLinSolSetup(f.solver, f.A), SUNLS_SUCCESS);
  EXPECT_EQ(SUNLinSolLastFlag(f.solver), SUNLS_SUCCESS);
}

TEST(DenseLuSolver, MatrixOfAnotherSizeIsIllegalInput) {
  Fixture f(4);
  SUNContext context = nullptr;
  SUNContext_Create(nullptr, &context);
  SUNMatrix other = SUNDenseMatrix(3, 3, context);
  EXPECT_EQ(SUNLinSolSetup(f.solver, other), SUNLS_ILL_INPUT);
  SUNMatDestroy(other);
  SUNContext_Free(&context);
}

TEST(DenseLuSolver, EmptySystemIsRefused) {
  SUNContext context = nullptr;
  SUNContext_Create(nullptr, &context);
  EXPECT_EQ(newDenseLuSolver(0, context), nullptr);
  SUNContext_Free(&context);
}

}  // namespace
}  // namespace flexplan
