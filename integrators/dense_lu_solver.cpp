#include "integrators/dense_lu_solver.hpp"

#include <Eigen/LU>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace flexplan {
namespace {

struct Content {
  explicit Content(sunindextype n) : lu(n), solution(n) {}
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXd solution;  ///< before it goes to x (x may be b)
  sunindextype last_flag = SUNLS_SUCCESS;
};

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
  if (n != c.solution.size() || SUNDenseMatrix_Columns(A) != n) {
    return static_cast<int>(c.last_flag = SUNLS_ILL_INPUT);
  }
  c.lu.compute(MatrixMap(SUNDenseMatrix_Data(A), n, n));
  // A zero pivot (singular M) leaves an infinite or NaN factor; rcond() is then 0 or NaN.
  const bool usable = c.lu.matrixLU().allFinite() && c.lu.rcond() > 0.0;
  c.last_flag = usable ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
  return static_cast<int>(c.last_flag);
}

// x := U⁻¹ L⁻¹ x with the unit lower L and the upper U stored in one column-major n x n factor,
// column by column (contiguous axpys). At a few dozen unknowns Eigen's blocked triangular solves
// cost more than this arithmetic.
void substitute(const Eigen::MatrixXd& LU, Eigen::VectorXd& x) {
  const Eigen::Index n = x.size();
  double* xd = x.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double xj = xd[j];
    const double* column = LU.col(j).data();
    for (Eigen::Index i = j + 1; i < n; ++i) xd[i] -= column[i] * xj;
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double* column = LU.col(j).data();
    const double xj = xd[j] /= column[j];
    for (Eigen::Index i = 0; i < j; ++i) xd[i] -= column[i] * xj;
  }
}

int solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  Content& c = content(s);
  const sunindextype n = c.solution.size();
  c.solution.noalias() = c.lu.permutationP() * VectorMap(N_VGetArrayPointer(b), n);
  substitute(c.lu.matrixLU(), c.solution);
  VectorMap(N_VGetArrayPointer(x), n) = c.solution;
  c.last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

sunindextype lastFlag(SUNLinearSolver s) { return content(s).last_flag; }

int space(SUNLinearSolver s, long* real_words, long* int_words) {
  const long n = static_cast<long>(content(s).solution.size());
  *real_words = n * n + n;
  *int_words = 2 * n;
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

SUNLinearSolver newDenseLuSolver(sunindextype n, SUNContext context) {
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
