#include "planning/studies/compare.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "planning/io/gnuplot.hpp"
#include "planning/robots/planning_problem.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/io/problem_file.hpp"
#include "flexplan/version.hpp"

namespace flexplan {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
    spec.validate();  // an unknown name throws, listing the valid ones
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

// ------------------------------------------------------------------------------ TracedProblem

TracedProblem::TracedProblem(const NlpProblem& inner, Eigen::VectorXd start, double max_violation)
    : inner_(inner),
      start_(std::move(start)),
      bounds_(ProblemBounds::of(inner)),
      max_violation_(max_violation),
      clock_start_(std::chrono::steady_clock::now()) {
  if (start_.size() != inner_.numVariables())
    throw std::invalid_argument(
        fmt::format("TracedProblem '{}': start point has {} values, expected {}", inner_.name(),
                    start_.size(), inner_.numVariables()));
  trace_.reserve(64);
}

void TracedProblem::evaluate(const Eigen::VectorXd& x, bool want_gradients,
                             NlpEvaluation& out) const {
  inner_.evaluate(x, want_gradients, out);
  const double violation = bounds_.violation(x, out);
  const bool usable = out.ok && std::isfinite(out.objective) && violation <= max_violation_;
  const std::lock_guard<std::mutex> lock(mutex_);
  ++evaluations_;
  if (usable && (trace_.empty() || out.objective < trace_.back().objective))
    trace_.push_back({evaluations_, secondsSince(clock_start_), out.objective});
}

long TracedProblem::evaluations() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return evaluations_;
}

double TracedProblem::elapsedSeconds() const { return secondsSince(clock_start_); }

std::vector<CompareTracePoint> TracedProblem::trace() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return trace_;
}

// ------------------------------------------------------------------------------ the comparison

