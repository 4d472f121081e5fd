#include "planning/solvers/pagmo_solver.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "planning/nlp/nlp_tools.hpp"
#include "planning/solvers/ga_solver.hpp"

#ifdef FLEXPLAN_HAVE_PAGMO
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/bee_colony.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/cstrs_self_adaptive.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/gaco.hpp>
#include <pagmo/algorithms/ihs.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/problems/unconstrain.hpp>
#endif

namespace flexplan {
namespace {

constexpr const char* kPagmoPrefix = "pagmo:";

const std::vector<std::string>& populationAlgorithms() {
  static const std::vector<std::string> names{"sga", "de",   "sade", "cmaes",     "pso",
                                              "ihs", "gaco", "xnes", "bee_colony"};
  return names;
}

std::string algorithmOf(const std::string& name) {
  return name.substr(std::string(kPagmoPrefix).size());
}

std::string validNames() {
  std::string all;
  for (const std::string& a : pagmoAlgorithmNames()) all += (all.empty() ? "" : ", ") + a;
  return all;
}

}  // namespace

std::vector<std::string> pagmoAlgorithmNames() { return populationAlgorithms(); }

std::string unknownPagmoAlgorithm(const std::string& name) {
  const std::string alg = name.rfind(kPagmoPrefix, 0) == 0 ? algorithmOf(name) : name;
  std::string why;
  if (alg.rfind("nlopt", 0) == 0)
    why =
        ": pagmo's NLopt wrapper is not offered (Debian's pagmo 2.18 is built without NLopt, and "
        "nlopt:<ALGORITHM> drives NLopt directly, e.g. nlopt:LD_SLSQP or nlopt:LN_COBYLA)";
  else if (alg == "ipopt")
    why = ": pagmo's Ipopt wrapper is not offered (the optimizer `ipopt` drives Ipopt directly)";
  return "unknown pagmo algorithm '" + name + "'" + why +
         "; valid: pagmo:<ALG> with <ALG> one of " + validNames();
}

bool isPagmoName(const std::string& name) {
  if (name.rfind(kPagmoPrefix, 0) != 0) return false;
  const auto& all = populationAlgorithms();
  return std::find(all.begin(), all.end(), algorithmOf(name)) != all.end();
}

#ifndef FLEXPLAN_HAVE_PAGMO

bool pagmoAvailable() { return false; }

void validatePagmoSpec(const SolverSpec& spec) {
  throw std::invalid_argument("optimizer '" + spec.name + "': flexplan was built without pagmo2");
}

SolveResult solveWithPagmo(const NlpProblem&, const SolverSpec& spec, const ProgressCallback&) {
  SolveResult result;
  result.optimizer = spec.name;
  result.status = SolveStatus::InvalidProblem;
  result.message = "flexplan was built without pagmo2";
  return result;
}

#else

bool pagmoAvailable() { return true; }

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kFailedFitness = 1e20;

// ------------------------------------------------------------------------------- options

std::string optionText(const OptionValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>)
          return x ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>)
          return "\"" + x + "\"";
        else {
          std::ostringstream s;
          s << x;
          return s.str();
        }
      },
      v);
}

/// Reads options by name with defaults, remembering which names were asked for; finish() rejects
/// the rest, so every algorithm accepts exactly its own parameters and the common ones.
class Params {
 public:
  Params(std::string solver, const OptionMap& options)
      : solver_(std::move(solver)), options_(options) {}

