#pragma once
// The work counters of one integration, shared by every back-end (CVODES, RK4) and carried by
// run records, so that code reporting them needs no integrator header.

namespace flexplan {

struct IntegratorStats {
  long steps = 0;             ///< internal steps taken
  long rhs_evaluations = 0;   ///< calls of f (including difference-quotient Jacobian calls)
  long jacobian_evaluations = 0;  ///< Jacobian evaluations (analytic or difference-quotient)
  long linear_setups = 0;
  long error_test_failures = 0;
  long nonlinear_iterations = 0;
  long nonlinear_failures = 0;
  /// Calls of the sensitivity rhs (all Ns columns per call): of system.sensitivityRhs() for
  /// Exact, of CVODES' DQ routine for DifferenceQuotient (its 2 Ns rhs calls each are counted in
  /// rhs_evaluations). 0 without sensitivities.
  long sensitivity_rhs_evaluations = 0;
  /// Error-test failures caused by S alone: Staggered with error_control only (Simultaneous
  /// counts them in error_test_failures). 0 without sensitivities.
  long sensitivity_error_test_failures = 0;
  /// Nonlinear iterations of the S corrector: Staggered only (Simultaneous iterates on (y, S)
  /// together and counts in nonlinear_iterations). 0 without sensitivities.
  long sensitivity_nonlinear_iterations = 0;
  double wall_time_s = 0.0;
};

}  // namespace flexplan
