#pragma once
// A SUNDIALS direct linear solver for the small dense Newton matrices of CVODES
// (M = I − γ J, n x n, n up to a few dozen): setup() factors M by Eigen's LU with partial
// pivoting, solve() applies the factors (our forward and back substitution on them).
//
// A second-order system written in first order, y = (x, ẋ), ẏ = (ẋ, a(x, ẋ)), has
// J = [0, I; ∂a/∂x, ∂a/∂ẋ] and so M = [I, c I; M21, M22] (h = n/2 rows per block, c = −γ). With
// eliminate_first_order, setup() looks for exactly that form each time and, when M has it,
// factors the h x h Schur complement S = M22 − c M21 instead (det M = det S): solve() then takes
// x2 = S⁻¹ (b2 − M21 b1), x1 = b1 − c x2, half the arithmetic of the full solve and an eighth of
// its factorization. Any other matrix (an odd n, a difference-quotient Jacobian whose top rows
// are not exactly [0, I]) goes through the full LU.
//
// Why: CVODES solves with the same M many times between setups (every Newton iteration of the
// state and, with forward sensitivities, of each sensitivity: ~9 000 solves against ~50 setups
// on the flagship arm with 7 parameters). SUNDIALS' dense back-substitution (SUNLinSol_Dense) walks
// the factors one column at a time through pointer tables; Eigen's vectorized triangular solves
// took a quarter off the 48-state element model's simulation (docs/performance.md, lever table).
// An explicit inverse would be cheaper still per solve, but these matrices are badly scaled
// (positions and velocities in one state: reciprocal condition estimates of 1e-7 on the modal
// flagship arm, 1e-12 on the element model), where it loses digits the LU solve keeps.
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
/// with SUNLinSolFree(). eliminate_first_order: use the block form above when M has it.
SUNLinearSolver newDenseLuSolver(sunindextype n, SUNContext context,
                                 bool eliminate_first_order = true);

}  // namespace flexplan