  double real(const std::string& name, double fallback) {
    const OptionValue* v = find(name);
    if (!v) return fallback;
    if (const double* d = std::get_if<double>(v)) return *d;
    if (const long* l = std::get_if<long>(v)) return double(*l);
    fail(name, "a number", *v);
  }
  long integer(const std::string& name, long fallback, long min) {
    const OptionValue* v = find(name);
    if (!v) return fallback;
    long value = 0;
    if (const long* l = std::get_if<long>(v))
      value = *l;
    else if (const double* d = std::get_if<double>(v);
             d && std::floor(*d) == *d && std::abs(*d) < 1e15)
      value = long(*d);
    else
      fail(name, "an integer", *v);
    if (value < min || value > 4294967295L) fail(name, "an integer >= " + std::to_string(min), *v);
    return value;
  }
  unsigned count(const std::string& name, long fallback, long min = 0) {
    return unsigned(integer(name, fallback, min));
  }
  bool flag(const std::string& name, bool fallback) {
    const OptionValue* v = find(name);
    if (!v) return fallback;
    if (const bool* b = std::get_if<bool>(v)) return *b;
    fail(name, "true or false", *v);
  }
  std::string text(const std::string& name, const std::string& fallback) {
    const OptionValue* v = find(name);
    if (!v) return fallback;
    if (const std::string* s = std::get_if<std::string>(v)) return *s;
    fail(name, "a string", *v);
  }
  std::string choice(const std::string& name, const std::string& fallback,
                     const std::vector<std::string>& valid) {
    const std::string value = text(name, fallback);
    if (std::find(valid.begin(), valid.end(), value) != valid.end()) return value;
    std::string all;
    for (const std::string& s : valid) all += (all.empty() ? "" : " | ") + s;
    fail(name, all, OptionValue(value));
  }
  void finish() const {
    for (const auto& [name, value] : options_) {
      if (asked_.count(name)) continue;
      std::string all;
      for (const std::string& s : asked_) all += (all.empty() ? "" : ", ") + s;
      throw SolverOptionError(name, solver_ + ": unknown option '" + name + "'; valid: " + all);
    }
  }

 private:
  const OptionValue* find(const std::string& name) {
    asked_.insert(name);
    const auto it = options_.find(name);
    return it == options_.end() ? nullptr : &it->second;
  }
  [[noreturn]] void fail(const std::string& name, const std::string& expected,
                         const OptionValue& v) const {
    throw SolverOptionError(name, solver_ + " option '" + name + "': expected " + expected +
                                ", got " + optionText(v));
  }

  std::string solver_;
  const OptionMap& options_;
  std::set<std::string> asked_;
};

// ------------------------------------------------------------------------- shared state

/// What every copy of the pagmo problem shares: counts, the best point by Deb's rules, history.
/// pagmo evaluates serially here (no batch evaluator), so no locking is needed.
struct RunState {
  const NlpProblem* problem = nullptr;
  ProblemBounds bounds;
  double tol = 1e-6;
  Clock::time_point start = Clock::now();
  long evaluations = 0, failures = 0;
  Eigen::VectorXd best_x;
  double best_objective = kInfinity, best_violation = kInfinity;
  std::vector<HistoryEntry> history;
  /// What problem.evaluate() threw; the run stops and solve() rethrows it after pagmo returned.
  std::exception_ptr thrown;

  void consider(const Eigen::VectorXd& x, double objective, double violation) {
    if (best_x.size() == 0 ||
        debBetter(objective, violation, best_objective, best_violation, tol)) {
      best_x = x;
      best_objective = objective;
      best_violation = violation;
    }
  }
  bool record(int iteration, const ProgressCallback& progress) {
    history.push_back(
        {iteration, best_objective, best_violation, evaluations, secondsSince(start)});
    return !progress || progress(history.back());
  }
};

struct EvaluationThrew {};

/// Where each NLP constraint row goes in pagmo's fitness vector.
struct ConstraintLayout {
  struct Row {
    int index;
    double sign, offset;  // pagmo value = sign * (g_index - offset)
  };
  std::vector<Row> equalities, inequalities;

  static ConstraintLayout of(const ProblemBounds& b) {
    ConstraintLayout layout;
    for (int i = 0; i < int(b.g_lo.size()); ++i) {
      if (b.g_lo[i] == b.g_hi[i]) {
        layout.equalities.push_back({i, 1.0, b.g_lo[i]});
        continue;
      }
      if (std::isfinite(b.g_hi[i])) layout.inequalities.push_back({i, 1.0, b.g_hi[i]});
      if (std::isfinite(b.g_lo[i])) layout.inequalities.push_back({i, -1.0, b.g_lo[i]});
    }
    return layout;
  }
  std::size_t size() const { return equalities.size() + inequalities.size(); }
};

