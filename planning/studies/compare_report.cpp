// Analysis and tables of a comparison: the best known objective, success, evaluations to the
// target, per-optimizer summaries and the performance profile; compare.csv,
// compare_history.csv and compare.md.
#include "planning/studies/compare.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "flexplan/version.hpp"
#include "planning/studies/compare_internal.hpp"

namespace flexplan {
using compare_detail::median;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

// ----------------------------------------------------------------------------------- analysis

bool isFeasibleRun(const CompareRun& run, double max_violation) {
  return std::isfinite(run.result.objective) && run.result.max_violation <= max_violation;
}

double bestKnownObjective(const CompareReport& report) {
  double best = kNaN;
  for (const CompareRun& run : report.runs) {
    if (isFeasibleRun(run, report.max_violation) && !(run.result.objective >= best))
      best = run.result.objective;
  }
  return best;
}

bool withinTolerance(double objective, double best, double tolerance) {
  return objective - best <= tolerance * std::abs(best);  // false when either is NaN
}

bool runSucceeded(const CompareRun& run, const CompareReport& report) {
  return isFeasibleRun(run, report.max_violation) &&
         withinTolerance(run.result.objective, bestKnownObjective(report),
                         report.options.tolerance);
}

namespace {

double targetEvaluations(const CompareRun& run, double best, double tolerance,
                         double max_violation) {
  if (!isFeasibleRun(run, max_violation) || !withinTolerance(run.result.objective, best, tolerance))
    return kInfinity;
  for (const CompareTracePoint& p : run.trace) {
    if (withinTolerance(p.objective, best, tolerance)) return double(p.evaluations);
  }
  return double(run.result.evaluations);
}

}  // namespace

double compare_detail::median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

double evaluationsToTarget(const CompareRun& run, const CompareReport& report) {
  return targetEvaluations(run, bestKnownObjective(report), report.options.tolerance,
                           report.max_violation);
}

std::vector<OptimizerSummary> summarizeComparison(const CompareReport& report) {
  const double best = bestKnownObjective(report);
  std::vector<OptimizerSummary> out;
  for (const std::string& name : report.options.optimizers) {
    OptimizerSummary s;
    s.optimizer = name;
    std::vector<double> objectives, evaluations, times;
    for (const CompareRun& run : report.runs) {
      if (run.optimizer != name) continue;
      ++s.runs;
      evaluations.push_back(double(run.result.evaluations));
      times.push_back(run.result.wall_time_s);
      if (!isFeasibleRun(run, report.max_violation)) continue;
      ++s.feasible_runs;
      objectives.push_back(run.result.objective);
      if (withinTolerance(run.result.objective, best, report.options.tolerance)) ++s.successes;
    }
    s.success_rate = s.runs > 0 ? double(s.successes) / s.runs : 0.0;
    s.median_objective = median(objectives);
    s.best_objective =
        objectives.empty() ? kNaN : *std::min_element(objectives.begin(), objectives.end());
    s.worst_objective =
        objectives.empty() ? kNaN : *std::max_element(objectives.begin(), objectives.end());
    s.median_evaluations = median(evaluations);
    s.median_wall_s = median(times);
    out.push_back(s);
  }
  return out;
}

double PerformanceProfile::fraction(int s, double tau) const {
  if (instances.empty()) return 0.0;
  const auto row = ratio.row(s);
  return double((row.array() <= tau).count()) / double(instances.size());
}

PerformanceProfile performanceProfile(const CompareReport& report) {
  PerformanceProfile p;
  p.optimizers = report.options.optimizers;
  const int S = int(p.optimizers.size());
  std::map<int, std::map<std::string, const CompareRun*>> by_run;
  for (const CompareRun& run : report.runs) by_run[run.run][run.optimizer] = &run;
  for (const auto& [r, runs] : by_run) {
    if (int(runs.size()) == S) p.instances.push_back(r);
  }
  const double best = bestKnownObjective(report);
  const int K = int(p.instances.size());
  p.cost.resize(S, K);
  p.ratio.resize(S, K);
  for (int k = 0; k < K; ++k) {
    for (int s = 0; s < S; ++s) {
      const CompareRun& run = *by_run[p.instances[std::size_t(k)]][p.optimizers[std::size_t(s)]];
      p.cost(s, k) = targetEvaluations(run, best, report.options.tolerance, report.max_violation);
    }
    const double least = S > 0 ? p.cost.col(k).minCoeff() : kInfinity;
    for (int s = 0; s < S; ++s)
      p.ratio(s, k) = std::isfinite(least) ? p.cost(s, k) / least : kInfinity;
  }
  return p;
}

// ------------------------------------------------------------------------------------ tables

namespace {

std::string num(double v) { return fmt::format("{:.10g}", v); }

/// For people: %g, and "—" for a value that is not there.
std::string shown(double v, const char* format = "{:.6g}") {
  if (std::isnan(v)) return "—";
  if (std::isinf(v)) return v > 0 ? "∞" : "-∞";
  return fmt::format(fmt::runtime(format), v);
}

std::string csvQuoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

std::string mdCell(std::string s) {
  for (std::size_t at = 0; (at = s.find('|', at)) != std::string::npos; at += 2)
    s.replace(at, 1, "\\|");
  return s;
}

const char* startKind(const CompareRun& run) {
  if (run.stochastic) return "seeded";
  return run.perturbed_start ? "perturbed" : "problem";
}

/// The names of the runs' table metrics, in first-seen order.
std::vector<std::string> metricNames(const CompareReport& report) {
  std::vector<std::string> names;
  for (const CompareRun& run : report.runs) {
    for (const auto& [name, value] : run.metrics) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  }
  return names;
}

/// The run's value of metric `name`, NaN when it has none.
double runMetric(const CompareRun& run, const std::string& name) {
  for (const auto& [n, value] : run.metrics) {
    if (n == name) return value;
  }
  return std::nan("");
}

}  // namespace

std::string compareCsvText(const CompareReport& report) {
  const double best = bestKnownObjective(report);
  const double tol = report.options.tolerance;
  fmt::memory_buffer out;
  fmt::format_to(
      std::back_inserter(out),
      "optimizer,run,seed,kind,start,status,success,feasible,objective,violation,kkt_residual,evaluations,"
      "gradient_evaluations,iterations,wall_s,evaluations_to_target,message");
  const std::vector<std::string> metrics = metricNames(report);
  for (const std::string& name : metrics) fmt::format_to(std::back_inserter(out), ",{}", name);
  const bool ranks = report.ranks > 1;
  if (ranks) fmt::format_to(std::back_inserter(out), ",rank");
  out.push_back('\n');
  for (const CompareRun& run : report.runs) {
    const SolveResult& r = run.result;
    const bool feasible = isFeasibleRun(run, report.max_violation);
    fmt::format_to(
        std::back_inserter(out), "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", run.optimizer,
        run.run, run.seed, run.stochastic ? "stochastic" : "local", startKind(run),
        toString(r.status), feasible && withinTolerance(r.objective, best, tol) ? "true" : "false",
        feasible ? "true" : "false", num(r.objective), num(r.max_violation),
        r.kkt_residual ? num(*r.kkt_residual) : std::string(), r.evaluations, r.gradient_evaluations, r.iterations, num(r.wall_time_s),
        num(targetEvaluations(run, best, tol, report.max_violation)), csvQuoted(r.message));
    out.resize(out.size() - 1);  // the metrics go before the row's newline
    for (const std::string& name : metrics) fmt::format_to(std::back_inserter(out), ",{}", num(runMetric(run, name)));
    if (ranks) fmt::format_to(std::back_inserter(out), ",{}", run.rank);
    out.push_back('\n');
  }
  return fmt::to_string(out);
}

std::string compareHistoryCsvText(const CompareReport& report) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out),
                 "optimizer,run,event,evaluations,elapsed_s,best_objective\n");
  for (const CompareRun& run : report.runs) {
    for (const CompareTracePoint& p : run.trace)
      fmt::format_to(std::back_inserter(out), "{},{},improvement,{},{},{}\n", run.optimizer,
                     run.run, p.evaluations, num(p.elapsed_s), num(p.objective));
    fmt::format_to(std::back_inserter(out), "{},{},end,{},{},{}\n", run.optimizer, run.run,
                   run.evaluations, num(run.elapsed_s),
                   num(run.trace.empty() ? kNaN : run.trace.back().objective));
  }
  return fmt::to_string(out);
}

