// Running a sweep's cases: one case (solved or simulated into its run folder), and the run of
// the pending cases, serially or on -j threads, with stop requests and progress (ETA) reports.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "planning/io/run_output.hpp"
#include "planning/nlp/nlp_tools.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/studies/sweep.hpp"
#include "planning/studies/sweep_internal.hpp"
#include "planning/studies/work_queue.hpp"

namespace flexplan {
namespace fs = std::filesystem;
using sweep_detail::isSuccessStatus;
using sweep_detail::PreparedSweep;
using sweep_detail::writeSweepCsv;

namespace {

// =============================================================================================
// One case

/// A case's record never stops the sweep: even bad input becomes a failed record of that case.
template <class Record>
RunRecord recordOrFailure(Record&& record) {
  try {
    return record();
  } catch (const std::exception& e) {
    RunRecord failed;
    failed.ok = false;
    failed.message = e.what();
    return failed;
  }
}

struct CaseContext {
  const SweepOptions& options;
  const fs::path& dir;
  const SweepStopRequest& stop;
};

struct CaseOutcome {
  std::optional<SweepRow> row;        ///< empty: stopped before it finished
  std::vector<std::string> warnings;  ///< case plots
};

SolveResult solveCase(const PlanningProblem& problem, const ProblemSpec& spec,
                      const CaseContext& ctx, bool& stopped) {
  SolverSpec run_spec = spec.optimizer;
  const bool parallel = ctx.options.jobs > 1 || ctx.options.remote.ranks > 1;
  if (parallel) runSingleThreaded(run_spec);
  const ProgressCallback progress = [&](const HistoryEntry&) {
    if (ctx.stop && ctx.stop()) stopped = true;
    return !stopped;
  };
  try {
    return solve(problem, run_spec, progress);
  } catch (const std::exception& e) {
    // The model threw (solve() rethrows after the back-end returned): a result, not a crash of
    // the whole sweep; the case is recorded as SolverError with the message in summary.json.
    SolveResult failed;
    failed.status = SolveStatus::SolverError;
    failed.optimizer = run_spec.name;
    failed.message = e.what();
    return failed;
  }
}

/// The start point simulated into `folder` (summary.json, trajectory.csv); fills row's numbers.
RunRecord simulateInto(const fs::path& folder, const PlanningProblem& problem,
                       const ProblemSpec& spec, SweepRow& row) {
  const Eigen::VectorXd x = problem.startPoint();
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  RunRecord record = recordOrFailure([&] { return recordAt(problem, x); });
  row.objective = eval.ok ? eval.objective : std::numeric_limits<double>::quiet_NaN();
  row.violation = maxViolation(problem, x, eval);
  row.evaluations = 1;
  row.status = eval.ok && record.ok ? "simulated" : "failed";
  if (record.table.rows() > 0) writeTrajectoryCsv(folder, record);
  writeSimulationSummaryJson(folder, makeRunContext("simulate", spec, problem.variableNames()), x,
                             record);
  return record;
}

/// The run folder of a finished solve (summary.json, history.csv, trajectory.csv of result.x);
/// fills row's numbers.
RunRecord recordSolve(const fs::path& folder, const PlanningProblem& problem,
                      const ProblemSpec& spec, const SolveResult& result, SweepRow& row) {
  RunRecord record = recordOrFailure([&] { return recordOfResult(problem, result); });
  row.objective = result.objective;
  row.violation = result.max_violation;
  row.evaluations = result.evaluations;
  row.status = toString(result.status);
  writeSolveRunFolder(folder, spec, problem, result, record, false);  // plots after the row
  return record;
}

CaseOutcome runCase(const SweepCase& c, const ProblemSpec& spec, const CaseContext& ctx) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path folder = ctx.dir / "cases" / c.id;
  std::error_code ec;
  fs::remove_all(folder, ec);  // what a killed run left (e.g. *.tmp) must not survive
  if (ec)
    throw std::runtime_error(fmt::format("cannot clear {}: {}", folder.string(), ec.message()));