/// The pagmo user-defined problem. Copies share one RunState.
class PagmoProblem {
 public:
  PagmoProblem() = default;
  explicit PagmoProblem(std::shared_ptr<RunState> state)
      : state_(std::move(state)), layout_(ConstraintLayout::of(state_->bounds)) {}

  pagmo::vector_double fitness(const pagmo::vector_double& dv) const {
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(dv.data(), Eigen::Index(dv.size()));
    NlpEvaluation eval;
    try {
      state_->problem->evaluate(x, false, eval);
    } catch (...) {
      state_->thrown = std::current_exception();
      throw EvaluationThrew{};
    }
    ++state_->evaluations;
    const bool usable = eval.ok && !std::isnan(eval.objective);
    if (usable) checkEvaluationShape(eval, int(x.size()), int(state_->bounds.g_lo.size()), false);
    pagmo::vector_double f(1 + layout_.size(), kFailedFitness);
    if (usable) {
      f[0] = eval.objective;
      std::size_t k = 1;
      for (const auto* rows : {&layout_.equalities, &layout_.inequalities}) {
        for (const auto& r : *rows) f[k++] = r.sign * (eval.constraints[r.index] - r.offset);
      }
      for (double& v : f) v = std::isnan(v) ? kFailedFitness : v;
    } else {
      ++state_->failures;
    }
    state_->consider(x, usable ? eval.objective : kInfinity,
                     usable ? state_->bounds.violation(x, eval) : kInfinity);
    return f;
  }

  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const ProblemBounds& b = state_->bounds;
    return {{b.x_lo.data(), b.x_lo.data() + b.x_lo.size()},
            {b.x_hi.data(), b.x_hi.data() + b.x_hi.size()}};
  }
  pagmo::vector_double::size_type get_nec() const { return layout_.equalities.size(); }
  pagmo::vector_double::size_type get_nic() const { return layout_.inequalities.size(); }
  std::string get_name() const { return state_->problem->name(); }

 private:
  std::shared_ptr<RunState> state_;
  ConstraintLayout layout_;
};

// ---------------------------------------------------------------------------- algorithms

/// A population algorithm for one evolve() of `gen` generations, built from its own parameters.
struct PopulationAlgorithm {
  bool native_constraints;
  /// Generations per evolve() (one history entry): ihs improvises one harmony per generation,
  /// so it runs `population` of them per entry.
  bool gen_is_population;
  std::function<pagmo::algorithm(Params&, unsigned gen, unsigned population, unsigned seed)> make;
};

