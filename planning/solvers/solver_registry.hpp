#pragma once
// The solver registry: every optimizer back-end registers a name pattern, a factory (its solve
// function) and the abilities generic code asks about. The command, compare, sweep and Python
// choose solvers and pose problems through it; no problem and no study branches on a name.
//
//   name             ipopt | ga | nlopt:<ALGORITHM>[:<LOCAL>] | pagmo:<ALGORITHM> (when built with pagmo2)
//   abilities        uses_gradients, prefers_epigraph (smooth peak forms pay off), handles
//                    equalities, stochastic (results depend on the seed)
#include <functional>
#include <string>
#include <vector>

#include "planning/nlp/nlp.hpp"
#include "planning/nlp/solver_spec.hpp"
#include "planning/nlp/formulation.hpp"

namespace flexplan {

struct SolverAbilities {
  bool uses_gradients = false;
  /// The epigraph form of a peak objective (thousands of smooth rows) helps it: SQP-type
  /// methods. Ipopt's log barrier over those rows stalls, so it is false there.
  bool prefers_epigraph = false;
  bool handles_equalities = true;
  bool stochastic = false;
  /// Evaluates through SolverSpec::batch_evaluator when one is set (the GA).
  bool batch_evaluations = false;
};

struct SolverBackend {
  std::string family;   ///< "ipopt", "ga", "nlopt"
  std::string pattern;  ///< the accepted names, for messages ("nlopt:<ALGORITHM>")
  std::function<bool(const std::string& name)> matches;
  /// Throws std::invalid_argument for an unknown algorithm name.
  std::function<SolverAbilities(const std::string& name)> abilities;
  /// Throws std::invalid_argument for bad options (validateSolverSpec()).
  std::function<void(const SolverSpec&)> validate;
  std::function<SolveResult(const NlpProblem&, const SolverSpec&, const ProgressCallback&)> solve;
  /// Sets the options that make the run use `threads` threads (evaluations in parallel).
  std::function<void(SolverSpec&, long threads)> set_threads;
  /// Lifts the back-end's own iteration/evaluation/time limits, so that an outside budget (a
  /// progress callback) is what stops the run.
  std::function<void(SolverSpec&)> lift_limits;
};

/// Early check of a spec, e.g. right after reading a problem file: throws std::invalid_argument
/// for an unknown name, a negative or NaN max_violation, or options the named solver rejects.
/// solve() does not call it: there a bad option gives a result with status InvalidProblem.
void validateSolverSpec(const SolverSpec& spec);

/// The registered back-ends, in registration order.
const std::vector<SolverBackend>& solverBackends();
/// The back-end for `name`; throws std::invalid_argument listing the valid names.
const SolverBackend& solverBackend(const std::string& name);
/// Abilities of the named optimizer; throws std::invalid_argument for an unknown name.
SolverAbilities solverAbilities(const std::string& name);
/// How a problem should be posed for the named optimizer.
Formulation formulationFor(const std::string& optimizer_name);
/// Makes spec's run single-threaded (its back-end's thread options set to 1).
void runSingleThreaded(SolverSpec& spec);
/// Sets spec's thread options to `threads` (> 0).
void setSolverThreads(SolverSpec& spec, long threads);
/// Lifts spec's back-end limits (see SolverBackend::lift_limits).
void liftSolverLimits(SolverSpec& spec);

/// True when the named optimizer uses gradients: "ipopt", and "nlopt:..." when the algorithm or
/// its local optimizer is a gradient one (LD_*, GD_*); false for "ga" and derivative-free NLopt
/// algorithms. Problems use it to pose a smooth form for gradient solvers.
bool usesGradients(const std::string& optimizer_name);

/// Dispatch by spec.name through the solver registry (solvers/solver_registry.hpp). Throws std::invalid_argument for an unknown optimizer name (the message
/// lists the valid ones). Bad options or problem definitions give status InvalidProblem. An
/// exception thrown by problem.evaluate() propagates out of solve() after the back-end returned.
/// When a back-end that is not stochastic returns Solved, solve() checks first-order optimality
/// at its x (checkKkt, kkt_check.hpp, default options) and sets result.kkt_residual; a residual
/// above spec.kkt_tolerance, or no derivatives at x, makes the status Stalled. The message keeps
/// the back-end's reason and adds the residual; the check's evaluations are counted in
/// result.evaluations, as one more iteration and history entry.
SolveResult solve(const NlpProblem& problem, const SolverSpec& spec,
                  const ProgressCallback& progress = {});

}  // namespace flexplan