namespace {

/// One optimizer of the comparison with its own problem.
struct Contender {
  std::string name;
  SolverSpec spec;  ///< seed set per run
  std::unique_ptr<PlanningProblem> problem;
  bool stochastic = false;
};

SolverSpec contenderSpec(const ProblemSpec& spec, const std::string& name,
                         const CompareOptions& o) {
  SolverSpec s;
  s.name = name;
  s.max_violation = spec.optimizer.max_violation;
  if (name == spec.optimizer.name) s.options = spec.optimizer.options;
  if (o.threads > 0) setSolverThreads(s, long(o.threads));
  if (const auto it = o.optimizer_options.find(name); it != o.optimizer_options.end())
    for (const auto& [key, value] : it->second) s.options[key] = value;
  if (o.budget.kind != CompareBudget::Kind::None) liftSolverLimits(s);
  s.validate();
  return s;
}

std::vector<Contender> contenders(const ProblemSpec& spec, const CompareOptions& o) {
  std::vector<Contender> list;
  for (const std::string& name : o.optimizers) {
    Contender c;
    c.name = name;
    c.spec = contenderSpec(spec, name, o);
    ProblemSpec copy = spec;
    copy.optimizer = c.spec;
    c.problem = makePlanningProblem(copy);
    c.problem->startPoint();  // an unknown initial_guess name is bad input before any work
    c.stochastic = isStochasticOptimizer(name);
    list.push_back(std::move(c));
  }
  return list;
}

/// [0, 1) from the top 53 bits, as the GA does: the same numbers on every platform.
double unitDraw(std::mt19937_64& engine) { return double(engine() >> 11) * 0x1.0p-53; }

/// The variables a perturbed start sets: those of the problem posed for the GA (the plain
/// parameterization, without the extras a form for gradient solvers may add, e.g. an epigraph
/// bound) that every compared problem has.
std::set<std::string> sharedVariables(const ProblemSpec& spec, const std::vector<Contender>& list) {
  ProblemSpec plain = spec;
  plain.optimizer.name = "ga";
  plain.optimizer.options.clear();
  const std::vector<std::string> names = makePlanningProblem(plain)->variableNames();
  std::set<std::string> shared(names.begin(), names.end());
  for (const Contender& c : list) {
    const std::vector<std::string> own = c.problem->variableNames();
    const std::set<std::string> mine(own.begin(), own.end());
    std::erase_if(shared, [&](const std::string& name) { return !mine.count(name); });
  }
  return shared;
}

/// Run r's start values of the shared variables, drawn on `reference` (see the header).
std::map<std::string, double> drawStart(const PlanningProblem& reference,
                                        const std::set<std::string>& shared, double perturbation,
                                        unsigned long seed) {
  std::mt19937_64 engine(seed);
  const auto& vars = reference.variables();
  const Eigen::VectorXd x0 = reference.startPoint();
  std::map<std::string, double> start;
  for (std::size_t i = 0; i < vars.size(); ++i) {
    const double lo = vars[i].lower, hi = vars[i].upper, xi = x0[Eigen::Index(i)];
    const double range = hi - lo;
    const double h = perturbation * (std::isfinite(range) ? range : std::max(1.0, std::abs(xi)));
    const double a = std::max(lo, xi - h), b = std::min(hi, xi + h);
    const double u = unitDraw(engine);  // drawn for every variable: the stream never shifts
    if (shared.count(vars[i].name))
      start[vars[i].name] = b > a ? a + u * (b - a) : std::clamp(xi, lo, hi);
  }
  return start;
}

Eigen::VectorXd startFor(const PlanningProblem& problem,
                         const std::map<std::string, double>& shared) {
  Eigen::VectorXd x = problem.startPoint();
  const auto& vars = problem.variables();
  for (std::size_t i = 0; i < vars.size(); ++i) {
    if (const auto it = shared.find(vars[i].name); it != shared.end())
      x[Eigen::Index(i)] = std::clamp(it->second, vars[i].lower, vars[i].upper);
  }
  return x;
}

struct RunContextLocal {
  const CompareOptions& options;
  const CompareCallbacks& callbacks;
  double max_violation;
  bool stopped = false;
};

CompareRun runOnce(const Contender& c, int r, unsigned long seed, Eigen::VectorXd start,
                   bool perturbed, RunContextLocal& ctx) {
  CompareRun run;
  run.optimizer = c.name;
  run.run = r;
  run.seed = seed;
  run.stochastic = c.stochastic;
  run.perturbed_start = perturbed;
  run.variable_names = c.problem->variableNames();
  run.start = start;

  TracedProblem traced(*c.problem, std::move(start), ctx.max_violation);
  SolverSpec spec = c.spec;
  spec.seed = seed;
  const ProgressCallback progress = [&](const HistoryEntry& e) {
    if (ctx.callbacks.progress && !ctx.callbacks.progress(c.name, r, e)) {
      ctx.stopped = true;
      return false;
    }
    return !ctx.options.budget.exhausted(traced.evaluations(), traced.elapsedSeconds());
  };
  try {
    run.result = solve(traced, spec, progress);
  } catch (const std::exception& e) {
    // A model that throws is this run's failure; the finished runs stay usable.
    run.result = SolveResult{};
    run.result.status = SolveStatus::SolverError;
    run.result.optimizer = c.name;
    run.result.message = std::string("exception: ") + e.what();
    run.result.evaluations = traced.evaluations();
    run.result.wall_time_s = traced.elapsedSeconds();
  }
  if (run.result.status == SolveStatus::InvalidProblem)
    throw std::invalid_argument(fmt::format("optimizer {}: {}", c.name, run.result.message));
  run.trace = traced.trace();
  run.evaluations = traced.evaluations();
  run.elapsed_s = traced.elapsedSeconds();
  return run;
}

}  // namespace