  const auto problem = makePlanningProblem(spec);
  SweepRow row;
  row.sweep_case = c;
  row.folder = "cases/" + c.id;
  RunRecord record;
  SolveResult result;
  if (ctx.options.simulate) {
    record = simulateInto(folder, *problem, spec, row);
  } else {
    bool stopped = false;
    result = solveCase(*problem, spec, ctx, stopped);
    if (stopped) return {};  // not finished: nothing of it is recorded
    record = recordSolve(folder, *problem, spec, result, row);
  }
  row.success = isSuccessStatus(row.status);
  CaseOutcome outcome;
  if (ctx.options.case_plots)
    outcome.warnings =
        writePlots(folder, record, ctx.options.simulate ? nullptr : &result).warnings;
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome.row = std::move(row);
  return outcome;
}

// =============================================================================================
// The run: workers take cases in order; finished rows go to sweep.csv under one lock

class SweepRun {
 public:
  SweepRun(const PreparedSweep& p, const SweepOptions& o, const SweepProgressCallback& progress,
           const SweepStopRequest& stop, std::vector<std::optional<SweepRow>> rows)
      : prepared_(p), options_(o), progress_(progress), stop_(stop), rows_(std::move(rows)) {
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      if (!rows_[i])
        pending_.push_back(static_cast<int>(i));
      else
        ++resumed_;
    }
  }

  /// Runs the pending cases on options.jobs threads, or one thread per rank when distributed
  /// (thread r > 0 hands its cases to rank r); rethrows the first fatal error.
  void run() {
    report();
    const bool distributed = options_.remote.ranks > 1;
    const int slots = distributed ? options_.remote.ranks : options_.jobs;
    const bool stopped = runWorkQueue(
        pending_.size(), slots, [this] { return stopRequested(); },
        [this, distributed](int slot, std::size_t t) { work(distributed ? slot : 0, t); });
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = stopped_ || stopped;
  }

  SweepReport result() const {
    SweepReport r;
    r.dir = prepared_.dir.string();
    r.problem_name = prepared_.problem_name;
    r.keys = prepared_.keys;
    r.total = static_cast<int>(rows_.size());
    r.resumed = resumed_;
    r.ran = ran_;
    r.rows = finishedRows();
    for (const SweepRow& row : r.rows) r.failures += row.success ? 0 : 1;
    r.interrupted = stopped_ && !r.complete();
    r.notes = notes_;
    return r;
  }

  void writeCsv() const {
    writeSweepCsv(prepared_.dir, prepared_.keys, finishedRows(), options_.remote.ranks > 1);
  }

 private:
  std::vector<SweepRow> finishedRows() const {
    std::vector<SweepRow> out;
    for (const auto& r : rows_)
      if (r) out.push_back(*r);
    return out;
  }

  bool stopRequested() const { return stop_ && stop_(); }

  /// Case `i` here (rank 0) or on `rank`.
  CaseOutcome runOn(int rank, std::size_t i) {
    if (rank == 0) return runCase(prepared_.cases[i], prepared_.specs[i], CaseContext{options_, prepared_.dir, stop_});
    CaseOutcome outcome;
    outcome.row = options_.remote.run(rank, prepared_.cases[i]);
    return outcome;
  }

  /// Distributed: a case that throws, here or on its rank, is a failed row, not the job's end.
  CaseOutcome failedCase(int rank, std::size_t i, const std::exception& e) {
    SweepRow row;
    row.sweep_case = prepared_.cases[i];
    row.status = "failed";
    row.folder = "cases/" + row.sweep_case.id;
    row.rank = rank;
    CaseOutcome outcome;
    outcome.warnings.push_back(fmt::format("failed on rank {}: {}", rank, e.what()));
    outcome.row = std::move(row);
    return outcome;
  }

