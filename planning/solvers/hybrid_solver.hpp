#pragma once
// A global search handing its best points to a local solver: "hybrid:<GLOBAL>+<LOCAL>" with any
// two registered optimizers, e.g. hybrid:ga+nlopt:LD_SLSQP, hybrid:pagmo:de+ipopt.
//
// Stage 1 runs GLOBAL with its own options on the problem as given, recording every evaluated
// point (x ∈ R^n, f, max violation). Stage 2 ranks those points by Deb's rules (feasible ones by
// objective, then the others by violation), keeps the `starts` best that are distinct (every
// pair differs by more than `distinct` · (x_hi - x_lo) in some variable) and runs LOCAL from each
// in turn, the problem's start point replaced by that point. The result is the best of every
// stage's result by Deb's rules; its history is the global stage's entries followed by each
// local run's, iterations and evaluations counted on from where the previous run ended, so the
// history reads as one run. evaluations (and gradient_evaluations) sum over all runs.
//
// Options:                                                            default
//   starts        local runs (>= 1)                                   3
//   distinct      fraction of each variable's range that separates points (> 0)  1e-3
//   global.<name> passed to GLOBAL as <name> (e.g. global.generations)
//   local.<name>  passed to LOCAL as <name> (e.g. local.maxeval)
// spec.seed and spec.max_violation go to both. The progress callback sees every entry; when it
// asks to stop, no further stage starts. Status: the chosen result's own status (a local
// solver's Solved when it converged feasibly), SolverError/InvalidProblem when a stage fails so.
#include <string>
#include <utility>

#include "planning/nlp/solver_spec.hpp"

namespace flexplan {

/// True for "hybrid:<GLOBAL>+<LOCAL>" (the parts are not checked here).
bool isHybridName(const std::string& name);
/// {GLOBAL, LOCAL} of a hybrid name; throws std::invalid_argument when it is malformed.
std::pair<std::string, std::string> hybridParts(const std::string& name);
/// The stage's SolverSpec: its name, the options under its prefix, seed and tolerance.
SolverSpec hybridStageSpec(const SolverSpec& spec, bool global);
/// Writes a stage's options back under its prefix (replacing the previous ones).
void setHybridStageOptions(SolverSpec& spec, bool global, const OptionMap& options);

/// Throws std::invalid_argument for a malformed name, an unknown part, bad own options or
/// options either stage rejects.
void validateHybridSpec(const SolverSpec& spec);

SolveResult solveWithHybrid(const NlpProblem& problem, const SolverSpec& spec,
                            const ProgressCallback& progress = {});

}  // namespace flexplan