CompareReport compareOptimizers(const ProblemSpec& spec, const CompareOptions& options,
                                const CompareCallbacks& callbacks) {
  options.validate();
  CompareReport report;
  report.problem_name = spec.name;
  report.problem_source = spec.source;
  report.problem_hash = problemHash(spec);
  report.options = options;
  report.options.seed = options.seed.value_or(spec.optimizer.seed);
  report.max_violation = spec.optimizer.max_violation;

  const std::vector<Contender> list = contenders(spec, options);
  const Contender* reference =
      nullptr;  // the first local optimizer: perturbed starts are drawn on it
  for (const Contender& c : list) {
    report.num_variables.push_back(c.problem->numVariables());
    report.num_constraints.push_back(c.problem->numConstraints());
    if (!reference && !c.stochastic) reference = &c;
  }
  const std::set<std::string> shared_names =
      reference ? sharedVariables(spec, list) : std::set<std::string>{};

  RunContextLocal ctx{options, callbacks, report.max_violation};
  const unsigned long base = *report.options.seed;
  for (int r = 0; r < options.runs && !ctx.stopped; ++r) {
    const unsigned long seed = base + static_cast<unsigned long>(r);
    std::map<std::string, double> shared;
    if (r > 0 && reference)
      shared = drawStart(*reference->problem, shared_names, options.perturbation, seed);
    for (const Contender& c : list) {
      const bool perturbed = r > 0 && !c.stochastic;
      Eigen::VectorXd start = perturbed ? startFor(*c.problem, shared) : c.problem->startPoint();
      CompareRun run = runOnce(c, r, seed, std::move(start), perturbed, ctx);
      if (ctx.stopped) break;  // an interrupted run is dropped: it would distort the statistics
      if (callbacks.run_finished) callbacks.run_finished(run);
      report.runs.push_back(std::move(run));
    }
  }
  report.interrupted = ctx.stopped;
  return report;
}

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

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

}  // namespace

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

}  // namespace

std::string compareCsvText(const CompareReport& report) {
  const double best = bestKnownObjective(report);
  const double tol = report.options.tolerance;
  fmt::memory_buffer out;
  fmt::format_to(
      std::back_inserter(out),
      "optimizer,run,seed,kind,start,status,success,feasible,objective,violation,evaluations,"
      "gradient_evaluations,iterations,wall_s,evaluations_to_target,message\n");
  for (const CompareRun& run : report.runs) {
    const SolveResult& r = run.result;
    const bool feasible = isFeasibleRun(run, report.max_violation);
    fmt::format_to(
        std::back_inserter(out), "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", run.optimizer,
        run.run, run.seed, run.stochastic ? "stochastic" : "local", startKind(run),
        toString(r.status), feasible && withinTolerance(r.objective, best, tol) ? "true" : "false",
        feasible ? "true" : "false", num(r.objective), num(r.max_violation), r.evaluations,
        r.gradient_evaluations, r.iterations, num(r.wall_time_s),
        num(targetEvaluations(run, best, tol, report.max_violation)), csvQuoted(r.message));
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
  for (const std::string& name : report.options.optimizers) {
    s += fmt::format(
        "\n## {}\n\n| run | seed | start | status | objective | violation | evaluations | "
        "evaluations to target | iterations | time [s] | success |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n",
        mdCell(name));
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
    }
  }
  return s;
}

// ------------------------------------------------------------------------------------- plots
// As run_output.cpp: one script, compare.gp, with an `if (figure eq ...)` block per figure, run
// once per figure so that one failing figure does not cost the others.

