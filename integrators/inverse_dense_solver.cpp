#include "integrators/inverse_dense_solver.hpp"

#include <Eigen/LU>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace flexplan {
namespace {

struct Content {
  explicit Content(sunindextype n) : lu(n), inverse(n, n), scratch(n) {}
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::MatrixXd inverse;
  Eigen::VectorXd scratch;  ///< the solution before it goes to x (x may be b)
  bool use_inverse = false;
  sunindextype last_flag = SUNLS_SUCCESS;
};

// Below this reciprocal condition estimate the explicit inverse would lose more digits than the
// LU solve does (its error grows like eps / rcond): solve with the factors instead. Stiff Newton
// matrices reach it (the near-rigid-link test of the arm, stiffness x 1e5).
constexpr double kInverseRcond = 1e-6;

using MatrixMap = Eigen::Map<const Eigen::MatrixXd>;
using VectorMap = Eigen::Map<Eigen::VectorXd>;

Content& content(SUNLinearSolver s) { return *static_cast<Content*>(s->content); }

SUNLinearSolver_Type solverType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID solverId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int initialize(SUNLinearSolver s) {
  content(s).last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

int setup(SUNLinearSolver s, SUNMatrix A) {
  Content& c = content(s);
  const sunindextype n = SUNDenseMatrix_Rows(A);
  if (n != c.inverse.rows() || SUNDenseMatrix_Columns(A) != n) {
    return static_cast<int>(c.last_flag = SUNLS_ILL_INPUT);
  }
  try {
    c.lu.compute(MatrixMap(SUNDenseMatrix_Data(A), n, n));
    // A zero pivot (singular M) makes the factor non-finite: recoverable for CVODES.
    const double rcond = c.lu.rcond();
    c.use_inverse = rcond >= kInverseRcond;
    if (c.use_inverse) c.inverse = c.lu.inverse();
    const bool finite = c.use_inverse ? c.inverse.allFinite() : c.lu.matrixLU().allFinite();
    c.last_flag = finite && rcond > 0.0 ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
  } catch (...) {
    c.last_flag = SUNLS_LUFACT_FAIL;
  }
  return static_cast<int>(c.last_flag);
}

int solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  Content& c = content(s);
  const sunindextype n = c.inverse.rows();
  VectorMap xv(N_VGetArrayPointer(x), n);
  const VectorMap bv(N_VGetArrayPointer(b), n);  // may be x itself: CVODES solves in place
  if (c.use_inverse) {
    c.scratch.noalias() = c.inverse * bv;
  } else {
    c.scratch = c.lu.solve(bv);
  }
  xv = c.scratch;
  c.last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

sunindextype lastFlag(SUNLinearSolver s) { return content(s).last_flag; }

int space(SUNLinearSolver s, long* real_words, long* int_words) {
  const long n = static_cast<long>(content(s).inverse.rows());
  *real_words = 3 * n * n;
  *int_words = n;
  return SUNLS_SUCCESS;
}

int freeSolver(SUNLinearSolver s) {
  if (s == nullptr) return SUNLS_SUCCESS;
  delete static_cast<Content*>(s->content);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

}  // namespace

SUNLinearSolver newInverseDenseSolver(sunindextype n, SUNContext context) {
  if (n < 1) return nullptr;
  SUNLinearSolver s = SUNLinSolNewEmpty(context);
  if (s == nullptr) return nullptr;
  try {
    s->content = new Content(n);
  } catch (...) {
    s->content = nullptr;
  }
  if (s->content == nullptr) {
    SUNLinSolFreeEmpty(s);
    return nullptr;
  }
  s->ops->gettype = solverType;
  s->ops->getid = solverId;
  s->ops->initialize = initialize;
  s->ops->setup = setup;
  s->ops->solve = solve;
  s->ops->lastflag = lastFlag;
  s->ops->space = space;
  s->ops->free = freeSolver;
  return s;
}

}  // namespace flexplan
