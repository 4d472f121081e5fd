#pragma once
// flexplan compare: several optimizers on one planning problem, on equal terms (the "compare" verb
// of the command"). Every optimizer gets
//   - its own PlanningProblem built from a copy of the spec whose `optimizer` is that optimizer's
//     SolverSpec (the objective form may depend on the optimizer, e.g. an epigraph variable for
//     gradient solvers), hence possibly its own decision variables;
//   - the same feasibility tolerance, SolverSpec::max_violation of the problem file;
//   - the same start points (local solvers) or seeds (stochastic solvers), run by run:
//       stochastic (the GA, NLopt's G* algorithms): seed = base + r, the problem's start point;
//       local (Ipopt, every other NLopt algorithm):  run 0 the problem's start point; run r > 0 a
//         start drawn uniformly in [x0_i - h_i, x0_i + h_i] ∩ [lo_i, hi_i] with
//         h_i = perturbation·(hi_i - lo_i) (perturbation·max(1, |x0_i|) for an infinite range) by
//         std::mt19937_64 seeded with base + r. The draw is made once per run, BY VARIABLE NAME,
//         on the first local optimizer's problem, for the shared variables: those of the problem
//         posed for the GA (the plain parameterization) that every compared problem has. Every
//         local optimizer's run r starts there; other variables (e.g. the epigraph bound a form
//         for gradient solvers adds) keep their problem's own start;
//   - the same budget, when one is given: model evaluations or wall seconds, counted by a
//     decorator around the problem (TracedProblem) and enforced through the ProgressCallback
//     (the run stops after the iteration/generation in which it was used up, so it may overrun by
//     one iteration's worth). The back-ends' own limits are then lifted so the budget binds:
//       ipopt           max_iter = 100000000
//       nlopt:*         maxeval = 0 and maxtime = 0 (NLopt: no limit)
//       ga              generations = 1000000000
//     Without a budget every optimizer runs with its own options: the problem file's for the
//     file's optimizer, the back-end's defaults for the others (as `flexplan solve --optimizer`).
// Runs are sequential (timings stay comparable), in rounds: run 0 of every optimizer, then run 1...
// Task t of a comparison of S optimizers is run t / S of optimizer t mod S (this order).
//
// Distributed runs (CompareOptions::remote, set by the MPI front end): ranks 1..R-1 run tasks
// too, each handed the next task as soon as it is free (the dynamic queue of work_queue.hpp),
// and this process (rank 0) runs tasks as well. Every rank poses the same problems and draws the
// same starts and seeds (CompareRunner), so every run's numbers equal the serial run's; the runs
// are reported in task order, with CompareRun::rank saying where each ran (compare.csv and
// compare.md gain a `rank` column, compare.md the rank count). A run that fails on a rank (an
// exception there, or the rank's message) becomes a run with status SolverError and the message;
// the comparison goes on. Each rank's runs are sequential, so timings stay comparable as long as
// every rank has a core of its own.
//
// Results: best known f* = the lowest objective of a feasible run (violation <= max_violation)
// over all runs. A run succeeds when it is feasible and f - f* <= tolerance·|f*|. The cost of a
// run, for the Dolan–Moré performance profile, is the number of model evaluations after which its
// best feasible objective so far first met that target (+inf for a run that did not succeed);
// instances are the run indices, ratio ρ_{s,r} = cost_{s,r} / min_s cost_{s,r}, profile
// P_s(τ) = |{r : ρ_{s,r} <= τ}| / #instances.
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/nlp/nlp.hpp"
#include "planning/nlp/nlp_tools.hpp"
#include "planning/spec/problem_spec.hpp"
#include "planning/io/run_output.hpp"
#include "planning/nlp/forwarding_problem.hpp"

namespace flexplan {

/// What stops every run of a comparison.
struct CompareBudget {
  enum class Kind { None, Evaluations, Seconds };
  Kind kind = Kind::None;
  double value = 0.0;  ///< model evaluations (an integer >= 1) or wall seconds (> 0)

