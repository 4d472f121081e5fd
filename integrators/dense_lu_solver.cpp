#include "integrators/dense_lu_solver.hpp"

#include <Eigen/LU>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace flexplan {
namespace {

struct Content {
  Content(sunindextype n, bool eliminate)
      : lu(n),
        solution(n),
        half(eliminate && n % 2 == 0 ? n / 2 : 0),
        lower(half, half),
        schur_lu(half) {}
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;  ///< M, when it is not in the block form
  Eigen::VectorXd solution;                 ///< before it goes to x (x may be b)
  /// The block form M = [I, c I; M21, M22] (half x half blocks; half = 0: never looked for).
  Eigen::Index half;
  bool blocked = false;   ///< the last setup found the block form
  double coupling = 0.0;  ///< c
  Eigen::MatrixXd lower;  ///< M21
  Eigen::PartialPivLU<Eigen::MatrixXd> schur_lu;  ///< of M22 − c M21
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

// Is the top half of M exactly [I, c I]? The Newton matrix I − γ J of a second-order system in
// first-order form, y = (x, ẋ) with J = [0, I; ∂a/∂x, ∂a/∂ẋ], is (c = −γ; exact zeros and ones:
// CVODES forms M = I − γ J entry by entry).
bool hasFirstOrderForm(const MatrixMap& M, Eigen::Index h, double& c) {
  c = M(0, h);
  for (Eigen::Index j = 0; j < 2 * h; ++j) {
    const Eigen::Index diagonal = j < h ? j : j - h;
    const double on_diagonal = j < h ? 1.0 : c;
    for (Eigen::Index i = 0; i < h; ++i) {
      if (M(i, j) != (i == diagonal ? on_diagonal : 0.0)) return false;
    }
  }
  return true;
}

// A zero pivot (singular matrix) leaves an infinite or NaN factor; rcond() is then 0 or NaN.
bool usable(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu) {
  return lu.matrixLU().allFinite() && lu.rcond() > 0.0;
}

int setup(SUNLinearSolver s, SUNMatrix A) {
  Content& c = content(s);
  const sunindextype n = SUNDenseMatrix_Rows(A);
  if (n != c.solution.size() || SUNDenseMatrix_Columns(A) != n) {
    return static_cast<int>(c.last_flag = SUNLS_ILL_INPUT);
  }
  const MatrixMap M(SUNDenseMatrix_Data(A), n, n);
  const Eigen::Index h = c.half;
  c.blocked = h > 0 && hasFirstOrderForm(M, h, c.coupling);
  bool ok = false;
  if (c.blocked) {
    // x1 = b1 − c x2 leaves (M22 − c M21) x2 = b2 − M21 b1: det M = det(M22 − c M21).
    c.lower = M.bottomLeftCorner(h, h);
    c.schur_lu.compute(M.bottomRightCorner(h, h) - c.coupling * c.lower);
    ok = usable(c.schur_lu);
  } else {
    c.lu.compute(M);
    ok = usable(c.lu);
  }
  c.last_flag = ok ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
  return static_cast<int>(c.last_flag);
}

// x := U⁻¹ L⁻¹ P b with the unit lower L and the upper U stored in one column-major n x n factor,
// column by column (contiguous axpys). At a few dozen unknowns Eigen's blocked triangular solves
// cost more than this arithmetic.
void permuteAndSubstitute(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const double* b,
                          double* x) {
  const Eigen::MatrixXd& LU = lu.matrixLU();
  const Eigen::Index n = LU.rows();
  const auto& to = lu.permutationP().indices();
  for (Eigen::Index i = 0; i < n; ++i) x[to[i]] = b[i];
  for (Eigen::Index j = 0; j < n; ++j) {
    const double xj = x[j];
    const double* column = LU.col(j).data();
    for (Eigen::Index i = j + 1; i < n; ++i) x[i] -= column[i] * xj;
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double* column = LU.col(j).data();
    const double xj = x[j] /= column[j];
    for (Eigen::Index i = 0; i < j; ++i) x[i] -= column[i] * xj;
  }
}

// The block form's solve: x2 from the Schur complement, then x1 = b1 − c x2.
void solveBlocked(Content& c, const double* b, double* x) {
  const Eigen::Index h = c.half;
  double* r = c.solution.data();  // b2 − M21 b1, then permuted into x2 by the substitution
  Eigen::Map<Eigen::VectorXd> residual(r, h);
  residual = Eigen::Map<const Eigen::VectorXd>(b + h, h);
  residual.noalias() -= c.lower * Eigen::Map<const Eigen::VectorXd>(b, h);
  double* x2 = c.solution.data() + h;
  permuteAndSubstitute(c.schur_lu, r, x2);
  for (Eigen::Index i = 0; i < h; ++i) x[i] = b[i] - c.coupling * x2[i];
  for (Eigen::Index i = 0; i < h; ++i) x[h + i] = x2[i];
}

int solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  Content& c = content(s);
  const sunindextype n = c.solution.size();
  double* xd = N_VGetArrayPointer(x);
  const double* bd = N_VGetArrayPointer(b);
  if (c.blocked) {
    solveBlocked(c, bd, xd);  // reads b1 before it writes x1, and b2 before x2
  } else {
    permuteAndSubstitute(c.lu, bd, c.solution.data());
    VectorMap(xd, n) = c.solution;
  }
  c.last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

sunindextype lastFlag(SUNLinearSolver s) { return content(s).last_flag; }

int space(SUNLinearSolver s, long* real_words, long* int_words) {
  const long n = static_cast<long>(content(s).solution.size());
  const long h = static_cast<long>(content(s).half);
  *real_words = n * n + n + 2 * h * h;  // M21 and the complement's factor
  *int_words = 2 * (n + h);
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

SUNLinearSolver newDenseLuSolver(sunindextype n, SUNContext context, bool eliminate_first_order) {
  if (n < 1) return nullptr;
  SUNLinearSolver s = SUNLinSolNewEmpty(context);
  if (s == nullptr) return nullptr;
  try {
    s->content = new Content(n, eliminate_first_order);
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
