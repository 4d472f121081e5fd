#pragma once
// pagmo2 (2.18) adapter: an NlpProblem posed as a pagmo user-defined problem, pagmo's algorithms
// by name. pagmo's headers stay out of this header (they are heavy); the adapter exists only when
// flexplan was built with pagmo (pagmoAvailable()).
//
// Mapping  minimize f(x), x_lo <= x <= x_hi, g_lo <= g(x) <= g_hi  (x ∈ R^n, g ∈ R^m)  to pagmo's
// fitness [f, c_eq (n_ec), c_ineq (n_ic)] with c_eq = 0, c_ineq <= 0:
//   g_lo = g_hi        -> one equality   g - g_lo
//   finite g_hi / g_lo -> one inequality g - g_hi / g_lo - g (each finite side)
//   x bounds           -> pagmo's box bounds (must be finite)
// A failed evaluation (ok = false, NaN objective) has every fitness entry 1e20, so pagmo's
// comparisons rank it last; the adapter still counts it as failed.
//
// Names: "pagmo:<ALG>" with <ALG> one of sga, de, sade, cmaes, pso, ihs, gaco, xnes,
// bee_colony: pagmo's single-objective population algorithms. Left out: pagmo's NLopt and Ipopt
// wrappers (flexplan drives both libraries directly, and Debian's pagmo is built without them)
// and sea/gwo, whose schedules span one evolve() call and so do not survive the
// generation-by-generation driving that gives progress and budgets. All are derivative-free
// and seed-dependent.
//
// Options (numbers as long or double):                    default
//   population       individuals (population-based ones)   50
//   generations      generations after the initial one     200 (ihs: population improvisations
//   each) constraints      how unconstrained algorithms see g:   self_adaptive (pagmo
//   cstrs_self_adaptive)
//                    self_adaptive | death_penalty | kuri | weighted (pagmo unconstrain methods);
//                    gaco and ihs take constraints natively and ignore it
//   initial_point    the problem's start point is one individual              true
//   <pagmo name>     the algorithm's own parameters by pagmo's constructor names, e.g. sga: cr,
//                    eta_c, m, param_m, param_s, crossover, mutation, selection; de: F, CR,
//                    variant, ftol, xtol; pso: omega, eta1, eta2, max_vel, variant, neighb_type,
//                    neighb_param; gaco: ker, q, oracle, acc, threshold, n_gen_mark, focus ...
// memory (sade, cmaes, pso, gaco, xnes) is always on: one evolve() per generation must carry the
// adapted state on.
// Unknown names and values pagmo rejects give InvalidProblem (validate: std::invalid_argument).
// Deterministic for a seed (spec.seed seeds pagmo's algorithm and population).
#include <string>
#include <vector>

#include "planning/nlp/solver_spec.hpp"

namespace flexplan {

/// True when flexplan was built with pagmo2 (then the registry offers "pagmo:<ALG>").
bool pagmoAvailable();

/// The accepted algorithm names without prefix ("sga", "de", ...).
std::vector<std::string> pagmoAlgorithmNames();

/// Why `name` ("pagmo:<ALG>") is refused, and the valid names; says where pagmo:nlopt_* and
/// pagmo:ipopt went (flexplan drives both libraries itself).
std::string unknownPagmoAlgorithm(const std::string& name);
/// True for "pagmo:<ALG>" with a known <ALG>.
bool isPagmoName(const std::string& name);

/// Throws std::invalid_argument for an unknown algorithm, option name or a value pagmo rejects.
void validatePagmoSpec(const SolverSpec& spec);

/// Runs the algorithm, one pagmo evolve() of one generation per history entry (entry 0: the
/// initial population). Stops after `generations` or when `progress` returns false. Status:
/// Feasible (a feasible best) or MaxIterations (never feasible); EvaluationFailed when every
/// evaluation failed; InvalidProblem for bad options, values pagmo rejects or infinite bounds. The
/// result is the best point of every evaluation by Deb's rules with tolerance spec.max_violation.
/// Exceptions from problem.evaluate() propagate.
SolveResult solveWithPagmo(const NlpProblem& problem, const SolverSpec& spec,
                           const ProgressCallback& progress = {});

}  // namespace flexplan