namespace {

constexpr std::array<const char*, 8> kColours{"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                              "#9467bd", "#8c564b", "#e377c2", "#17becf"};

const char* colour(std::size_t s) { return kColours[s % kColours.size()]; }

/// gnuplot reads "NaN" as an undefined value and breaks the line there.
std::string gpNumber(double v) {
  return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string("NaN");
}

struct BandRow {
  double x, median, low, high;
};

/// Best feasible objective so far of one run after x (evaluations or seconds): the last trace
/// point at or before x (held after the run ended), +inf before the first feasible point.
double bestAt(const CompareRun& run, double x, bool time_axis) {
  double best = kInfinity;
  for (const CompareTracePoint& p : run.trace) {
    if ((time_axis ? p.elapsed_s : double(p.evaluations)) > x) break;
    best = p.objective;
  }
  return best;
}

/// Median over the runs of one optimizer (+inf while half of them have no feasible point) and
/// min–max over the runs that have one, at every point where one of them changes, as a
/// staircase (each x twice: the value before and after).
std::vector<BandRow> band(const std::vector<const CompareRun*>& runs, bool time_axis) {
  std::set<double> grid;
  for (const CompareRun* run : runs) {
    for (const CompareTracePoint& p : run->trace)
      grid.insert(time_axis ? p.elapsed_s : double(p.evaluations));
    grid.insert(time_axis ? run->elapsed_s : double(run->evaluations));
  }
  std::erase_if(grid, [](double x) { return !(x > 0); });  // log axes
  std::vector<BandRow> rows;
  for (double x : grid) {
    std::vector<double> values;
    double low = kInfinity, high = -kInfinity;
    for (const CompareRun* run : runs) {
      values.push_back(bestAt(*run, x, time_axis));
      if (std::isfinite(values.back()))
        low = std::min(low, values.back()), high = std::max(high, values.back());
    }
    const BandRow row{x, median(values), low, high};
    if (!rows.empty()) rows.push_back({x, rows.back().median, rows.back().low, rows.back().high});
    rows.push_back(row);
  }
  return rows;
}

using Figure = GnuplotFigure;

std::vector<std::vector<const CompareRun*>> runsByOptimizer(const CompareReport& report) {
  std::vector<std::vector<const CompareRun*>> out(report.options.optimizers.size());
  for (const CompareRun& run : report.runs) {
    const auto& names = report.options.optimizers;
    const auto it = std::find(names.begin(), names.end(), run.optimizer);
    if (it != names.end()) out[std::size_t(it - names.begin())].push_back(&run);
  }
  return out;
}

int feasibleRuns(const std::vector<const CompareRun*>& runs) {
  return int(std::count_if(runs.begin(), runs.end(),
                           [](const CompareRun* r) { return !r->trace.empty(); }));
}

/// Writes <name>.dat (one block per optimizer) and returns the figure; empty when nothing is
/// feasible.
Figure convergenceFigure(const fs::path& dir, const CompareReport& report, bool time_axis) {
  const std::string name =
      time_axis ? "compare_convergence_time" : "compare_convergence_evaluations";
  const auto groups = runsByOptimizer(report);
  fmt::memory_buffer data;
  std::string clauses;
  double top = -kInfinity, bottom = kInfinity;
  const std::string file = gpString(name + ".dat");
  for (std::size_t s = 0; s < groups.size(); ++s) {
    const std::vector<BandRow> rows =
        groups[s].empty() ? std::vector<BandRow>{} : band(groups[s], time_axis);
    fmt::format_to(std::back_inserter(data), "# {}: x median min max\n",
                   report.options.optimizers[s]);
    for (const BandRow& r : rows) {
      fmt::format_to(std::back_inserter(data), "{} {} {} {}\n", gpNumber(r.x), gpNumber(r.median),
                     gpNumber(r.low), gpNumber(r.high));
      if (std::isfinite(r.low)) top = std::max(top, r.high), bottom = std::min(bottom, r.low);
    }
    if (rows.empty()) fmt::format_to(std::back_inserter(data), "NaN NaN NaN NaN\n");
    fmt::format_to(std::back_inserter(data), "\n\n");  // the end of a gnuplot data block (index)
    const int feasible = feasibleRuns(groups[s]);
    if (feasible == 0) continue;
    clauses += fmt::format(
        "{}{} index {} using 1:3:4 with filledcurves fc rgb \"{}\" fs transparent solid 0.18 "
        "noborder notitle, "
        "{} index {} using 1:2 with lines lw 2 lc rgb \"{}\" title {}",
        clauses.empty() ? "" : ", ", file, s, colour(s), file, s, colour(s),
        gpString(fmt::format("{} ({} of {} runs feasible)", report.options.optimizers[s], feasible,
                             groups[s].size())));
  }
  writeFileAtomic(dir, name + ".dat", fmt::to_string(data));
  if (clauses.empty()) return {};
  std::string script = "  set grid\n  set logscale x\n  set key outside bottom center horizontal\n";
  if (bottom > 0 && top > 20 * bottom)
    script += "  set logscale y\n";  // only where it spans decades
  script += time_axis ? "  set xlabel \"wall time [s]\"\n" : "  set xlabel \"model evaluations\"\n";
  script += "  set ylabel \"best feasible objective so far\"\n";
  script +=
      "  set title \"Convergence: median over all runs (line; none while half have no feasible "
      "point),\\n"
      "min-max over the runs with a feasible point (band)\"\n";
  script += "  plot " + clauses + "\n";
  return {name, script};
}

Figure profileFigure(const fs::path& dir, const CompareReport& report) {
  const PerformanceProfile p = performanceProfile(report);
  if (p.instances.empty()) return {};
  double tau_max = 2.0;
  for (Eigen::Index i = 0; i < p.ratio.size(); ++i)
    if (std::isfinite(p.ratio(i))) tau_max = std::max(tau_max, 1.2 * p.ratio(i));
  fmt::memory_buffer data;
  std::string clauses;
  for (std::size_t s = 0; s < p.optimizers.size(); ++s) {
    std::set<double> steps{1.0};
    for (Eigen::Index k = 0; k < p.ratio.cols(); ++k)
      if (std::isfinite(p.ratio(Eigen::Index(s), k))) steps.insert(p.ratio(Eigen::Index(s), k));
    fmt::format_to(std::back_inserter(data), "# {}: tau P(ratio <= tau)\n", p.optimizers[s]);
    double previous = 0.0;
    for (double tau : steps) {
      const double value = p.fraction(int(s), tau);
      if (tau > 1.0)
        fmt::format_to(std::back_inserter(data), "{} {}\n", gpNumber(tau), gpNumber(previous));
      fmt::format_to(std::back_inserter(data), "{} {}\n", gpNumber(tau), gpNumber(value));
      previous = value;
    }
    fmt::format_to(std::back_inserter(data), "{} {}\n\n\n", gpNumber(tau_max), gpNumber(previous));
    // Dashes tell apart the curves that coincide (several optimizers often share a level).
    clauses += fmt::format("{}{} index {} using 1:2 with lines lw 2 dt {} lc rgb \"{}\" title {}",
                           s ? ", " : "", gpString("compare_profile.dat"), s, s % 5 + 1, colour(s),
                           gpString(p.optimizers[s]));
  }
  writeFileAtomic(dir, "compare_profile.dat", fmt::to_string(data));
  std::string script =
      "  set grid\n  set logscale x 2\n  set key outside bottom center horizontal\n";
  script += fmt::format("  set xrange [1:{}]\n  set yrange [0:1.05]\n", gpNumber(tau_max));
  script +=
      "  set xlabel \"performance ratio tau (evaluations to target / fewest of all optimizers)\"\n";
  script +=
      fmt::format("  set ylabel \"share of the {} runs with ratio <= tau\"\n", p.instances.size());
  script += fmt::format(
      "  set title {}\n",
      gpString(fmt::format(
          "Performance profile (target: feasible and within {:g} % of the best known objective)",
          100 * report.options.tolerance)));
  script += "  plot " + clauses + "\n";
  return {"compare_profile", script};
}

}  // namespace

PlotReport writeCompareOutputs(const fs::path& dir, const CompareReport& report) {
  writeFileAtomic(dir, "compare.csv", compareCsvText(report));
  writeFileAtomic(dir, "compare_history.csv", compareHistoryCsvText(report));
  writeFileAtomic(dir, "compare.md", compareMarkdown(report));
  try {
    return drawGnuplotFigures(
        dir,
        {"compare.gp",
         "# flexplan compare plots; `gnuplot compare.gp` in this folder redraws them all,\n"
         "# `gnuplot -e \"figure='compare_profile'\" compare.gp` one of them (as <name>.png.tmp).\n",
         ""},
        {convergenceFigure(dir, report, false), convergenceFigure(dir, report, true),
         profileFigure(dir, report)});
  } catch (const std::exception& e) {
    PlotReport failed;
    failed.warnings.push_back(fmt::format("plots: {}", e.what()));
    return failed;
  }
}

}  // namespace flexplan
