#include "apps/compare_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <stdexcept>

#include "apps/cli_checks.hpp"
#include "apps/mpi_job.hpp"
#include "apps/output_location.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/io/problem_search.hpp"
#include "planning/studies/compare.hpp"
#include "apps/progress.hpp"
#include "apps/signals.hpp"

namespace flexplan::cli {
namespace {

/// The command line as library options; malformed --budget / --option values are bad input.
CompareOptions compareOptions(const CompareCommandOptions& o) {
  CompareOptions c;
  for (const std::string& name : o.optimizers) {
    // addNameList refuses empty entries; a blank one (' ') is refused here.
    if (name.find_first_not_of(" \t") == std::string::npos)
      throw UsageError("--optimizers: expected a name in every entry, got \"" + name + "\"");
  }
  c.optimizers = o.optimizers;
  c.runs = o.runs;
  c.tolerance = o.tolerance;
  c.seed = o.seed;
  c.perturbation = o.perturbation;
  c.threads = o.threads;
  try {
    c.budget = CompareBudget::parse(o.budget);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--") + e.what());
  }
  for (const std::string& text : o.options) {
    try {
      addOptimizerOption(c, text);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--option: ") + e.what());
    }
  }
  c.validate();
  return c;
}

void printRun(const CompareRun& run, int runs) {
  const SolveResult& r = run.result;
  fmt::print(
      "{:<20} run {}/{}  {:<16} objective {:<12.6g} violation {:<9.3g} evaluations {:>7}  {:>7.2f} "
      "s{}\n",
      run.optimizer, run.run + 1, runs, toString(r.status), r.objective, r.max_violation,
      r.evaluations, r.wall_time_s, run.rank > 0 ? fmt::format("  (rank {})", run.rank) : "");
}

}  // namespace

CLI::App* addCompareCommand(CLI::App& app, CompareCommandOptions& o) {
  auto* cmd = app.add_subcommand("compare",
                                 "run several optimizers on one problem on equal terms "
                                 "(same starts, tolerance and budget); write tables and plots");
  cmd->add_option("PROBLEM", o.problem.problem, "problem file, or a name from the problems path")
      ->required();
  cmd->add_option("--set", o.problem.sets,
                  "override a value of the problem file: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
  addNameList(cmd, "--optimizers", o.optimizers,
              "optimizers to compare, e.g. ipopt,nlopt:LD_SLSQP,nlopt:LN_COBYLA,ga")
      ->required();
  cmd->add_option("--runs", o.runs,
                  "runs per optimizer: seeds (GA, NLopt G*) or perturbed starts (local solvers)")
      ->check(positiveNumber())
      ->capture_default_str();
  cmd->add_option("--budget", o.budget,
                  "per run: evaluations=N (model evaluations) or seconds=S; lifts the optimizers' "
                  "own limits "
                  "(default: none, each optimizer's own options)")
      ->type_name("KIND=VALUE");
  cmd->add_option("--tolerance", o.tolerance,
                  "success: feasible and within this relative distance of the best known objective")
      ->check(nonNegativeNumber())
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "base seed: run r uses base + r (default: optimizer.seed)")
      ->check(nonNegativeNumber());
  cmd->add_option("--perturbation", o.perturbation,
                  "perturbed starts: half-width as a fraction of each variable's range")
      ->check(CLI::Range(1e-12, 1.0))
      ->capture_default_str();
  cmd->add_option("--threads", o.threads,
                  "evaluation threads of every optimizer (0: each optimizer's own)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option(
         "--option", o.options,
         "an option of one optimizer, OPTIMIZER:KEY=VALUE, e.g. ga:population=24 (repeatable)")
      ->allow_extra_args(false)
      ->type_name("OPT:KEY=VALUE");
  cmd->add_option("--out", o.out, "output folder (default: results/<name>/compare)");
  cmd->add_flag("--quiet,-q", o.quiet, "no progress line and no line per run");
  return cmd;
}

int runCompare(const CompareCommandOptions& options) {
  std::string path;
  try {
    path = findProblem(options.problem.problem, problemSearchDirs());
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());  // a problem that is not there is bad input
  }
  const ProblemSpec spec = loadProblemFile(path, options.problem.sets);
  CompareOptions compare = compareOptions(options);
  MpiJob job;  // one rank unless started by mpirun / srun
  if (job.size() > 1) {
    if (job.rank() > 0) return job.serveCompare(CompareRunner(spec, compare));
    compare.remote = job.compareRemote();
  }
  // Created and locked before the runs: their results must have somewhere to go.
  const OutputFolder folder = prepareOutputFolder(
      options.out.empty() ? std::filesystem::path("results") / spec.name / "compare" : std::filesystem::path(options.out),
      options.out.empty() ? "output folder (from the problem's name)" : "--out");

  CompareReport report;
  {
    ProgressReporter progress(!options.quiet);
    CompareCallbacks callbacks;
    callbacks.progress = [&](const std::string&, int, const HistoryEntry& e) {
      return progress.update(e);
    };
    callbacks.run_finished = [&](const CompareRun& run) {
      progress.finish();
      if (!options.quiet) printRun(run, compare.runs);
      if (run.rank > 0 && run.result.status == SolveStatus::SolverError)  // even with --quiet
        fmt::print(stderr, "flexplan: {} run {}: {}\n", run.optimizer, run.run + 1,
                   run.result.message);
    };
    // The tables of what finished, as it finishes: a killed job (or a rank that dies, which
    // ends an OpenMPI job) leaves the finished runs behind.
    callbacks.report_updated = [&](const CompareReport& so_far) {
      writeCompareTables(folder.path(), so_far);
    };
    report = compareOptimizers(spec, compare, callbacks);
  }

  const FinalWriteGuard writing;  // a repeated signal now must not cut the write short
  const std::filesystem::path& dir = folder.path();
  const PlotReport plots = writeCompareOutputs(dir, report);
  for (const std::string& w : plots.warnings) fmt::print(stderr, "flexplan: warning: {}\n", w);

  fmt::print("\n{}\n", compareMarkdown(report));
  if (report.interrupted)
    fmt::print("note: interrupted by a signal; {} finished run(s) written\n", report.runs.size());
  fmt::print("outputs: {}\n", dir.string());
  bool any = false;
  for (const CompareRun& run : report.runs)
    any = any || isSuccess(run.result.status) || isFeasibleRun(run, report.max_violation);
  return any ? kExitOk : kExitNotSolved;
}

}  // namespace flexplan::cli