  /// "evaluations=N", "seconds=S" or "none". Throws std::invalid_argument saying what was
  /// expected and what was given.
  static CompareBudget parse(const std::string& text);
  /// The text parse() reads ("evaluations=500", "seconds=2.5", "none").
  std::string text() const;
  void validate() const;
  /// True once `evaluations` or `elapsed_s` reached the budget (never for Kind::None).
  bool exhausted(long evaluations, double elapsed_s) const;
};

struct CompareRun;

/// Runs tasks of a comparison in other processes; see "Distributed runs" above.
struct CompareRemote {
  int ranks = 1;  ///< processes in the job, this one included (1: not distributed)
  /// Runs task `task` on rank `rank` (1..ranks-1) and returns the run; throws
  /// std::invalid_argument when the optimizer rejected the problem there, another
  /// std::exception with the rank's message when the run failed there. Called from one thread
  /// per remote rank.
  std::function<CompareRun(int rank, int task)> run;
};

struct CompareOptions {
  std::vector<std::string>
      optimizers;  ///< SolverSpec names ("ipopt", "nlopt:LD_SLSQP", "ga"), distinct
  int runs = 1;    ///< runs per optimizer (>= 1)
  CompareBudget budget;
  double tolerance = 0.01;            ///< success: f - f* <= tolerance·|f*| (>= 0)
  std::optional<unsigned long> seed;  ///< base seed; empty: the problem file's optimizer.seed
  double perturbation = 0.1;          ///< start perturbation half-width / variable range, (0, 1]
  /// Evaluation threads of every optimizer (GA `threads`, Ipopt/NLopt `fd_threads`), the same for
  /// all so that times compare; 0 keeps each optimizer's own setting.
  int threads = 1;
  /// Extra back-end options per optimizer name, applied over the file's (or default) options and
  /// over `threads`; the budget's lifted limits still win.
  std::map<std::string, OptionMap> optimizer_options;
  CompareRemote remote;  ///< distributed runs (not checked by validate())

  /// Throws std::invalid_argument naming the field, what was expected and what was given
  /// (unknown optimizer names included: the message lists the valid ones).
  void validate() const;
};

/// Adds "OPTIMIZER:KEY=VALUE" (e.g. "ga:population=24", "nlopt:LN_COBYLA:maxeval=300") to
/// options.optimizer_options. VALUE: an integer becomes a long, a decimal number a double,
/// true/false a bool, anything else a string (as optimizer.options in a problem file). Throws
/// std::invalid_argument for a malformed text.
void addOptimizerOption(CompareOptions& options, const std::string& text);

/// True for the optimizers whose runs differ by seed (ga, nlopt:G*); false for local solvers.
bool isStochasticOptimizer(const std::string& name);

/// The best feasible objective so far, after `evaluations` model evaluations of a run.
struct CompareTracePoint {
  long evaluations = 0;
  double elapsed_s = 0.0;
  double objective = 0.0;
};

/// Decorator that gives a solver another start point and watches what it evaluates: forwards
/// everything else (sizes, bounds, names, providesGradients, evaluate) to `inner`. Counts every
/// evaluate() call (with finite differences around it, every model evaluation) and keeps the
/// trace of improvements of the best feasible objective (violation <= max_violation).
/// evaluate() is thread-safe when inner's is: the bookkeeping is behind a mutex, taken after the
/// evaluation.
class TracedProblem final : public BoundedForwardingProblem {
 public:
  /// Non-owning: `inner` must outlive this. `start` has inner.numVariables() entries (else
  /// std::invalid_argument). The clock of elapsedSeconds() starts here.
  TracedProblem(const NlpProblem& inner, Eigen::VectorXd start, double max_violation);

