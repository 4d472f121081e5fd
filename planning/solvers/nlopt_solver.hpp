#pragma once
// NLopt (2.7) adapter for NlpProblem. NLopt's header stays out of this header.
//
// Names: "nlopt:<ALG>" (e.g. nlopt:LD_SLSQP, nlopt:LN_COBYLA, nlopt:GN_ISRES) or, for the
// algorithms that drive a local one (AUGLAG, AUGLAG_EQ, G_MLSL, G_MLSL_LDS, and optionally the
// LN_/LD_AUGLAG* and *_MLSL* variants), "nlopt:<ALG>:<LOCAL>", e.g. nlopt:AUGLAG:LD_LBFGS.
// Constraints g_lo <= g <= g_hi become c(x) <= 0 (one per finite side) or, when g_lo = g_hi, an
// equality; only algorithms that accept them natively get them (MMA, CCSAQ, SLSQP, COBYLA,
// ISRES, AGS and ORIG_DIRECT(_L) take inequalities; SLSQP, COBYLA, ISRES and AUGLAG* also
// equalities); otherwise InvalidProblem suggesting AUGLAG. Global algorithms (GN_/GD_/G_) need
// finite bounds. Gradient-based ones get finite-difference gradients when the problem has none.
//
// Options (numbers as long or double):        default
//   xtol_rel, ftol_rel, ftol_abs, xtol_abs      1e-6, 1e-8, 0 (off), 0 (off)
//   maxeval, maxtime [s], stopval               2000, 0 (off), -inf (off)
//   constraint_tol (per constraint)             spec.max_violation
//   population (stochastic algorithms)          0 = NLopt's default
//   initial_step (derivative-free, all x_i)     0 = NLopt's default
//   local.xtol_rel, local.ftol_rel, local.ftol_abs, local.xtol_abs, local.maxeval
//                                               1e-6, 1e-8, 0, 0, 0: the local optimizer's
//   fd_threads                                  1: threads for finite-difference gradients
//   inner_maxeval, verbosity, dual_algorithm, dual_ftol_rel, dual_ftol_abs, dual_xtol_rel,
//   dual_xtol_abs, dual_maxeval                 NLopt 2.7's nlopt_set_param names (MMA/CCSAQ)
// Unknown option names give InvalidProblem. spec.seed seeds NLopt's random generator.
#include <string>
#include <vector>

#include "planning/nlp/solver_spec.hpp"

namespace flexplan {

/// Solves with NLopt. Statuses (feasible: violation <= spec.max_violation): SUCCESS, STOPVAL,
/// FTOL, XTOL -> Solved if feasible, else Infeasible; MAXEVAL, MAXTIME, a stop by `progress` ->
/// Feasible if feasible, else MaxIterations; ROUNDOFF_LIMITED -> Solved if feasible, else
/// SolverError; INVALID_ARGS -> InvalidProblem; other failures -> SolverError; a final point whose
/// evaluation failed -> EvaluationFailed. The best feasible point seen is returned when the
/// algorithm's final point is worse or infeasible. History: one entry per evaluation (iteration =
/// evaluation count, the best feasible objective so far, or the current point's values while
/// nothing was feasible). Throws std::invalid_argument for an unknown algorithm name; rethrows
/// exceptions from problem.evaluate() after NLopt returned.
SolveResult solveWithNlopt(const NlpProblem& problem, const SolverSpec& spec,
                           const ProgressCallback& progress = {});

/// The algorithm names NLopt knows, without prefix ("LD_SLSQP", ...).
std::vector<std::string> nloptAlgorithmNames();

/// True when the named algorithm ("nlopt:<ALG>[:<LOCAL>]") accepts equality constraints.
/// Throws std::invalid_argument for an unknown algorithm.
bool nloptTakesEqualities(const std::string& name);

/// Throws std::invalid_argument for an unknown algorithm, an unknown option name or a value of the
/// wrong type or range in spec (the checks solveWithNlopt makes before it starts).
void validateNloptSpec(const SolverSpec& spec);

}  // namespace flexplan