const std::map<std::string, PopulationAlgorithm>& populationTable() {
  static const std::map<std::string, PopulationAlgorithm> table{
      {"sga",
       {false, false,
        [](Params& p, unsigned gen, unsigned, unsigned seed) {
          return pagmo::algorithm(pagmo::sga(
              gen, p.real("cr", .9), p.real("eta_c", 1.), p.real("m", .02), p.real("param_m", 1.),
              p.count("param_s", 2), p.text("crossover", "exponential"),
              p.text("mutation", "polynomial"), p.text("selection", "tournament"), seed));
        }}},
      {"de",
       {false, false,
        [](Params& p, unsigned gen, unsigned, unsigned seed) {
          return pagmo::algorithm(pagmo::de(gen, p.real("F", .8), p.real("CR", .9),
                                            p.count("variant", 2), p.real("ftol", 1e-6),
                                            p.real("xtol", 1e-6), seed));
        }}},
      {"sade",
       {false, false,
        [](Params& p, unsigned gen, unsigned, unsigned seed) {
          return pagmo::algorithm(pagmo::sade(gen, p.count("variant", 2),
                                              p.count("variant_adptv", 1), p.real("ftol", 1e-6),
                                              p.real("xtol", 1e-6), true, seed));
        }}},
      {"cmaes",
       {false, false,
        [](Params& p, unsigned gen, unsigned, unsigned seed) {
          return pagmo::algorithm(
              pagmo::cmaes(gen, p.real("cc", -1), p.real("cs", -1), p.real("c1", -1),
                           p.real("cmu", -1), p.real("sigma0", .5), p.real("ftol", 1e-6),
                           p.real("xtol", 1e-6), true, p.flag("force_bounds", true), seed));
        }}},
      {"pso",
       {false, false,
        [](Params& p, unsigned gen, unsigned, unsigned seed) {
          return pagmo::algorithm(pagmo::pso(gen, p.real("omega", .7298), p.real("eta1", 2.05),
                                             p.real("eta2", 2.05), p.real("max_vel", .5),
                                             p.count("variant", 5), p.count("neighb_type", 2),
                                             p.count("neighb_param", 4), true, seed));
        }}},
      {"ihs",
       {true, true,
        [](Params& p, unsigned gen, unsigned, unsigned seed) {
          return pagmo::algorithm(pagmo::ihs(gen, p.real("phmcr", .85), p.real("ppar_min", .35),
                                             p.real("ppar_max", .99), p.real("bw_min", 1e-5),
                                             p.real("bw_max", 1.), seed));
        }}},
      {"gaco",
       {true, false,
        [](Params& p, unsigned gen, unsigned population, unsigned seed) {
          return pagmo::algorithm(
              pagmo::gaco(gen, p.count("ker", std::min(63u, population)), p.real("q", 1.),
                          p.real("oracle", 0.), p.real("acc", .01), p.count("threshold", 1),
                          p.count("n_gen_mark", 7), p.count("impstop", 100000),
                          p.count("evalstop", 100000), p.real("focus", 0.), true, seed));
        }}},
      {"xnes",
       {false, false,
        [](Params& p, unsigned gen, unsigned, unsigned seed) {
          return pagmo::algorithm(pagmo::xnes(gen, p.real("eta_mu", -1), p.real("eta_sigma", -1),
                                              p.real("eta_b", -1), p.real("sigma0", -1),
                                              p.real("ftol", 1e-6), p.real("xtol", 1e-6), true,
                                              p.flag("force_bounds", true), seed));
        }}},
      {"bee_colony",
       {false, false,
        [](Params& p, unsigned gen, unsigned, unsigned seed) {
          return pagmo::algorithm(pagmo::bee_colony(gen, p.count("limit", 20, 1), seed));
        }}},
  };
  return table;
}

struct CommonOptions {
  unsigned population = 50;
  long generations = 200;
  std::string constraints = "self_adaptive";
  bool initial_point = true;
};

CommonOptions commonOptions(Params& p) {
  CommonOptions c;
  c.population = p.count("population", 50, 1);
  c.generations = p.integer("generations", 200, 0);
  c.constraints =
      p.choice("constraints", "self_adaptive", {"self_adaptive", "death_penalty", "kuri"});
  c.initial_point = p.flag("initial_point", true);
  return c;
}

/// The algorithm one evolve() call runs (constraints wrapped as chosen) and its common options.
struct Setup {
  CommonOptions common;
  pagmo::algorithm algorithm;
  bool wrap_unconstrain = false;  ///< pose the problem through pagmo::unconstrain
  unsigned generations_per_evolve = 1;
};

Setup setUp(const SolverSpec& spec, bool constrained) {
  const std::string alg = algorithmOf(spec.name);
  Params p(spec.name, spec.options);
  Setup s;
  const unsigned seed = unsigned(spec.seed);
  {
    const PopulationAlgorithm& entry = populationTable().at(alg);
    s.common = commonOptions(p);
    s.generations_per_evolve = entry.gen_is_population ? s.common.population : 1;
    pagmo::algorithm inner = entry.make(p, s.generations_per_evolve, s.common.population, seed);
    if (!constrained || entry.native_constraints)
      s.algorithm = std::move(inner);
    else if (s.common.constraints == "self_adaptive")
      s.algorithm = pagmo::algorithm(pagmo::cstrs_self_adaptive(1, inner, seed));
    else {
      s.algorithm = std::move(inner);
      s.wrap_unconstrain = true;
    }
  }
  p.finish();
  return s;
}

pagmo::problem poseFor(const Setup& s, const std::shared_ptr<RunState>& state, double tol) {
  pagmo::problem base{PagmoProblem(state)};
  if (base.get_nc() > 0) base.set_c_tol(pagmo::vector_double(base.get_nc(), tol));
  if (!s.wrap_unconstrain) return base;
  return pagmo::problem{
      pagmo::unconstrain(base, s.common.constraints == "kuri" ? "kuri" : "death penalty")};
}

