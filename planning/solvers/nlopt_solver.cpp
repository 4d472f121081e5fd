#include "planning/solvers/nlopt_solver.hpp"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "planning/nlp/nlp_tools.hpp"

namespace flexplan {
namespace {

using Clock = std::chrono::steady_clock;

// ------------------------------------------------------------------------------ algorithm names

struct Algorithms {
  nlopt_algorithm main;
  std::optional<nlopt_algorithm> local;
};

std::string nameOf(nlopt_algorithm a) { return nlopt_algorithm_to_string(a); }

std::string joinedAlgorithmNames() {
  std::string all;
  for (const std::string& a : nloptAlgorithmNames()) all += (all.empty() ? "" : ", ") + a;
  return all;
}

nlopt_algorithm algorithmFromString(const std::string& text, const std::string& full_name) {
  const int a = nlopt_algorithm_from_string(text.c_str());
  if (a < 0 || a >= NLOPT_NUM_ALGORITHMS) {
    throw SolverOptionError("", "unknown NLopt algorithm '" + text + "' in optimizer '" + full_name +
                                "'; valid: " + joinedAlgorithmNames());
  }
  return nlopt_algorithm(a);
}

// "nlopt:LD_SLSQP" or "nlopt:AUGLAG:LD_LBFGS".
Algorithms parseName(const std::string& name) {
  const std::string prefix = "nlopt:";
  if (name.rfind(prefix, 0) != 0) throw std::invalid_argument("not an NLopt optimizer name: '" + name + "'");
  const std::string rest = name.substr(prefix.size());
  const size_t colon = rest.find(':');
  Algorithms algs{algorithmFromString(rest.substr(0, colon), name), std::nullopt};
  if (colon != std::string::npos) algs.local = algorithmFromString(rest.substr(colon + 1), name);
  return algs;
}

// ------------------------------------------------------------------- what each algorithm accepts
// Mirrors NLopt 2.7's own inequality_ok()/equality_ok(), so we can explain a refusal instead of
// passing on NLOPT_INVALID_ARGS.

bool isAuglag(nlopt_algorithm a) {
  return a == NLOPT_AUGLAG || a == NLOPT_AUGLAG_EQ || a == NLOPT_LN_AUGLAG || a == NLOPT_LD_AUGLAG ||
         a == NLOPT_LN_AUGLAG_EQ || a == NLOPT_LD_AUGLAG_EQ;
}

bool isAuglagEq(nlopt_algorithm a) {
  return a == NLOPT_AUGLAG_EQ || a == NLOPT_LN_AUGLAG_EQ || a == NLOPT_LD_AUGLAG_EQ;
}

bool isMlsl(nlopt_algorithm a) {
  return a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS || a == NLOPT_GN_MLSL || a == NLOPT_GD_MLSL ||
         a == NLOPT_GN_MLSL_LDS || a == NLOPT_GD_MLSL_LDS;
}

bool needsLocal(nlopt_algorithm a) {
  return a == NLOPT_AUGLAG || a == NLOPT_AUGLAG_EQ || a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS;
}

bool takesInequalities(nlopt_algorithm a) {
  return a == NLOPT_LD_MMA || a == NLOPT_LD_CCSAQ || a == NLOPT_LD_SLSQP || a == NLOPT_LN_COBYLA ||
         isAuglag(a) || a == NLOPT_GN_ISRES || a == NLOPT_GN_ORIG_DIRECT ||
         a == NLOPT_GN_ORIG_DIRECT_L || a == NLOPT_GN_AGS;
}

bool takesEqualities(nlopt_algorithm a) {
  return isAuglag(a) || a == NLOPT_LD_SLSQP || a == NLOPT_GN_ISRES || a == NLOPT_LN_COBYLA;
}

bool isGlobal(nlopt_algorithm a) {
  const std::string n = nameOf(a);
  return n.rfind("GN_", 0) == 0 || n.rfind("GD_", 0) == 0 || n.rfind("G_", 0) == 0;
}

// ------------------------------------------------------------------------------------ options

struct LocalSettings {
  double xtol_rel = 1e-6, ftol_rel = 1e-8, ftol_abs = 0.0, xtol_abs = 0.0;
  long maxeval = 0;
};

struct Settings {
  double xtol_rel = 1e-6;  // not <= 1e-8: COBYLA would then run to maxeval
  double ftol_rel = 1e-8, ftol_abs = 0.0, xtol_abs = 0.0;
  long maxeval = 2000;
  double maxtime = 0.0, stopval = -HUGE_VAL;
  double constraint_tol = 1e-6;
  long population = 0;
  double initial_step = 0.0;
  int fd_threads = 1;
  double fd_step = 0.0;
  LocalSettings local;
  std::map<std::string, double> params;  // nlopt_set_param
};

const char* const kParamNames[] = {"inner_maxeval", "verbosity",     "dual_algorithm", "dual_ftol_rel",
                                   "dual_ftol_abs", "dual_xtol_rel", "dual_xtol_abs",  "dual_maxeval"};

[[noreturn]] void badOption(const std::string& name, const std::string& expected, const OptionValue& v) {
  const std::string actual = std::visit([](const auto& x) -> std::string {
    using T = std::decay_t<decltype(x)>;
    if constexpr (std::is_same_v<T, bool>) return x ? "true" : "false";
    else if constexpr (std::is_same_v<T, std::string>) return "\"" + x + "\"";
    else if constexpr (std::is_floating_point_v<T>) return fmt::format("{:g}", x);
    else return std::to_string(x);
  }, v);
  throw SolverOptionError(name, "NLopt option '" + name + "': expected " + expected + ", got " + actual);
}

double number(const std::string& name, const OptionValue& v, double min) {
  double x;
  if (const long* l = std::get_if<long>(&v)) x = double(*l);
  else if (const double* d = std::get_if<double>(&v)) x = *d;
  else badOption(name, "a number", v);
  if (!(x >= min) || std::isnan(x)) badOption(name, fmt::format("a number >= {:g}", min), v);
  return x;
}

long count(const std::string& name, const OptionValue& v, long min) {
  const double x = number(name, v, double(min));
  if (std::floor(x) != x || x > 2e9) badOption(name, "an integer >= " + std::to_string(min), v);
  return long(x);
}

using Setter = std::function<void(Settings&, const std::string&, const OptionValue&)>;

const std::map<std::string, Setter>& setters() {
  auto real = [](double Settings::*field, double min = 0.0) {
    return Setter([=](Settings& s, const std::string& n, const OptionValue& v) { s.*field = number(n, v, min); });
  };
  auto local_real = [](double LocalSettings::*field) {
    return Setter([=](Settings& s, const std::string& n, const OptionValue& v) { s.local.*field = number(n, v, 0.0); });
  };
  static const std::map<std::string, Setter> table = {
      {"xtol_rel", real(&Settings::xtol_rel)},
      {"ftol_rel", real(&Settings::ftol_rel)},
      {"ftol_abs", real(&Settings::ftol_abs)},
      {"xtol_abs", real(&Settings::xtol_abs)},
      {"maxtime", real(&Settings::maxtime)},
      {"stopval", real(&Settings::stopval, -HUGE_VAL)},
      {"constraint_tol", real(&Settings::constraint_tol)},
      {"initial_step", real(&Settings::initial_step)},
      {"maxeval", [](Settings& s, const std::string& n, const OptionValue& v) { s.maxeval = count(n, v, 0); }},
      {"population", [](Settings& s, const std::string& n, const OptionValue& v) { s.population = count(n, v, 0); }},
      {"fd_threads", [](Settings& s, const std::string& n, const OptionValue& v) { s.fd_threads = int(count(n, v, 1)); }},
      {"fd_step", real(&Settings::fd_step)},
      {"local.xtol_rel", local_real(&LocalSettings::xtol_rel)},
      {"local.ftol_rel", local_real(&LocalSettings::ftol_rel)},
      {"local.ftol_abs", local_real(&LocalSettings::ftol_abs)},
      {"local.xtol_abs", local_real(&LocalSettings::xtol_abs)},
      {"local.maxeval", [](Settings& s, const std::string& n, const OptionValue& v) { s.local.maxeval = count(n, v, 0); }},
  };
  return table;
}

Settings parseSettings(const SolverSpec& spec) {
  Settings s;
  s.constraint_tol = spec.max_violation;
  for (const auto& [name, value] : spec.options) {
    if (const auto it = setters().find(name); it != setters().end()) {
      it->second(s, name, value);
    } else if (std::find(std::begin(kParamNames), std::end(kParamNames), name) != std::end(kParamNames)) {
      s.params[name] = number(name, value, -HUGE_VAL);
    } else {
      std::string valid;
      for (const auto& entry : setters()) valid += entry.first + ", ";
      for (const char* p : kParamNames) valid += std::string(p) + ", ";
      throw SolverOptionError(name, "unknown NLopt option '" + name + "'; valid: " +
                                  valid.substr(0, valid.size() - 2));
    }
  }
  return s;
}

// --------------------------------------------------------------------------------- constraints

// One NLopt constraint c = sign * (g[index] - offset): <= 0 for inequalities, = 0 for equalities.
struct Row {
  Eigen::Index index;
  double sign;
  double offset;
};

struct Rows {
  std::vector<Row> inequalities, equalities;
};

Rows constraintRows(const ProblemBounds& b) {
  Rows rows;
  for (Eigen::Index j = 0; j < b.g_lo.size(); ++j) {
    if (b.g_lo[j] == b.g_hi[j]) {
      rows.equalities.push_back({j, 1.0, b.g_lo[j]});
      continue;
    }
    if (std::isfinite(b.g_hi[j])) rows.inequalities.push_back({j, 1.0, b.g_hi[j]});
    if (std::isfinite(b.g_lo[j])) rows.inequalities.push_back({j, -1.0, b.g_lo[j]});
  }
  return rows;
}

// Empty when the algorithm(s) can take this problem; else why not, with a way out.
std::string capabilityError(const Algorithms& algs, const Rows& rows, const ProblemBounds& b) {
  const std::string main = nameOf(algs.main);
  if (needsLocal(algs.main) && !algs.local) {
    return main + " needs a local optimizer, e.g. nlopt:" + main + ":LD_LBFGS or nlopt:" + main + ":LN_BOBYQA";
  }
  if (algs.local && !isAuglag(algs.main) && !isMlsl(algs.main)) {
    return main + " does not use a local optimizer; only AUGLAG* and *MLSL* algorithms do";
  }
  const size_t ni = rows.inequalities.size(), ne = rows.equalities.size();
  const std::string counts = "the problem has " + std::to_string(ni) + " inequality and " +
                             std::to_string(ne) + " equality constraint(s)";
  if ((ni > 0 && !takesInequalities(algs.main)) || (ne > 0 && !takesEqualities(algs.main))) {
    return "NLopt algorithm " + main + " cannot handle " + (ni > 0 && !takesInequalities(algs.main) ? "" : "equality ") +
           "nonlinear constraints (" + counts + "); use one that can (LD_SLSQP, LN_COBYLA, GN_ISRES; "
           "LD_MMA/LD_CCSAQ for inequalities only) or the augmented Lagrangian, e.g. nlopt:AUGLAG:" +
           (algs.local ? nameOf(*algs.local) : main);
  }
  if (isAuglagEq(algs.main) && algs.local && ni > 0 && !takesInequalities(*algs.local)) {
    return main + " leaves the inequalities to its local optimizer, and " + nameOf(*algs.local) +
           " cannot handle them (" + counts + "); use AUGLAG instead";
  }
  if (isGlobal(algs.main) && !(b.x_lo.allFinite() && b.x_hi.allFinite())) {
    return "global NLopt algorithm " + main + " needs finite bounds on every variable";
  }
  return {};
}

// ------------------------------------------------------------------------------------ the run

// State shared with NLopt's C callbacks. Callbacks never let an exception escape: it is stored,
// NLopt is told to stop, and every later callback returns at once; solveWithNlopt rethrows.
struct Run {
  Run(const NlpProblem& p, const ProblemBounds& b, const Rows& r, double t, const ProgressCallback& cb,
      Clock::time_point s, std::vector<HistoryEntry>& h)
      : problem(p), bounds(b), rows(r), tol(t), progress(cb), start(s), history(h) {}