  Eigen::VectorXd startPoint() const override { return start_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;

  long evaluations() const;
  double elapsedSeconds() const;
  /// Improvements of the best feasible objective, in order of evaluation count.
  std::vector<CompareTracePoint> trace() const;

 private:
  Eigen::VectorXd start_;
  double max_violation_;
  std::chrono::steady_clock::time_point clock_start_;
  mutable std::mutex mutex_;
  mutable long evaluations_ = 0;
  mutable std::vector<CompareTracePoint> trace_;
};

/// One run of one optimizer.
struct CompareRun {
  std::string optimizer;
  int run = 0;                   ///< 0-based
  unsigned long seed = 0;        ///< base + run (seeds the solver, and the start perturbation)
  bool stochastic = false;       ///< isStochasticOptimizer(optimizer)
  bool perturbed_start = false;  ///< a local solver's run > 0
  std::vector<std::string> variable_names;  ///< of this optimizer's problem (n)
  Eigen::VectorXd start;                    ///< the start point given to the solver (n)
  SolveResult result;
  std::vector<CompareTracePoint> trace;  ///< best feasible objective so far (TracedProblem)
  long evaluations = 0;                  ///< model evaluations counted by TracedProblem
  double elapsed_s = 0.0;                ///< wall time of the run, TracedProblem's clock
  /// The record's table_metrics at result.x (name, value), in the record's order; empty when the
  /// run has no point to simulate.
  std::vector<std::pair<std::string, double>> metrics;
  int rank = 0;  ///< the MPI rank that ran it (0 when not distributed)
};

/// A run as one JSON object (every field; numbers round-trip exactly, NaN and ±inf as strings)
/// and back. compareRunFromJson throws std::invalid_argument for malformed text.
std::string compareRunJson(const CompareRun& run);
CompareRun compareRunFromJson(const std::string& text);

struct CompareReport {
  std::string problem_name, problem_source, problem_hash;
  CompareOptions options;            ///< as run, with the seed resolved
  double max_violation = 1e-6;       ///< the feasibility tolerance every optimizer got
  std::vector<int> num_variables;    ///< per optimizer (options.optimizers order)
  std::vector<int> num_constraints;  ///< per optimizer
  std::vector<CompareRun> runs;      ///< in task order (round by round)
  int ranks = 1;                     ///< processes that ran them (options.remote.ranks)
  bool interrupted = false;          ///< stopped by the progress callback; finished runs are kept
};

/// Optional observers of a comparison.
struct CompareCallbacks {
  /// After every iteration of the current run; false stops the comparison: the current run is
  /// dropped, report.interrupted is set and the finished runs are returned.
  std::function<bool(const std::string& optimizer, int run, const HistoryEntry& entry)> progress;
  /// After each finished run.
  std::function<void(const CompareRun& run)> run_finished;
  /// After each finished run (after run_finished): the report of the runs finished so far, in
  /// task order, so that the tables can be written as the comparison goes.
  std::function<void(const CompareReport& so_far)> report_updated;
};
// With distributed runs the callbacks are called one at a time, from several threads.

/// The comparison prepared as compareOptimizers prepares it (the same spec and options give the
/// same problems, starts and seeds), running single tasks on request: the worker side of a
/// distributed comparison. Throws like compareOptimizers' preparation.
class CompareRunner {
 public:
  CompareRunner(const ProblemSpec& spec, const CompareOptions& options);
  ~CompareRunner();
  CompareRunner(const CompareRunner&) = delete;
  CompareRunner& operator=(const CompareRunner&) = delete;
  /// runs × optimizers.
  int tasks() const;
  /// Runs task `task` (0 <= task < tasks()) within the budget. `progress` as in
  /// CompareCallbacks; when it stops the run, *stopped is set and the returned run is
  /// incomplete. Throws std::invalid_argument when the optimizer rejects the problem.
  CompareRun run(int task, const CompareCallbacks& callbacks = {}, bool* stopped = nullptr) const;

