#pragma once
// A SUNDIALS direct linear solver for the small dense Newton matrices of CVODES
// (M = I − γ J, n x n, n up to a few dozen): setup() factors M by LU with partial pivoting and,
// when M is well conditioned (reciprocal condition estimate >= 1e-6), keeps M⁻¹; solve() is then
// one matrix–vector product x = M⁻¹ b, else the LU solve.
//
// Why: CVODES solves with the same M many times between setups (every Newton iteration of the
// state and, with forward sensitivities, of each sensitivity: ~9 000 solves against ~50 setups
// on the seed arm with 7 parameters). SUNDIALS' dense back-substitution walks the LU factors
// column by column; one contiguous product is several times cheaper at these sizes, and the
// inverse costs only n³ flops per setup.
//
// Contract: A is a dense SUNMatrix (SUNDenseMatrix), square, n = the vector length. setup()
// returns SUNLS_LUFACT_FAIL (recoverable: CVODES retries with a smaller step) when M is singular
// or its inverse is not finite, SUNLS_SUCCESS otherwise; solve() requires a successful setup().
// No allocation after construction; nothing throws into SUNDIALS.
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nvector.h>

namespace flexplan {

/// A new solver for n x n systems (n >= 1), or nullptr when out of memory. Free it with
/// SUNLinSolFree().
SUNLinearSolver newInverseDenseSolver(sunindextype n, SUNContext context);

}  // namespace flexplan