  const NlpProblem& problem;
  ProblemBounds bounds;
  Rows rows;
  double tol;
  const ProgressCallback& progress;
  Clock::time_point start;
  std::vector<HistoryEntry>& history;
  EvaluationCache cache{problem};
  nlopt_opt opt = nullptr;
  std::exception_ptr error;
  bool stopped_by_user = false;
  bool finished = false;    // NLopt returned; evaluations now are ours
  bool broke_down = false;  // NLopt asked for a non-finite x
  long failed = 0;
  std::string first_failure;  // why the first failed evaluation failed, for the message
  std::optional<Eigen::VectorXd> best_x;  // best feasible point seen
  double best_f = HUGE_VAL, best_violation = 0.0;

  // The evaluation at x, or nullptr when the model failed there. A non-finite x means the
  // algorithm broke down (gradient methods do after +inf values): the model never sees it.
  const NlpEvaluation* at(const double* x, bool gradients) {
    if (!std::all_of(x, x + bounds.x_lo.size(), [](double v) { return std::isfinite(v); })) {
      if (!finished) nlopt_force_stop(opt);
      broke_down = true;
      return nullptr;
    }
    const NlpEvaluation& e = cache.get(x, gradients);
    if (cache.lastWasMiss()) record(e);
    return e.ok ? &e : nullptr;
  }

