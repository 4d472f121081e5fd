#pragma once
// Private to the comparison's implementation (compare*.cpp): what its parts share. Not part of
// the API.
//   compare_runs.cpp    TracedProblem, the contenders, their starts, one run
//   compare_report.cpp  analysis (f*, success, summaries, performance profile) and the tables
//   compare_plot.cpp    the gnuplot figures
//   compare_json.cpp    a run as JSON and back (what a rank sends rank 0)
//   compare.cpp         options, compareOptimizers (serial or distributed), writeCompareOutputs
#include <Eigen/Core>
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "planning/output/gnuplot.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/studies/compare.hpp"

namespace flexplan::compare_detail {

// compare_runs.cpp

/// One optimizer of the comparison with its own problem.
struct Contender {
  std::string name;
  SolverSpec spec;  ///< seed set per run
  std::unique_ptr<PlanningProblem> problem;
  bool stochastic = false;
};

/// One contender per options.optimizers entry, in that order, each with its problem posed.
std::vector<Contender> contenders(const ProblemSpec& spec, const CompareOptions& o);

/// The variables a perturbed start sets: those of the problem posed for the GA (the plain
/// parameterization, without the extras a form for gradient solvers may add, e.g. an epigraph
/// bound) that every compared problem has.
std::set<std::string> sharedVariables(const ProblemSpec& spec, const std::vector<Contender>& list);

/// Run r's start values of the shared variables, drawn on `reference` (see compare.hpp).
std::map<std::string, double> drawStart(const PlanningProblem& reference,
                                        const std::set<std::string>& shared, double perturbation,
                                        unsigned long seed);

/// The problem's start point with the `shared` values set (clamped to their bounds).
Eigen::VectorXd startFor(const PlanningProblem& problem,
                         const std::map<std::string, double>& shared);

struct RunContextLocal {
  const CompareOptions& options;
  const CompareCallbacks& callbacks;
  double max_violation;
  std::atomic<bool> stopped{false};
};

/// Task t of the comparison: which run of which contender, from where.
struct CompareTask {
  std::size_t contender = 0;
  int run = 0;
  unsigned long seed = 0;
  bool perturbed = false;
  Eigen::VectorXd start;
};

/// The run record of task t before it ran: who, which run, seed and start.
CompareRun taskRun(const Contender& c, const CompareTask& t);

/// Run r of contender c from `start`, within the budget; sets ctx.stopped when the progress
/// callback asks to stop. Throws std::invalid_argument when the optimizer rejects the problem.
CompareRun runOnce(const Contender& c, int r, unsigned long seed, Eigen::VectorXd start,
                   bool perturbed, RunContextLocal& ctx);

// compare_report.cpp

/// Median; of an even count the mean of the two middle values; NaN for none.
double median(std::vector<double> v);

// compare_plot.cpp

/// The convergence figures (over evaluations, over time) and the performance profile, their
/// .dat files written to `dir`; a figure with nothing to draw has an empty name.
std::vector<GnuplotFigure> compareFigures(const std::filesystem::path& dir,
                                          const CompareReport& report);

}  // namespace flexplan::compare_detail

namespace flexplan {

/// What CompareRunner prepares (compare_runs.cpp) and compareOptimizers reads (compare.cpp).
struct CompareRunner::Impl {
  CompareOptions options;  ///< without the remote
  double max_violation = 1e-6;
  unsigned long base_seed = 1;
  std::vector<compare_detail::Contender> list;
  std::vector<compare_detail::CompareTask> tasks;  ///< round by round
};

}  // namespace flexplan
