// Running the contenders: TracedProblem (counts evaluations against the budget and traces the
// best feasible objective), each optimizer's problem and options (its limits lifted under a
// budget), the shared start points, and one run of one optimizer.
#include "planning/studies/compare.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "planning/io/run_output.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/studies/compare_internal.hpp"

namespace flexplan {
using compare_detail::CompareTask;
using compare_detail::Contender;
using compare_detail::RunContextLocal;

// ------------------------------------------------------------------------------ TracedProblem

TracedProblem::TracedProblem(const NlpProblem& inner, Eigen::VectorXd start, double max_violation)
    : BoundedForwardingProblem(inner),
      start_(std::move(start)),
      max_violation_(max_violation),
      clock_start_(std::chrono::steady_clock::now()) {
  if (start_.size() != inner.numVariables())
    throw std::invalid_argument(
        fmt::format("TracedProblem '{}': start point has {} values, expected {}", inner.name(),
                    start_.size(), inner.numVariables()));
  trace_.reserve(64);
}

void TracedProblem::evaluate(const Eigen::VectorXd& x, bool want_gradients,
                             NlpEvaluation& out) const {
  inner().evaluate(x, want_gradients, out);
  const double violation = bounds().violation(x, out);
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

// ------------------------------------------------------------------------------ the contenders

namespace {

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
  validateSolverSpec(s);
  return s;
}

/// [0, 1) from the top 53 bits, as the GA does: the same numbers on every platform.
double unitDraw(std::mt19937_64& engine) { return double(engine() >> 11) * 0x1.0p-53; }

}  // namespace

std::vector<Contender> compare_detail::contenders(const ProblemSpec& spec,
                                                  const CompareOptions& o) {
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

std::set<std::string> compare_detail::sharedVariables(const ProblemSpec& spec,
                                                      const std::vector<Contender>& list) {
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

std::map<std::string, double> compare_detail::drawStart(const PlanningProblem& reference,
                                                        const std::set<std::string>& shared,
                                                        double perturbation, unsigned long seed) {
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

Eigen::VectorXd compare_detail::startFor(const PlanningProblem& problem,
                                         const std::map<std::string, double>& shared) {
  Eigen::VectorXd x = problem.startPoint();
  const auto& vars = problem.variables();
  for (std::size_t i = 0; i < vars.size(); ++i) {
    if (const auto it = shared.find(vars[i].name); it != shared.end())
      x[Eigen::Index(i)] = std::clamp(it->second, vars[i].lower, vars[i].upper);
  }
  return x;
}

namespace {

// The record's table metrics at the result (one simulation after the solve, outside its budget).
std::vector<std::pair<std::string, double>> tableMetrics(const PlanningProblem& problem,
                                                         const SolveResult& result) {
  std::vector<std::pair<std::string, double>> out;
  if (result.x.size() != problem.numVariables() || !result.x.allFinite()) return out;
  const RunRecord record = recordOfResult(problem, result);
  for (const std::string& name : record.table_metrics) {
    const auto it = record.metrics.find(name);
    out.emplace_back(name, record.ok && it != record.metrics.end() ? it->second : std::nan(""));
  }
  return out;
}

}  // namespace

CompareRun compare_detail::taskRun(const Contender& c, const CompareTask& t) {
  CompareRun run;
  run.optimizer = c.name;
  run.run = t.run;
  run.seed = t.seed;
  run.stochastic = c.stochastic;
  run.perturbed_start = t.perturbed;
  run.variable_names = c.problem->variableNames();
  run.start = t.start;
  return run;
}

CompareRun compare_detail::runOnce(const Contender& c, int r, unsigned long seed,
                                   Eigen::VectorXd start, bool perturbed, RunContextLocal& ctx) {
  CompareRun run = taskRun(c, CompareTask{0, r, seed, perturbed, start});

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
  run.metrics = tableMetrics(*c.problem, run.result);
  return run;
}

// ------------------------------------------------------------------------------ CompareRunner

CompareRunner::CompareRunner(const ProblemSpec& spec, const CompareOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  Impl& m = *impl_;
  m.options = options;
  m.options.remote = {};
  m.max_violation = spec.optimizer.max_violation;
  m.base_seed = options.seed.value_or(spec.optimizer.seed);
  m.list = compare_detail::contenders(spec, options);
  // The first local optimizer: perturbed starts are drawn on it.
  const auto local =
      std::find_if(m.list.begin(), m.list.end(), [](const Contender& c) { return !c.stochastic; });
  const Contender* reference = local == m.list.end() ? nullptr : &*local;
  const std::set<std::string> shared_names =
      reference ? compare_detail::sharedVariables(spec, m.list) : std::set<std::string>{};
  for (int r = 0; r < options.runs; ++r) {
    const unsigned long seed = m.base_seed + static_cast<unsigned long>(r);
    std::map<std::string, double> shared;
    if (r > 0 && reference)
      shared =
          compare_detail::drawStart(*reference->problem, shared_names, options.perturbation, seed);
    for (std::size_t k = 0; k < m.list.size(); ++k) {
      const Contender& c = m.list[k];
      const bool perturbed = r > 0 && !c.stochastic;
      m.tasks.push_back(
          {k, r, seed, perturbed,
           perturbed ? compare_detail::startFor(*c.problem, shared) : c.problem->startPoint()});
    }
  }
}

CompareRunner::~CompareRunner() = default;

int CompareRunner::tasks() const { return static_cast<int>(impl_->tasks.size()); }

CompareRun CompareRunner::run(int task, const CompareCallbacks& callbacks, bool* stopped) const {
  const CompareTask& t = impl_->tasks.at(static_cast<std::size_t>(task));
  RunContextLocal ctx{impl_->options, callbacks, impl_->max_violation};
  CompareRun run =
      compare_detail::runOnce(impl_->list[t.contender], t.run, t.seed, t.start, t.perturbed, ctx);
  if (stopped) *stopped = ctx.stopped;
  return run;
}

}  // namespace flexplan
