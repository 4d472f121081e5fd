// The public entry points of flexplan compare: its options (budget, optimizer options),
// compareOptimizers (the runs, round by round) and writeCompareOutputs. The runs themselves are
// in compare_runs.cpp, the analysis and tables in compare_report.cpp, the figures in
// compare_plot.cpp.
#include "planning/studies/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "planning/output/gnuplot.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/studies/compare_internal.hpp"
#include "planning/studies/work_queue.hpp"

namespace flexplan {
namespace fs = std::filesystem;
using compare_detail::Contender;

namespace {

std::string trimmed(std::string s) {
  const auto first = s.find_first_not_of(" \t\n");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\n") - first + 1);
}

/// The whole of `text` as a number, else empty.
std::optional<double> parseReal(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

std::optional<long> parseInteger(const std::string& text) {
  long v = 0;
  const char* first = text.data();
  if (!text.empty() && text.front() == '+') ++first;
  const auto [end, ec] = std::from_chars(first, text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || first == text.data() + text.size())
    return std::nullopt;
  return v;
}

}  // namespace

// ------------------------------------------------------------------------------------ budget

CompareBudget CompareBudget::parse(const std::string& text) {
  const std::string expected =
      "expected evaluations=N (an integer >= 1) or seconds=S (a number > 0)";
  const std::string t = trimmed(text);
  if (t.empty() || t == "none") return {};
  const auto eq = t.find('=');
  const std::string key = trimmed(t.substr(0, eq)),
                    value = eq == std::string::npos ? "" : trimmed(t.substr(eq + 1));
  CompareBudget b;
  if (key == "evaluations") {
    const std::optional<long> n = parseInteger(value);
    if (eq == std::string::npos || !n || *n < 1)
      throw std::invalid_argument(fmt::format("budget: {}, got '{}'", expected, text));
    b.kind = Kind::Evaluations;
    b.value = double(*n);
  } else if (key == "seconds") {
    const std::optional<double> s = parseReal(value);
    if (eq == std::string::npos || !s || !(*s > 0) || !std::isfinite(*s))
      throw std::invalid_argument(fmt::format("budget: {}, got '{}'", expected, text));
    b.kind = Kind::Seconds;
    b.value = *s;
  } else {
    throw std::invalid_argument(fmt::format("budget: {}, got '{}'", expected, text));
  }
  return b;
}

std::string CompareBudget::text() const {
  switch (kind) {
    case Kind::Evaluations:
      return fmt::format("evaluations={}", long(value));
    case Kind::Seconds:
      return fmt::format("seconds={:g}", value);
    case Kind::None:
      break;
  }
  return "none";
}

void CompareBudget::validate() const {
  if (kind == Kind::Evaluations && !(value >= 1 && std::floor(value) == value && value < 9e18))
    throw std::invalid_argument(
        fmt::format("budget: evaluations must be an integer >= 1, got {}", value));
  if (kind == Kind::Seconds && !(value > 0 && std::isfinite(value)))
    throw std::invalid_argument(
        fmt::format("budget: seconds must be a finite number > 0, got {}", value));
}

bool CompareBudget::exhausted(long evaluations, double elapsed_s) const {
  if (kind == Kind::Evaluations) return double(evaluations) >= value;
  if (kind == Kind::Seconds) return elapsed_s >= value;
  return false;
}

// ----------------------------------------------------------------------------------- options

bool isStochasticOptimizer(const std::string& name) { return solverAbilities(name).stochastic; }

void CompareOptions::validate() const {
  if (optimizers.empty())
    throw std::invalid_argument("compare: expected at least one optimizer, got none");
  std::set<std::string> seen;
  for (const std::string& name : optimizers) {
    if (!seen.insert(name).second)
      throw std::invalid_argument(fmt::format("compare: optimizer '{}' is listed twice", name));
    SolverSpec spec;
    spec.name = name;
    validateSolverSpec(spec);  // an unknown name throws, listing the valid ones
  }
  for (const auto& [name, map] : optimizer_options) {
    if (!seen.count(name))
      throw std::invalid_argument(
          fmt::format("compare: options given for '{}', which is not among the optimizers", name));
  }
  if (runs < 1)
    throw std::invalid_argument(fmt::format("compare: runs must be >= 1, got {}", runs));
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw std::invalid_argument(
        fmt::format("compare: tolerance must be a finite number >= 0, got {}", tolerance));
  if (!(perturbation > 0 && perturbation <= 1))
    throw std::invalid_argument(
        fmt::format("compare: perturbation must be in (0, 1], got {}", perturbation));
  if (threads < 0 || threads > 1024)
    throw std::invalid_argument(fmt::format(
        "compare: threads must be in [0, 1024] (0: each optimizer's own), got {}", threads));
  budget.validate();
}

void addOptimizerOption(CompareOptions& options, const std::string& text) {
  const auto eq = text.find('=');
  const auto colon = eq == std::string::npos ? std::string::npos : text.rfind(':', eq);
  if (eq == std::string::npos || colon == std::string::npos || colon == 0 || colon + 1 == eq)
    throw std::invalid_argument(fmt::format(
        "optimizer option: expected OPTIMIZER:KEY=VALUE (e.g. ga:population=24), got '{}'", text));
  const std::string name = text.substr(0, colon), key = text.substr(colon + 1, eq - colon - 1);
  const std::string value = text.substr(eq + 1);
  OptionValue v = value;
  if (value == "true" || value == "false")
    v = value == "true";
  else if (const auto l = parseInteger(value))
    v = *l;
  else if (const auto d = parseReal(value))
    v = *d;
  options.optimizer_options[name][key] = v;
}

// ------------------------------------------------------------------------------ the comparison

namespace {

/// Task t's runs in task order: the serial loop, stopped (and the stopped run dropped: it would
/// distort the statistics) when the progress callback says so.
void runSerially(const CompareRunner& runner, const CompareCallbacks& callbacks,
                 CompareReport& report) {
  for (int t = 0; t < runner.tasks(); ++t) {
    bool stopped = false;
    CompareRun run = runner.run(t, callbacks, &stopped);
    if (stopped) {
      report.interrupted = true;
      return;
    }
    if (callbacks.run_finished) callbacks.run_finished(run);
    report.runs.push_back(std::move(run));
    if (callbacks.report_updated) callbacks.report_updated(report);
  }
}

std::vector<CompareRun> finishedRuns(const std::vector<std::optional<CompareRun>>& done) {
  std::vector<CompareRun> runs;
  for (const auto& run : done)
    if (run) runs.push_back(*run);
  return runs;
}

/// The tasks over the ranks (see "Distributed runs"): slot 0 runs here, slot r on rank r.
void runDistributed(const CompareRunner& runner, const CompareOptions& options,
                    const CompareCallbacks& callbacks, CompareReport& report) {
  std::mutex mutex;  // the callbacks and `done`
  std::atomic<bool> stopped{false};
  std::vector<std::optional<CompareRun>> done(std::size_t(runner.tasks()));
  CompareCallbacks here;
  here.progress = [&](const std::string& name, int run, const HistoryEntry& e) {
    const std::lock_guard<std::mutex> lock(mutex);
    const bool go_on = !callbacks.progress || callbacks.progress(name, run, e);
    if (!go_on) stopped = true;
    return go_on;
  };
  const auto& impl = runner.prepared();
  const auto task = [&](int slot, std::size_t t) {
    CompareRun run;
    if (slot == 0) {
      bool cut = false;
      run = runner.run(int(t), here, &cut);
      if (cut) return;
    } else {
      try {
        run = options.remote.run(slot, int(t));
      } catch (const std::invalid_argument&) {
        throw;  // the optimizer rejects the problem: bad input, as in a serial comparison
      } catch (const std::exception& e) {
        run = compare_detail::taskRun(impl.list[impl.tasks[t].contender], impl.tasks[t]);
        run.result.status = SolveStatus::SolverError;
        run.result.optimizer = run.optimizer;
        run.result.message = fmt::format("failed on rank {}: {}", slot, e.what());
      }
      run.rank = slot;
    }
    const std::lock_guard<std::mutex> lock(mutex);
    if (callbacks.run_finished) callbacks.run_finished(run);
    done[t] = std::move(run);
    if (callbacks.report_updated) {
      report.runs = finishedRuns(done);
      callbacks.report_updated(report);
    }
  };
  const bool untaken = runWorkQueue(
      done.size(), options.remote.ranks, [&] { return stopped.load(); }, task);
  report.runs = finishedRuns(done);
  report.interrupted = stopped || untaken;
}

}  // namespace

CompareReport compareOptimizers(const ProblemSpec& spec, const CompareOptions& options,
                                const CompareCallbacks& callbacks) {
  const CompareRunner runner(spec, options);  // validates the options
  CompareReport report;
  report.problem_name = spec.name;
  report.problem_source = spec.source;
  report.problem_hash = problemHash(spec);
  report.options = options;
  report.options.remote = {};
  report.options.seed = runner.prepared().base_seed;
  report.max_violation = spec.optimizer.max_violation;
  report.ranks = std::max(1, options.remote.ranks);
  for (const Contender& c : runner.prepared().list) {
    report.num_variables.push_back(c.problem->numVariables());
    report.num_constraints.push_back(c.problem->numConstraints());
  }
  if (report.ranks > 1)
    runDistributed(runner, options, callbacks, report);
  else
    runSerially(runner, callbacks, report);
  return report;
}

// ------------------------------------------------------------------------------------ outputs

void writeCompareTables(const fs::path& dir, const CompareReport& report) {
  writeFileAtomic(dir, "compare.csv", compareCsvText(report));
  writeFileAtomic(dir, "compare_history.csv", compareHistoryCsvText(report));
  writeFileAtomic(dir, "compare.md", compareMarkdown(report));
}

PlotReport writeCompareOutputs(const fs::path& dir, const CompareReport& report) {
  writeCompareTables(dir, report);
  try {
    return drawGnuplotFigures(
        dir,
        {"compare.gp",
         "# flexplan compare plots; `gnuplot compare.gp` in this folder redraws them all,\n"
         "# `gnuplot -e \"figure='compare_profile'\" compare.gp` one of them (as <name>.png.tmp).\n",
         ""},
        compare_detail::compareFigures(dir, report));
  } catch (const std::exception& e) {
    PlotReport failed;
    failed.warnings.push_back(fmt::format("plots: {}", e.what()));
    return failed;
  }
}

}  // namespace flexplan
