#pragma once
// What a solve is asked for, independent of the back-end: the optimizer's name, its options by
// name, the seed, the feasibility tolerance; and the progress callback every back-end calls.
// The registry that dispatches on the name is solver_registry.hpp.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/nlp/nlp.hpp"

namespace flexplan {

/// An optimizer option (or the algorithm part of an optimizer's name) its back-end refuses.
/// `option` names it ("maxeval"; empty when the name is at fault), so that a caller that knows
/// where the option was written (a problem file's line, a --set) can say so.
class SolverOptionError : public std::invalid_argument {
 public:
  SolverOptionError(std::string option_name, const std::string& message)
      : std::invalid_argument(message), option(std::move(option_name)) {}
  std::string option;
};

/// Evaluates xs[i] into out[i] (resized to xs.size()) of `problem` elsewhere than in this
/// process alone, e.g. spread over MPI ranks that hold copies of the same problem; `threads` as
/// for evaluateBatch (nlp_tools.hpp). It must give what evaluateBatch gives (out[i] depends on
/// xs[i] only) and rethrow an evaluation's exception.
using BatchEvaluator =
    std::function<void(const NlpProblem& problem, const std::vector<Eigen::VectorXd>& xs,
                       std::vector<NlpEvaluation>& out, int threads)>;

struct SolverSpec {
  std::string name = "ipopt";   ///< "ipopt", "nlopt:<ALGORITHM>", "ga"
  OptionMap options;            ///< passed through by name to the back-end
  unsigned long seed = 1;
  double max_violation = 1e-6;  ///< feasibility tolerance used to classify results
  /// Largest KKT residual (kkt_check.hpp) with which a deterministic back-end's Solved stands;
  /// above it solve() reports Stalled. Scale-free: relative to the objective's gradient.
  double kkt_tolerance = 1e-3;
  /// Where the GA evaluates its generations (empty: evaluateBatch in this process). Not an
  /// option (never recorded). Only for the very problem whose copies the evaluator holds: a
  /// decorator around it would miss the remote evaluations, so specs built for decorated
  /// problems (hybrid stages, compare runs) never carry it.
  BatchEvaluator batch_evaluator;
  // The early check of a spec needs the back-ends' option tables: validateSolverSpec() in
  // planning/solvers/solver_registry.hpp.
};

/// Called after every iteration/generation (Ipopt: iteration, NLopt: evaluation, GA: generation)
/// with the entry just appended to the history; returning false asks the solver to stop.
using ProgressCallback = std::function<bool(const HistoryEntry&)>;

}  // namespace flexplan