  /// The t-th pending case, here (rank 0) or on `rank`; an exception ends the sweep (the queue
  /// rethrows it), except a distributed case's, which is a failed row.
  void work(int rank, std::size_t t) {
    const auto i = static_cast<std::size_t>(pending_[t]);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++running_;
      report();
    }
    CaseOutcome outcome;
    try {
      outcome = runOn(rank, i);
    } catch (const std::exception& e) {
      if (options_.remote.ranks <= 1) {
        std::lock_guard<std::mutex> lock(mutex_);
        --running_;
        throw;
      }
      outcome = failedCase(rank, i, e);
    }
    finish(i, std::move(outcome));
  }

  void finish(std::size_t i, CaseOutcome outcome) {
    std::lock_guard<std::mutex> lock(mutex_);
    --running_;
    for (std::string& w : outcome.warnings) {
      w = fmt::format("case {}: {}", prepared_.cases[i].id, w);
      if (notes_.size() < 20) notes_.push_back(std::move(w));  // one broken gnuplot, not 1000 lines
    }
    if (!outcome.row) {
      stopped_ = true;  // asked to stop mid-solve: not finished, runs again on resume
      report();
      return;
    }
    rows_[i] = std::move(outcome.row);
    ++ran_;
    writeCsv();  // throws to work(): a sweep that cannot record its results stops
    report();
  }

  void report() const {
    if (!progress_) return;
    SweepProgress s;
    s.total = static_cast<int>(rows_.size());
    for (const auto& r : rows_) {
      if (!r) continue;
      ++s.finished;
      s.failures += r->success ? 0 : 1;
    }
    s.resumed = resumed_;
    s.running = running_;
    s.elapsed_s = secondsSince(start_);
    // Throughput of this run (so -j is accounted for): remaining cases at the rate seen so far.
    if (ran_ > 0) s.eta_s = s.elapsed_s / ran_ * (s.total - s.finished);
    progress_(s);
  }

  const PreparedSweep& prepared_;
  const SweepOptions& options_;
  const SweepProgressCallback& progress_;
  const SweepStopRequest& stop_;
  std::vector<std::optional<SweepRow>> rows_;
  std::vector<int> pending_;
  int resumed_ = 0, ran_ = 0, running_ = 0;
  bool stopped_ = false;
  std::vector<std::string> notes_;
  std::mutex mutex_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

struct SweepCaseRunner::Impl {
  PreparedSweep prepared;
  SweepOptions options;
};

SweepCaseRunner::SweepCaseRunner(const std::string& problem_path,
                                 const std::vector<std::string>& base_overrides,
                                 const SweepOptions& options)
    : impl_(std::make_unique<Impl>(Impl{sweep_detail::prepare(problem_path, base_overrides, options), options})) {}

SweepCaseRunner::~SweepCaseRunner() = default;

int SweepCaseRunner::cases() const { return int(impl_->prepared.cases.size()); }

const SweepCase& SweepCaseRunner::sweepCase(int index) const { return impl_->prepared.cases.at(std::size_t(index)); }

std::optional<SweepRow> SweepCaseRunner::run(int index, const std::function<bool()>& stop) const {
  const auto i = std::size_t(index);
  const SweepStopRequest request = stop;
  const CaseContext ctx{impl_->options, impl_->prepared.dir, request};
  return runCase(impl_->prepared.cases.at(i), impl_->prepared.specs.at(i), ctx).row;
}

SweepReport sweep_detail::runCases(const PreparedSweep& p, const SweepOptions& o,
                                   const SweepProgressCallback& progress,
                                   const SweepStopRequest& stop,
                                   std::vector<std::optional<SweepRow>> rows) {
  SweepRun run(p, o, progress, stop, std::move(rows));
  run.writeCsv();  // the table of what is finished exists from the start
  run.run();
  return run.result();
}

}  // namespace flexplan
