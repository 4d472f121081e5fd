#pragma once
// Ipopt (interior point, 3.11+) adapter for NlpProblem. Ipopt's headers stay out of this header.
//
// Defaults set before the user's options: hessian_approximation = limited-memory (NlpProblem has
// no Hessians; "exact" therefore fails), print_level = 0, sb = yes (no banner), constr_viol_tol =
// spec.max_violation (when > 0) so that "Solved" means feasible to the spec's tolerance.
// Every other option is passed through by name: bool -> "yes"/"no", long -> integer (or numeric
// option), double -> numeric (or integer option when integral), string -> string. One option is
// ours and not Ipopt's: fd_threads (long, default 1), threads for finite-difference gradients
// when the problem provides none. An ipopt.opt file in the working directory is ignored.
#include "planning/nlp/solver_spec.hpp"

namespace flexplan {

/// Solves with Ipopt. Statuses: Solve_Succeeded / Solved_To_Acceptable_Level -> Solved (or
/// Infeasible if the point violates spec.max_violation); Infeasible_Problem_Detected -> Infeasible;
/// iteration/CPU-time limits and stops by `progress` -> Feasible when the final point is feasible,
/// else MaxIterations; Invalid_Number_Detected or a failed final point -> EvaluationFailed; an
/// option Ipopt rejects or a bad problem -> InvalidProblem (message names the option); other -> SolverError.
/// History: one entry per Ipopt iteration (objective, inf_pr). Exceptions thrown by
/// problem.evaluate() are rethrown after Ipopt returned.
SolveResult solveWithIpopt(const NlpProblem& problem, const SolverSpec& spec,
                           const ProgressCallback& progress = {});

/// Throws std::invalid_argument naming the first option Ipopt would reject (unknown name, wrong
/// type or value out of range).
void validateIpoptOptions(const OptionMap& options);

}  // namespace flexplan