namespace {

std::string sizesText(const CompareReport& report) {
  const auto& names = report.options.optimizers;
  bool same = true;
  for (std::size_t i = 1; i < names.size(); ++i) {
    same = same && report.num_variables[i] == report.num_variables[0] &&
           report.num_constraints[i] == report.num_constraints[0];
  }
  if (names.empty()) return "";
  if (same)
    return fmt::format("{} variables, {} constraints", report.num_variables[0],
                       report.num_constraints[0]);
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i)
    s += fmt::format("{}{}: {} variables, {} constraints", i ? "; " : "", names[i],
                     report.num_variables[i], report.num_constraints[i]);
  return s;
}

std::string headerText(const CompareReport& report) {
  const CompareOptions& o = report.options;
  const unsigned long base = o.seed.value_or(1);
  std::string optimizers;
  for (const std::string& name : o.optimizers)
    optimizers += (optimizers.empty() ? "" : ", ") + name;
  const double best = bestKnownObjective(report);
  std::string best_by;
  for (const CompareRun& run : report.runs) {
    if (isFeasibleRun(run, report.max_violation) && run.result.objective == best) {
      best_by = fmt::format(" ({} run {})", run.optimizer, run.run);
      break;
    }
  }
  std::string s = fmt::format("# flexplan compare: {}\n\n", report.problem_name);
  s += fmt::format("- problem: `{}` from `{}`, hash `{}`; {}; flexplan {}\n", report.problem_name,
                   report.problem_source, report.problem_hash, sizesText(report), kVersion);
  s += fmt::format("- optimizers: {}; {} run(s) each; budget: {}\n", optimizers, o.runs,
                   o.budget.kind == CompareBudget::Kind::None
                       ? std::string("none (each optimizer's own limits)")
                       : o.budget.text() + " per run (the optimizers' own limits lifted)");
  s += fmt::format(
      "- starts: local solvers run 0 from the problem's start point, run r > 0 from one shared "
      "start perturbed by up to ±{:g} % of each variable's range (seed {} + r); stochastic "
      "solvers from seed {} + r\n",
      100 * o.perturbation, base, base);
  s += fmt::format(
      "- feasible: violation <= {:g}; success: feasible and within {:g} % of the best known "
      "objective {}{}; evaluation threads per optimizer: {}\n",
      report.max_violation, 100 * o.tolerance, shown(best, "{:.8g}"), best_by,
      o.threads > 0 ? std::to_string(o.threads) : std::string("each optimizer's own"));
  s += "- evaluations are model evaluations (finite-difference points included) and do not depend "
       "on the "
       "machine; times are wall-clock seconds on the machine that ran the comparison\n";
  if (report.ranks > 1)
    s += fmt::format("- distributed over {} MPI ranks (column `rank`: where each run ran)\n",
                     report.ranks);
  if (report.interrupted) s += "- **interrupted**: only the runs that finished are included\n";
  return s;
}

}  // namespace