  struct Impl;
  /// What it prepared, for the comparison's implementation (compare_internal.hpp).
  const Impl& prepared() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Runs the comparison (see the top of this header). Throws std::invalid_argument for bad options
/// (options.validate()), a spec that cannot be posed, or an optimizer that rejects its options or
/// the problem (status InvalidProblem, found in its first run). An exception thrown by a
/// model evaluation becomes a run with status SolverError and the exception's message.
CompareReport compareOptimizers(const ProblemSpec& spec, const CompareOptions& options,
                                const CompareCallbacks& callbacks = {});

// ----------------------------------------------------------------------------------- analysis

/// result.max_violation <= max_violation and a finite objective.
bool isFeasibleRun(const CompareRun& run, double max_violation);
/// f* : the lowest objective of a feasible run; NaN when no run is feasible.
double bestKnownObjective(const CompareReport& report);
/// f - best <= tolerance·|best| (false for NaN).
bool withinTolerance(double objective, double best, double tolerance);
/// Feasible and within report.options.tolerance of bestKnownObjective(report).
bool runSucceeded(const CompareRun& run, const CompareReport& report);
/// Model evaluations after which the run's trace first met the success target; +inf when the run
/// did not succeed (its result.evaluations if it succeeded but the trace never met the target).
double evaluationsToTarget(const CompareRun& run, const CompareReport& report);

struct OptimizerSummary {
  std::string optimizer;
  int runs = 0;
  int feasible_runs = 0;
  int successes = 0;
  double success_rate = 0.0;  ///< successes / runs
  /// Over the feasible runs (NaN when there is none): median, lowest and highest objective.
  double median_objective = 0.0, best_objective = 0.0, worst_objective = 0.0;
  double median_evaluations = 0.0;  ///< over all runs
  double median_wall_s = 0.0;       ///< over all runs, result.wall_time_s
};

/// One summary per optimizer, in options.optimizers order. Medians of an even count average the
/// two middle values.
std::vector<OptimizerSummary> summarizeComparison(const CompareReport& report);

struct PerformanceProfile {
  std::vector<std::string> optimizers;  ///< s = 0..S-1
  std::vector<int> instances;           ///< run indices that every optimizer finished
  Eigen::MatrixXd cost;                 ///< S x instances: evaluationsToTarget, +inf = never
  Eigen::MatrixXd ratio;                ///< S x instances: cost / column minimum (+inf if that is)
  /// P_s(τ): the share of instances with ratio(s, ·) <= tau (0 without instances).
  double fraction(int s, double tau) const;
};

PerformanceProfile performanceProfile(const CompareReport& report);

// ------------------------------------------------------------------------------------ outputs

/// compare.csv: one row per run: optimizer,run,seed,kind,start,status,success,feasible,objective,
/// violation,evaluations,gradient_evaluations,iterations,wall_s,evaluations_to_target,message,
/// then one column per table metric, then `rank` when distributed (report.ranks > 1).
std::string compareCsvText(const CompareReport& report);
/// compare_history.csv, long format: optimizer,run,event,evaluations,elapsed_s,best_objective;
/// one "improvement" row per trace point and one "end" row per run (its final count and best,
/// nan when it found no feasible point).
std::string compareHistoryCsvText(const CompareReport& report);
/// compare.md: a header (problem, hash, budget, runs, tolerances, sizes, best known), the summary
/// table (one row per optimizer) and one table of runs per optimizer.
std::string compareMarkdown(const CompareReport& report);

/// Writes compare.csv, compare_history.csv and compare.md atomically (the tables of the runs
/// finished so far, e.g. from CompareCallbacks::report_updated). Throws std::runtime_error when a
/// file cannot be written.
void writeCompareTables(const std::filesystem::path& dir, const CompareReport& report);

/// Writes compare.csv, compare_history.csv, compare.md and, through gnuplot (pngcairo; the
/// script compare.gp and its .dat files stay in dir):
///   compare_convergence_evaluations.png  best feasible objective so far vs model evaluations
///   compare_convergence_time.png         ... vs wall seconds (median line, min–max band)
///   compare_profile.png                  the performance profile P_s(τ)
/// Files are written atomically (writeFileAtomic). Never throws for gnuplot: the report says what
/// went wrong. Throws std::runtime_error when a file cannot be written.
PlotReport writeCompareOutputs(const std::filesystem::path& dir, const CompareReport& report);

}  // namespace flexplan
