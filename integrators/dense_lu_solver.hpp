#pragma once
// A SUNDIALS direct linear solver for the small dense Newton matrices of CVODES
// (M = I − γ J, n x n, n up to a few dozen): setup() factors M by Eigen's LU with partial
// pivoting, solve() applies the factors (our forward and back substitution on them).
//
// Why: CVODES solves with the same M many times between setups (every Newton iteration of the
// state and, with forward sensitivities, of each sensitivity: ~9 000 solves against ~50 setups
// on the seed arm with 7 parameters). SUNDIALS' dense back-substitution (SUNLinSol_Dense) walks
// the factors one column at a time through pointer tables; Eigen's vectorized triangular solves
// took a quarter off the 48-state element model's simulation (README, lever table). An explicit
// inverse would be cheaper still per solve, but these matrices are badly scaled (positions and
// velocities in one state: reciprocal condition estimates of 1e-7 on the modal seed arm, 1e-12 on
// the element model), where it loses digits the LU solve keeps.
//
// Contract: A is a dense SUNMatrix (SUNDenseMatrix), square, n = the vector length. setup()
// returns SUNLS_LUFACT_FAIL (recoverable: CVODES retries with a smaller step) when M is singular
// or not finite, SUNLS_ILL_INPUT for a matrix of another size, SUNLS_SUCCESS otherwise; solve()
// requires a successful setup() and may be given x == b. No allocation after construction;
// nothing throws into SUNDIALS.
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nvector.h>

namespace flexplan {

/// A new solver for n x n systems (n >= 1), or nullptr when out of memory or n < 1. Free it
/// with SUNLinSolFree().
SUNLinearSolver newDenseLuSolver(sunindextype n, SUNContext context);

}  // namespace flexplan