  void record(const NlpEvaluation& e) {
    const double violation = bounds.violation(cache.cachedX(), e);
    if (!e.ok && failed++ == 0) first_failure = e.error;
    if (e.ok && violation <= tol && (!best_x || e.objective < best_f)) {
      best_x = cache.cachedX(), best_f = e.objective, best_violation = violation;
    }
    const bool any = best_x.has_value();
    history.push_back({int(cache.evaluations()), any ? best_f : (e.ok ? e.objective : HUGE_VAL),
                       any ? best_violation : violation,
                       modelEvaluations(problem, cache.evaluations()), secondsSince(start)});
    if (progress && !finished && !progress(history.back())) {
      stopped_by_user = true;
      nlopt_force_stop(opt);
    }
  }

  template <class Body>
  void guard(Body&& body) noexcept {
    if (error) return;
    try {
      body();
    } catch (...) {
      error = std::current_exception();
      nlopt_force_stop(opt);
    }
  }
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  Run& run = *static_cast<Run*>(data);
  double f = HUGE_VAL;  // also what NLopt sees after a failure or a stored exception
  if (grad) std::fill(grad, grad + n, 0.0);
  run.guard([&] {
    const NlpEvaluation* e = run.at(x, grad != nullptr);
    if (!e) return;
    f = e->objective;
    if (grad) std::copy(e->gradient.data(), e->gradient.data() + n, grad);
  });
  return f;
}

template <bool Equalities>
void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  Run& run = *static_cast<Run*>(data);
  std::fill(result, result + m, HUGE_VAL);
  if (grad) std::fill(grad, grad + size_t(m) * n, 0.0);
  run.guard([&] {
    const NlpEvaluation* e = run.at(x, grad != nullptr);
    if (!e) return;
    const std::vector<Row>& rows = Equalities ? run.rows.equalities : run.rows.inequalities;
    for (unsigned r = 0; r < m; ++r) {
      const Row& row = rows[r];
      result[r] = row.sign * (e->constraints[row.index] - row.offset);
      if (!grad) continue;
      for (unsigned j = 0; j < n; ++j) grad[size_t(r) * n + j] = row.sign * e->jacobian(row.index, j);
    }
  });
}

// --------------------------------------------------------------------------------- configuring

using OptHandle = std::unique_ptr<nlopt_opt_s, decltype(&nlopt_destroy)>;

OptHandle create(nlopt_algorithm a, int n) {
  OptHandle opt(nlopt_create(a, unsigned(n)), &nlopt_destroy);
  if (!opt) throw std::runtime_error("nlopt_create failed for " + nameOf(a));
  return opt;
}

void check(nlopt_opt opt, nlopt_result r, const std::string& what) {
  if (r >= 0) return;
  const char* detail = nlopt_get_errmsg(opt);
  throw std::invalid_argument("NLopt refused " + what + ": " + nlopt_result_to_string(r) +
                              (detail ? std::string(" (") + detail + ")" : std::string()));
}

void setStopping(nlopt_opt opt, double xtol_rel, double ftol_rel, double ftol_abs, double xtol_abs,
                 long maxeval) {
  check(opt, nlopt_set_xtol_rel(opt, xtol_rel), "xtol_rel");
  check(opt, nlopt_set_ftol_rel(opt, ftol_rel), "ftol_rel");
  check(opt, nlopt_set_ftol_abs(opt, ftol_abs), "ftol_abs");
  check(opt, nlopt_set_xtol_abs1(opt, xtol_abs), "xtol_abs");
  check(opt, nlopt_set_maxeval(opt, int(maxeval)), "maxeval");
}

void configure(nlopt_opt opt, const Algorithms& algs, const Settings& s, Run& run) {
  const int n = int(run.bounds.x_lo.size());
  check(opt, nlopt_set_lower_bounds(opt, run.bounds.x_lo.data()), "the lower bounds");
  check(opt, nlopt_set_upper_bounds(opt, run.bounds.x_hi.data()), "the upper bounds");
  check(opt, nlopt_set_min_objective(opt, objective, &run), "the objective");
  const std::vector<Row>& ineq = run.rows.inequalities;
  const std::vector<Row>& eq = run.rows.equalities;
  if (!ineq.empty()) {
    const std::vector<double> tol(ineq.size(), s.constraint_tol);
    check(opt, nlopt_add_inequality_mconstraint(opt, unsigned(ineq.size()), constraints<false>, &run, tol.data()),
          "the inequality constraints");
  }
  if (!eq.empty()) {
    const std::vector<double> tol(eq.size(), s.constraint_tol);
    check(opt, nlopt_add_equality_mconstraint(opt, unsigned(eq.size()), constraints<true>, &run, tol.data()),
          "the equality constraints");
  }
  setStopping(opt, s.xtol_rel, s.ftol_rel, s.ftol_abs, s.xtol_abs, s.maxeval);
  check(opt, nlopt_set_maxtime(opt, s.maxtime), "maxtime");
  check(opt, nlopt_set_stopval(opt, s.stopval), "stopval");
  if (s.population > 0) check(opt, nlopt_set_population(opt, unsigned(s.population)), "population");
  if (s.initial_step > 0) check(opt, nlopt_set_initial_step1(opt, s.initial_step), "initial_step");
  for (const auto& [name, value] : s.params) check(opt, nlopt_set_param(opt, name.c_str(), value), name);
  if (algs.local) {
    OptHandle local = create(*algs.local, n);
    setStopping(local.get(), s.local.xtol_rel, s.local.ftol_rel, s.local.ftol_abs, s.local.xtol_abs,
                s.local.maxeval);
    check(opt, nlopt_set_local_optimizer(opt, local.get()), "the local optimizer");  // copies it
  }
}

// ------------------------------------------------------------------------------------- result

struct Outcome {
  Eigen::VectorXd x;
  double objective = std::numeric_limits<double>::quiet_NaN();
  double violation = kInfinity;
  bool ok = false;
  bool replaced_infeasible = false;  // the algorithm's point was infeasible; best feasible used
};

// The algorithm's final point, or the best feasible one seen if that is better. NLopt usually
// returns an evaluated point (the last one or its best, which is normally ours too), so the extra
// evaluation below is rare; when it happens it is recorded like any other.
Outcome chooseOutcome(Run& run, const Eigen::VectorXd& x, bool evaluate_final) {
  Outcome out;
  // After a breakdown NLopt's x may be NaN; the last point really evaluated says more.
  out.x = x.allFinite() || run.cache.evaluations() == 0 ? x : run.cache.cachedX();
  if (run.best_x && *run.best_x == x) {
    out.ok = true, out.objective = run.best_f, out.violation = run.best_violation;
  } else if (evaluate_final) {
    run.finished = true;  // no progress callback for this one: NLopt is done
    const NlpEvaluation* e = run.at(x.data(), false);
    out.ok = e != nullptr;
    if (e) out.objective = e->objective, out.violation = run.bounds.violation(x, *e);
  }
  const bool final_feasible = out.violation <= run.tol;
  if (run.best_x && (!final_feasible || run.best_f < out.objective)) {
    out = {*run.best_x, run.best_f, run.best_violation, true, !final_feasible};
  }
  return out;
}

SolveStatus classify(nlopt_result r, const Outcome& out, const Run& run) {
  const bool feasible = out.violation <= run.tol;
  if (run.broke_down && !feasible) return run.failed > 0 ? SolveStatus::EvaluationFailed : SolveStatus::SolverError;
  SolveStatus status = SolveStatus::SolverError;
  switch (r) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      status = !feasible ? SolveStatus::Infeasible
                         : (out.replaced_infeasible ? SolveStatus::Feasible : SolveStatus::Solved);
      break;
    case NLOPT_MAXEVAL_REACHED:
    case NLOPT_MAXTIME_REACHED:
    case NLOPT_FORCED_STOP:  // progress callback or breakdown; a stored exception is rethrown earlier
      status = feasible ? SolveStatus::Feasible : SolveStatus::MaxIterations;
      break;
    case NLOPT_ROUNDOFF_LIMITED:
      status = feasible ? (out.replaced_infeasible ? SolveStatus::Feasible : SolveStatus::Solved)
                        : SolveStatus::SolverError;
      break;
    case NLOPT_INVALID_ARGS: return SolveStatus::InvalidProblem;
    default: break;
  }
  return !feasible && !out.ok ? SolveStatus::EvaluationFailed : status;
}

