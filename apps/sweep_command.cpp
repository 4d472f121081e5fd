#include "apps/sweep_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <stdexcept>

#include "apps/mpi_job.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/io/problem_search.hpp"
#include "planning/studies/sweep.hpp"

namespace flexplan::cli {
namespace {

// ---------------------------------------------------------------------------------------------
// Ctrl-C or SIGTERM: no new case starts, running solves stop at their next iteration and are not
// recorded; a second signal kills the process (a case stuck in one long simulation).

std::atomic<bool> g_sweep_interrupted{false};

extern "C" void onSweepInterrupt(int) {
  g_sweep_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  constexpr char kMessage[] =
      "\nflexplan: interrupted: no new case starts; running cases stop and are not recorded "
      "(Ctrl-C again to kill)\n";
  [[maybe_unused]] const auto written = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
}

class InterruptScope {
 public:
  InterruptScope() {
    g_sweep_interrupted.store(false);
    previous_ = std::signal(SIGINT, onSweepInterrupt);
    previous_term_ = std::signal(SIGTERM, onSweepInterrupt);
  }
  ~InterruptScope() {
    std::signal(SIGINT, previous_ == SIG_ERR ? SIG_DFL : previous_);
    std::signal(SIGTERM, previous_term_ == SIG_ERR ? SIG_DFL : previous_term_);
  }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  void (*previous_)(int) = SIG_DFL;
  void (*previous_term_)(int) = SIG_DFL;
};

// ---------------------------------------------------------------------------------------------
// Progress: on a terminal one line redrawn at every case start and end; elsewhere (a log) a
// plain line at most every 5 s and at the end; nothing with --quiet.

std::string duration(double s) {
  if (!std::isfinite(s)) return "?";
  if (s < 120) return fmt::format("{:.0f} s", s);
  if (s < 7200) return fmt::format("{:.0f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}

class SweepProgressLine {
 public:
  explicit SweepProgressLine(bool enabled)
      : enabled_(enabled), tty_(::isatty(STDERR_FILENO) == 1) {}

  void update(const SweepProgress& p) {
    if (!enabled_) return;
    last_ = p;
    have_ = true;
    const auto now = std::chrono::steady_clock::now();
    if (!tty_ && now - last_print_ < std::chrono::seconds(5) && p.finished < p.total) return;
    last_print_ = now;
    print(p);
  }

  void finish() {
    if (enabled_ && tty_ && have_) fmt::print(stderr, "\n");
  }

 private:
  void print(const SweepProgress& p) const {
    std::string line = fmt::format("sweep {:>5}/{} cases done", p.finished, p.total);
    if (p.resumed > 0) line += fmt::format(" ({} resumed)", p.resumed);
    line += fmt::format("  {} failed  {} running  {}  ETA {}", p.failures, p.running,
                        duration(p.elapsed_s), duration(p.eta_s));
    if (tty_)
      fmt::print(stderr, "\r{}\x1b[K", line);
    else
      fmt::print(stderr, "{}\n", line);
    std::fflush(stderr);
  }

  bool enabled_;
  bool tty_;
  bool have_ = false;
  SweepProgress last_{};
  std::chrono::steady_clock::time_point last_print_{};
};

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "nan"; }

/// The rows as an aligned table on stdout.
void printRows(const SweepReport& r) {
  std::vector<std::size_t> width;
  width.push_back(4);
  for (const std::string& k : r.keys) width.push_back(k.size());
  for (const SweepRow& row : r.rows)
    for (std::size_t j = 0; j < row.sweep_case.values.size(); ++j)
      width[j + 1] = std::max(width[j + 1], row.sweep_case.values[j].size());
  std::string head = fmt::format("{:<{}}", "case", width[0]);
  for (std::size_t j = 0; j < r.keys.size(); ++j)
    head += fmt::format("  {:<{}}", r.keys[j], width[j + 1]);
  fmt::print("{}  {:<15} {:>12} {:>10} {:>11} {:>8}\n", head, "status", "objective", "violation",
             "evaluations", "wall s");
  for (const SweepRow& row : r.rows) {
    std::string line = fmt::format("{:<{}}", row.sweep_case.id, width[0]);
    for (std::size_t j = 0; j < row.sweep_case.values.size(); ++j)
      line += fmt::format("  {:<{}}", row.sweep_case.values[j], width[j + 1]);
    fmt::print("{}  {:<15} {:>12} {:>10} {:>11} {:>8.2f}\n", line, row.status, num(row.objective),
               num(row.violation), row.evaluations, row.wall_s);
  }
}

}  // namespace

CLI::App* addSweepCommand(CLI::App& app, SweepCommandOptions& o) {
  auto* cmd = app.add_subcommand(
      "sweep", "solve (or simulate) a problem over a grid of --set values; resumable");
  cmd->add_option("PROBLEM", o.problem.problem, "problem file, or a name from the problems path")
      ->required();
  cmd->add_option("--set", o.problem.sets,
                  "override a value for every case: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
  cmd->add_option("--grid", o.grids,
                  "a swept key: key=v1,v2,... (YAML values) | key=lo:hi:n (linear, inclusive) | "
                  "key=lo:hi:n:log (geometric); repeatable")
      ->required()
      ->allow_extra_args(false)
      ->type_name("KEY=VALUES");
  cmd->add_flag("--zip", o.zip,
                "zip the --grid axes (same lengths) instead of their Cartesian product");
  cmd->add_option("-j,--jobs", o.jobs,
                  "cases run in parallel (each optimizer then runs single-threaded)")
      ->capture_default_str();
  cmd->add_flag("--simulate", o.simulate, "simulate each case's start point instead of solving");
  cmd->add_option("--optimizer", o.optimizer, "ipopt | ga | nlopt:<ALGORITHM> (as for solve)");
  cmd->add_option("--out", o.out, "sweep folder (default: results/<name>/sweep)");
  cmd->add_flag("--plot", o.plot,
                "sweep.png: objective over one swept key (line) or two (heat map)");
  cmd->add_flag("--case-plots", o.case_plots, "gnuplot figures in every case folder (slow)");
  cmd->add_flag("--fresh", o.fresh,
                "discard the results of an earlier, different sweep in the folder");
  cmd->add_flag("--quiet,-q", o.quiet, "no progress line");
  return cmd;
}

int runSweepCommand(const SweepCommandOptions& o) {
  SweepOptions options;
  for (const std::string& g : o.grids) options.axes.push_back(parseGridArgument(g));
  options.zip = o.zip;
  options.jobs = o.jobs;
  options.simulate = o.simulate;
  options.optimizer = o.optimizer;
  options.out_dir = o.out;
  options.case_plots = o.case_plots;
  options.fresh = o.fresh;
  options.validate();

  std::string path;
  try {
    path = findProblem(o.problem.problem, problemSearchDirs());
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }

  MpiJob job;  // one rank unless started by mpirun / srun
  if (job.size() > 1) {
    options.remote.ranks = job.size();
    if (job.rank() > 0) return job.serveSweep(SweepCaseRunner(path, o.problem.sets, options));
    options.remote = job.sweepRemote();
  }

  SweepReport report;
  {
    InterruptScope interrupts;
    SweepProgressLine line(!o.quiet);
    // runSweep calls the progress callback one call at a time: no lock needed here.
    report = runSweep(
        path, o.problem.sets, options, [&](const SweepProgress& p) { line.update(p); },
        [] { return g_sweep_interrupted.load(); });
    line.finish();
  }
  for (const std::string& note : report.notes) fmt::print(stderr, "flexplan: note: {}\n", note);
  if (o.plot) {
    const PlotReport plots = writeSweepPlot(report, options.axes, options.zip);
    for (const std::string& w : plots.warnings) fmt::print(stderr, "flexplan: warning: {}\n", w);
  }

  printRows(report);
  fmt::print("{}: {} cases, {} finished ({} resumed, {} run now), {} did not succeed\n",
             report.problem_name, report.total, report.rows.size(), report.resumed, report.ran,
             report.failures);
  fmt::print("sweep folder: {}\n", report.dir);
  if (report.interrupted) {
    fmt::print(
        stderr,
        "flexplan: sweep interrupted: {} of {} cases finished and are in sweep.csv; rerun the same "
        "command to resume\n",
        report.rows.size(), report.total);
    return kExitNotSolved;
  }
  return report.failures > 0 ? kExitNotSolved : kExitOk;
}

}  // namespace flexplan::cli