std::string compareMarkdown(const CompareReport& report) {
  std::string s = headerText(report);
  s += "\n## Summary\n\n| optimizer | runs | feasible | success rate | median objective | best "
       "objective | "
       "worst objective | median evaluations | median time [s] "
       "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const OptimizerSummary& o : summarizeComparison(report)) {
    s += fmt::format("| {} | {} | {} | {:.0f} % | {} | {} | {} | {} | {} |\n", mdCell(o.optimizer),
                     o.runs, o.feasible_runs, 100 * o.success_rate, shown(o.median_objective),
                     shown(o.best_objective), shown(o.worst_objective),
                     shown(o.median_evaluations, "{:.0f}"), shown(o.median_wall_s, "{:.3g}"));
  }
  const double best = bestKnownObjective(report);
  const std::vector<std::string> metrics = metricNames(report);
  std::string metric_head, metric_rule;
  for (const std::string& m : metrics) {
    metric_head.append(" ").append(mdCell(m)).append(" |");
    metric_rule += "---|";
  }
  if (report.ranks > 1) {
    metric_head += " rank |";
    metric_rule += "---|";
  }
  for (const std::string& name : report.options.optimizers) {
    s += fmt::format(
        "\n## {}\n\n| run | seed | start | status | objective | violation | evaluations | "
        "evaluations to target | iterations | time [s] | success |{}\n"
        "|---|---|---|---|---|---|---|---|---|---|---|{}\n",
        mdCell(name), metric_head, metric_rule);
    for (const CompareRun& run : report.runs) {
      if (run.optimizer != name) continue;
      const SolveResult& r = run.result;
      const bool success = isFeasibleRun(run, report.max_violation) &&
                           withinTolerance(r.objective, best, report.options.tolerance);
      s += fmt::format(
          "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", run.run, run.seed,
          startKind(run), toString(r.status), shown(r.objective, "{:.8g}"),
          shown(r.max_violation, "{:.3g}"), r.evaluations,
          shown(targetEvaluations(run, best, report.options.tolerance, report.max_violation),
                "{:.0f}"),
          r.iterations, shown(r.wall_time_s, "{:.3g}"), success ? "yes" : "no");
      s.pop_back();  // the metrics go before the row's newline
      for (const std::string& m : metrics) s.append(" ").append(shown(runMetric(run, m), "{:.4g}")).append(" |");
      if (report.ranks > 1) s += fmt::format(" {} |", run.rank);
      s += "\n";
    }
  }
  return s;
}

}  // namespace flexplan