bool needsCxxBuild(nlopt_algorithm a) {
  return a == NLOPT_GD_STOGO || a == NLOPT_GD_STOGO_RAND || a == NLOPT_GN_AGS;
}

std::string describe(nlopt_result r, nlopt_opt opt, const Run& run, const Outcome& out) {
  std::string text = std::string("NLopt: ") + nlopt_result_to_string(r);
  const char* detail = nlopt_get_errmsg(opt);
  if (detail && *detail) text += std::string(" (") + detail + ")";
  if (r == NLOPT_INVALID_ARGS && needsCxxBuild(nlopt_get_algorithm(opt))) {
    text += " (StoGO and AGS exist only in NLopt's C++ build, libnlopt_cxx, which this one may not be)";
  }
  if (run.stopped_by_user) text += " (stopped by the progress callback)";
  if (run.broke_down) text += " (stopped: the algorithm produced a non-finite x)";
  if (out.replaced_infeasible) text += "; its final point was infeasible, returning the best feasible point seen";
  if (run.failed > 0) text += "; " + std::to_string(run.failed) + " evaluation(s) failed, the first: " + run.first_failure;
  return text;
}

SolveResult nloptInvalid(SolveResult result, const std::string& why) {
  result.status = SolveStatus::InvalidProblem;
  result.message = "NLopt: " + why;
  return result;
}