SolveResult pagmoInvalid(SolveResult result, const std::string& why) {
  result.status = SolveStatus::InvalidProblem;
  result.message = result.optimizer + ": " + why;
  return result;
}

/// Evolves generation by generation, one history entry each; returns the generations run and
/// whether the progress callback stopped it.
std::pair<long, bool> evolvePopulation(const Setup& s, pagmo::population pop, RunState& state,
                                       const ProgressCallback& progress) {
  if (!state.record(0, progress)) return {0, true};
  long generation = 0;
  while (generation < s.common.generations) {
    pop = s.algorithm.evolve(pop);
    if (!state.record(int(++generation), progress)) return {generation, true};
  }
  return {generation, false};
}

SolveResult run(const NlpProblem& problem, const SolverSpec& spec, const ProgressCallback& progress,
                const std::shared_ptr<RunState>& state, SolveResult result) {
  const Setup s = setUp(spec, problem.numConstraints() > 0);
  const pagmo::problem prob = poseFor(s, state, spec.max_violation);
  const Eigen::VectorXd start =
      problem.startPoint().cwiseMax(state->bounds.x_lo).cwiseMin(state->bounds.x_hi);
  bool stopped = false;
  long generations = 0;
  try {
    const unsigned random = s.common.population - (s.common.initial_point ? 1u : 0u);
    pagmo::population pop(prob, random, unsigned(spec.seed));
    if (s.common.initial_point)
      pop.push_back(pagmo::vector_double(start.data(), start.data() + start.size()));
    std::tie(generations, stopped) = evolvePopulation(s, std::move(pop), *state, progress);
  } catch (const EvaluationThrew&) {  // problem.evaluate() threw; solveWithPagmo rethrows it
    return result;
  }
  const bool feasible = state->best_violation <= spec.max_violation;
  result.status = feasible ? SolveStatus::Feasible : SolveStatus::MaxIterations;
  if (state->failures == state->evaluations) result.status = SolveStatus::EvaluationFailed;
  result.message =
      spec.name + ": " + std::to_string(generations) + " generation(s)" +
      (stopped ? ", stopped by the progress callback" : "") +
      (feasible ? "" : ", no feasible point found") +
      (state->failures > 0 ? "; " + std::to_string(state->failures) + " evaluation(s) failed" : "");
  result.x = state->best_x;
  result.objective = std::isfinite(state->best_violation) ? state->best_objective : std::nan("");
  result.max_violation = state->best_violation;
  result.iterations = int(generations);
  result.evaluations = state->evaluations;
  result.history = std::move(state->history);
  result.wall_time_s = secondsSince(state->start);
  return result;
}

}  // namespace

void validatePagmoSpec(const SolverSpec& spec) {
  if (!isPagmoName(spec.name)) throw SolverOptionError("", unknownPagmoAlgorithm(spec.name));
  setUp(spec, true);
}

SolveResult solveWithPagmo(const NlpProblem& problem, const SolverSpec& spec,
                           const ProgressCallback& progress) {
  SolveResult result;
  result.optimizer = spec.name;
  if (!isPagmoName(spec.name)) return pagmoInvalid(result, unknownPagmoAlgorithm(spec.name));
  if (const std::string error = checkProblem(problem); !error.empty())
    return pagmoInvalid(result, error);
  result.x = problem.startPoint();
  const ProblemBounds bounds = ProblemBounds::of(problem);
  if (!bounds.x_lo.allFinite() || !bounds.x_hi.allFinite()) {
    return pagmoInvalid(result,
                   "every variable needs finite bounds (pagmo samples its population in them)");
  }
  auto state = std::make_shared<RunState>();
  state->problem = &problem;
  state->bounds = bounds;
  state->tol = spec.max_violation;
  try {
    result = run(problem, spec, progress, state, std::move(result));
  } catch (const std::invalid_argument& e) {  // a bad option, or pagmo rejecting the setup
    if (!state->thrown) return pagmoInvalid(result, e.what());
  }
  if (state->thrown) std::rethrow_exception(state->thrown);
  return result;
}

#endif

}  // namespace flexplan