Eigen::VectorXd clippedStart(const NlpProblem& problem, const ProblemBounds& b) {
  // NLopt rejects a start outside the bounds (NLOPT_INVALID_ARGS).
  return problem.startPoint().cwiseMax(b.x_lo).cwiseMin(b.x_hi);
}

}  // namespace

std::vector<std::string> nloptAlgorithmNames() {
  std::vector<std::string> names;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) names.push_back(nameOf(nlopt_algorithm(a)));
  return names;
}

bool nloptTakesEqualities(const std::string& name) {
  const Algorithms algs = parseName(name);
  return takesEqualities(algs.main);
}

void validateNloptSpec(const SolverSpec& spec) {
  parseName(spec.name);
  parseSettings(spec);
}

SolveResult solveWithNlopt(const NlpProblem& problem, const SolverSpec& spec,
                           const ProgressCallback& progress) {
  const Clock::time_point start = Clock::now();
  SolveResult result;
  result.optimizer = spec.name;
  const Algorithms algs = parseName(spec.name);  // an unknown name throws, as solve() promises
  if (const std::string error = checkProblem(problem); !error.empty()) return nloptInvalid(result, error);
  const ProblemBounds bounds = ProblemBounds::of(problem);
  Eigen::VectorXd x = clippedStart(problem, bounds);
  result.x = x;
  Settings settings;
  try {
    settings = parseSettings(spec);
  } catch (const std::invalid_argument& e) {
    return nloptInvalid(result, e.what());
  }
  const Rows rows = constraintRows(bounds);
  if (const std::string error = capabilityError(algs, rows, bounds); !error.empty()) return nloptInvalid(result, error);

  const std::shared_ptr<const NlpProblem> used = withGradients(problem, {settings.fd_threads, settings.fd_step});
  Run run(*used, bounds, rows, spec.max_violation, progress, start, result.history);
  OptHandle opt = create(algs.main, problem.numVariables());
  run.opt = opt.get();
  try {
    configure(opt.get(), algs, settings, run);
  } catch (const std::invalid_argument& e) {
    return nloptInvalid(result, e.what());
  }

  nlopt_srand(spec.seed);  // stochastic algorithms (ISRES, CRS, MLSL, ESCH) become repeatable
  double f = HUGE_VAL;
  const nlopt_result r = nlopt_optimize(opt.get(), x.data(), &f);
  if (run.error) std::rethrow_exception(run.error);

  // After INVALID_ARGS and the like NLopt's x means nothing; don't spend an evaluation on it.
  const bool meaningful = r > 0 || r == NLOPT_ROUNDOFF_LIMITED || r == NLOPT_FORCED_STOP;
  const Outcome out = chooseOutcome(run, x, meaningful);
  result.status = classify(r, out, run);
  result.message = describe(r, opt.get(), run, out);
  result.x = out.x;
  result.objective = out.objective;
  result.max_violation = out.violation;
  result.iterations = int(run.cache.evaluations());
  result.evaluations = modelEvaluations(*used, run.cache.evaluations());
  result.gradient_evaluations = run.cache.gradientEvaluations();
  result.wall_time_s = secondsSince(start);
  return result;
}

}  // namespace flexplan
