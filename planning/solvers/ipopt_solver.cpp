#include "planning/solvers/ipopt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

#include "planning/nlp/nlp_tools.hpp"
#include "planning/nlp/forwarding_problem.hpp"

namespace flexplan {
namespace {

// Only these two: Ipopt::Index and Eigen::Index must never meet unqualified.
using Ipopt::Index;
using Ipopt::Number;
using Clock = std::chrono::steady_clock;

constexpr const char* kFdThreads = "fd_threads";  // ours, not Ipopt's
constexpr const char* kFdStep = "fd_step";        // ours: relative finite-difference step

// Ipopt treats |bound| >= 1e19 as absent; clamping keeps infinities out of its arithmetic.
double toIpoptBound(double v) { return std::clamp(v, -1e20, 1e20); }

const char* statusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown Ipopt status";
}

// ------------------------------------------------------------------------------------ options

bool isIntegral(double v) {
  return std::isfinite(v) && std::floor(v) == v && std::abs(v) <= std::numeric_limits<Index>::max();
}

// Ipopt's setters are typed; a YAML "tol: 1" arrives as long, "max_iter: 100.0" as double, so
// the other numeric setter is tried before giving up.
bool setOption(Ipopt::OptionsList& list, const std::string& name, const OptionValue& value) {
  if (const bool* b = std::get_if<bool>(&value)) return list.SetStringValue(name, *b ? "yes" : "no");
  if (const long* l = std::get_if<long>(&value)) {
    if (std::abs(*l) <= std::numeric_limits<Index>::max() && list.SetIntegerValue(name, Index(*l))) return true;
    return list.SetNumericValue(name, Number(*l));
  }
  if (const double* d = std::get_if<double>(&value)) {
    if (list.SetNumericValue(name, *d)) return true;
    return isIntegral(*d) && list.SetIntegerValue(name, Index(*d));
  }
  return list.SetStringValue(name, std::get<std::string>(value));
}

std::string describe(const OptionValue& value) {
  return std::visit([](const auto& v) -> std::string {
    using T = std::decay_t<decltype(v)>;
    if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
    else if constexpr (std::is_same_v<T, std::string>) return "\"" + v + "\"";
    else return std::to_string(v);
  }, value);
}

double parseFdStep(const OptionMap& options) {
  const auto it = options.find(kFdStep);
  if (it == options.end()) return 0.0;
  const double* step = std::get_if<double>(&it->second);
  if (!step || !(*step > 0.0 && *step < 1.0)) {
    throw SolverOptionError(kFdStep, std::string("Ipopt option '") + kFdStep +
                                "': expected a number in (0, 1), got " + describe(it->second));
  }
  return *step;
}

int parseFdThreads(const OptionMap& options) {
  const auto it = options.find(kFdThreads);
  if (it == options.end()) return 1;
  const long* threads = std::get_if<long>(&it->second);
  if (!threads || *threads < 1) {
    throw SolverOptionError(kFdThreads, std::string("Ipopt option '") + kFdThreads +
                                "': expected an integer >= 1, got " + describe(it->second));
  }
  return int(*threads);
}

// Our defaults first, then the user's options (which may override them). Throws
// std::invalid_argument naming the first rejected option.
void applyOptions(Ipopt::OptionsList& list, const SolverSpec& spec) {
  list.SetStringValue("hessian_approximation", "limited-memory");
  list.SetIntegerValue("print_level", 0);
  list.SetStringValue("sb", "yes");
  if (spec.max_violation > 0.0) list.SetNumericValue("constr_viol_tol", spec.max_violation);
  for (const auto& [name, value] : spec.options) {
    if (name == kFdThreads || name == kFdStep) continue;
    if (!setOption(list, name, value)) {
      throw SolverOptionError(name, "Ipopt rejected option '" + name + "' = " + describe(value) +
                                  " (unknown name, wrong type or value out of range)");
    }
  }
  parseFdThreads(spec.options);
  parseFdStep(spec.options);
}

// Without a console journal Ipopt prints nothing at all (not even its complaints about rejected
// options, which we report ourselves); one is added only when the user asks for output.
void addConsoleIfWanted(Ipopt::IpoptApplication& app) {
  Index level = 0;
  app.Options()->GetIntegerValue("print_level", level, "");
  if (level > 0) app.Jnlst()->AddFileJournal("console", "stdout", Ipopt::J_ITERSUMMARY);
}

// ---------------------------------------------------------------------------------------- TNLP

struct FinalPoint {
  bool set = false;
  Eigen::VectorXd x;
  double objective = std::numeric_limits<double>::quiet_NaN();
  double violation = kInfinity;
};

// Bridges Ipopt's separate f/g/∇f/∂g callbacks to one cached evaluate() per x. Every callback body
// runs inside guard(): an exception is stored, the callback reports failure, and all later
// callbacks fail at once so Ipopt winds down; solveWithIpopt rethrows it after OptimizeTNLP.
class Tnlp final : public Ipopt::TNLP {
 public:
  Tnlp(const NlpProblem& problem, const ProgressCallback& progress, Clock::time_point start,
       std::vector<HistoryEntry>& history)
      : problem_(problem), bounds_(ProblemBounds::of(problem)), start_x_(problem.startPoint()),
        cache_(problem), progress_(progress), start_(start), history_(history) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = Index(bounds_.x_lo.size());
    m = Index(bounds_.g_lo.size());
    nnz_jac_g = n * m;  // dense
    nnz_h_lag = 0;      // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) x_l[i] = toIpoptBound(bounds_.x_lo[i]), x_u[i] = toIpoptBound(bounds_.x_hi[i]);
    for (Index j = 0; j < m; ++j) g_l[j] = toIpoptBound(bounds_.g_lo[j]), g_u[j] = toIpoptBound(bounds_.g_hi[j]);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_z || init_lambda) return false;  // no multipliers to offer (warm start is off by default)
    if (init_x) std::copy(start_x_.data(), start_x_.data() + n, x);
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    return guard([&] {
      const NlpEvaluation* e = at(x, false);
      if (e) obj_value = e->objective;
      return e != nullptr;
    });
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    return guard([&] {
      const NlpEvaluation* e = at(x, true);
      if (e) std::copy(e->gradient.data(), e->gradient.data() + n, grad_f);
      return e != nullptr;
    });
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    return guard([&] {
      const NlpEvaluation* e = at(x, false);
      if (e) std::copy(e->constraints.data(), e->constraints.data() + m, g);
      return e != nullptr;
    });
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    return guard([&] {
      if (!values) return denseStructure(n, m, iRow, jCol);
      const NlpEvaluation* e = at(x, true);
      if (!e) return false;
      for (Index i = 0, k = 0; i < m; ++i) {
        for (Index j = 0; j < n; ++j) values[k++] = e->jacobian(i, j);
      }
      return true;
    });
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*,
                         Index m, const Number* g, const Number*, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    guard([&] {
      final_.set = true;
      final_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
      // Ipopt's obj_value and g are its last good ones; after model failures they may belong to
      // another point, so then x is looked up (or evaluated once more) instead.
      const NlpEvaluation* cached = cache_.find(x);
      if (!cached && failed_evaluations_ > 0) {
        at(x, false);  // counted (and a failure tallied) like any other evaluation
        cached = cache_.find(x);
      }
      NlpEvaluation values;
      if (cached) {
        values = *cached;
      } else {
        values.objective = obj_value;
        values.constraints = Eigen::Map<const Eigen::VectorXd>(g, m);
      }
      values.ok = values.ok && std::isfinite(values.objective) && values.constraints.allFinite();
      final_.objective = values.ok ? values.objective : std::numeric_limits<double>::quiet_NaN();
      final_.violation = bounds_.violation(final_.x, values);
      return true;
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj_value, Number inf_pr,
                             Number, Number, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return guard([&] {
      history_.push_back({int(iter), obj_value, inf_pr, evaluations(), secondsSince(start_)});
      if (progress_ && !progress_(history_.back())) stopped_by_user_ = true;
      return !stopped_by_user_;
    });
  }

  std::exception_ptr error() const { return error_; }
  const FinalPoint& finalPoint() const { return final_; }
  const FinalPoint& bestFeasiblePoint() const { return best_; }
  void setFeasibilityTolerance(double tol) { feasibility_tol_ = tol; }
  bool stoppedByUser() const { return stopped_by_user_; }
  long failedEvaluations() const { return failed_evaluations_; }
  const std::string& firstFailure() const { return first_failure_; }
  long evaluations() const { return modelEvaluations(problem_, cache_.evaluations()); }
  long gradientEvaluations() const { return cache_.gradientEvaluations(); }

 private:
  template <class Body>
  bool guard(Body&& body) noexcept {
    if (error_) return false;
    try {
      return body();
    } catch (...) {
      error_ = std::current_exception();
      return false;
    }
  }

  // The evaluation at x, or nullptr when the model failed there (Ipopt then cuts its step).
  const NlpEvaluation* at(const Number* x, bool gradients) {
    const NlpEvaluation& e = cache_.get(x, gradients);
    if (!e.ok && cache_.lastWasMiss() && failed_evaluations_++ == 0) first_failure_ = e.error;
    if (e.ok && cache_.lastWasMiss()) rememberIfBest(x, e);
    return e.ok ? &e : nullptr;
  }

  // Ipopt's iterates are not monotone in f; a budget stop keeps the best feasible point seen.
  void rememberIfBest(const Number* x, const NlpEvaluation& e) {
    const Eigen::Map<const Eigen::VectorXd> xv(x, bounds_.x_lo.size());
    const double violation = bounds_.violation(xv, e);
    if (violation > feasibility_tol_ || !std::isfinite(e.objective)) return;
    if (best_.set && e.objective >= best_.objective) return;
    best_ = {true, xv, e.objective, violation};
  }

  static bool denseStructure(Index n, Index m, Index* iRow, Index* jCol) {
    for (Index i = 0, k = 0; i < m; ++i) {
      for (Index j = 0; j < n; ++j, ++k) iRow[k] = i, jCol[k] = j;
    }
    return true;
  }

  const NlpProblem& problem_;
  ProblemBounds bounds_;
  Eigen::VectorXd start_x_;
  EvaluationCache cache_;
  const ProgressCallback& progress_;
  Clock::time_point start_;
  std::vector<HistoryEntry>& history_;
  FinalPoint final_;
  FinalPoint best_;
  double feasibility_tol_ = 1e-6;
  std::exception_ptr error_;
  bool stopped_by_user_ = false;
  long failed_evaluations_ = 0;
  std::string first_failure_;  // why the first failed evaluation failed, for the message
};

// ------------------------------------------------------------------------------------- result

// A stop before convergence: Feasible when the final point is, MaxIterations otherwise.
SolveStatus budgetStatus(const FinalPoint& final, double tol) {
  return final.set && final.violation <= tol ? SolveStatus::Feasible : SolveStatus::MaxIterations;
}

SolveStatus classify(Ipopt::ApplicationReturnStatus status, const Tnlp& tnlp, double tol) {
  const FinalPoint& final = tnlp.finalPoint();
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      return final.set && final.violation <= tol ? SolveStatus::Solved : SolveStatus::Infeasible;
    case Ipopt::Infeasible_Problem_Detected: return SolveStatus::Infeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
    case Ipopt::User_Requested_Stop: return budgetStatus(final, tol);
    case Ipopt::Invalid_Number_Detected: return SolveStatus::EvaluationFailed;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Invalid_Problem_Definition:
    case Ipopt::Invalid_Option: return SolveStatus::InvalidProblem;
    default:
      // Restoration failures and the like right after model failures are the model's doing.
      return tnlp.failedEvaluations() > 0 && !(final.set && std::isfinite(final.objective))
                 ? SolveStatus::EvaluationFailed
                 : SolveStatus::SolverError;
  }
}

std::string message(Ipopt::ApplicationReturnStatus status, SolveStatus ours, const Tnlp& tnlp, double tol) {
  std::string text = std::string("Ipopt: ") + statusName(status);
  if (tnlp.stoppedByUser()) text += " (stopped by the progress callback)";
  if (ours == SolveStatus::Infeasible && status != Ipopt::Infeasible_Problem_Detected) {
    text += "; but the final point violates the constraints by " +
            std::to_string(tnlp.finalPoint().violation) + " > " + std::to_string(tol);
  }
  if (tnlp.failedEvaluations() > 0) {
    text += "; " + std::to_string(tnlp.failedEvaluations()) + " evaluation(s) failed, the first: " + tnlp.firstFailure();
  }
  return text;
}

SolveResult ipoptInvalid(SolveResult result, const std::string& why) {
  result.status = SolveStatus::InvalidProblem;
  result.message = "Ipopt: " + why;
  return result;
}

}  // namespace

void validateIpoptOptions(const OptionMap& options) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  SolverSpec spec;
  spec.options = options;
  applyOptions(*app->Options(), spec);
}

namespace {

// ---------------------------------------------------------------------------------------------
// Ipopt's turns. Ipopt 3.11 calls MUMPS, which is not thread-safe (Ipopt serializes MUMPS
// itself only from 3.14 on), so concurrent solves in one process (parallel sweeps, Python
// threads) take turns: a solve holds the turn while Ipopt runs and, when its evaluations run on
// the solving thread, gives it back for each model evaluation, so Ipopt and MUMPS run in one
// solve at a time while the simulations of all solves overlap. A flag and not a mutex: the turn
// is not tied to a thread.

class IpoptTurn {
 public:
  void take() {
    std::unique_lock<std::mutex> lock(mutex_);
    free_.wait(lock, [this] { return !taken_; });
    taken_ = true;
  }
  void give() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      taken_ = false;
    }
    free_.notify_one();
  }

 private:
  std::mutex mutex_;
  std::condition_variable free_;
  bool taken_ = false;
};

IpoptTurn& ipoptTurn() {
  static IpoptTurn turn;
  return turn;
}

/// Forwards everything to `inner`; evaluate() runs without the Ipopt turn. Only for evaluations
/// on the solving thread, one point at a time (exact gradients, or fd_threads = 1).
class TurnGivingProblem final : public ForwardingProblem {
 public:
  explicit TurnGivingProblem(const NlpProblem& inner) : ForwardingProblem(inner) {}
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    ipoptTurn().give();
    struct Retake {
      ~Retake() { ipoptTurn().take(); }  // also when evaluate() throws: Ipopt resumes holding it
    } retake;
    inner().evaluate(x, want_gradients, out);
  }
};

/// Holds the turn for its lifetime.
struct HeldTurn {
  HeldTurn() { ipoptTurn().take(); }
  ~HeldTurn() { ipoptTurn().give(); }
  HeldTurn(const HeldTurn&) = delete;
  HeldTurn& operator=(const HeldTurn&) = delete;
};

}  // namespace

SolveResult solveWithIpopt(const NlpProblem& problem, const SolverSpec& spec,
                           const ProgressCallback& progress) {
  const Clock::time_point start = Clock::now();
  SolveResult result;
  result.optimizer = spec.name.empty() ? "ipopt" : spec.name;
  if (const std::string error = checkProblem(problem); !error.empty()) return ipoptInvalid(result, error);
  result.x = problem.startPoint();

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  FiniteDifferenceOptions fd;
  try {
    applyOptions(*app->Options(), spec);
    fd.threads = parseFdThreads(spec.options);
    fd.relative_step = parseFdStep(spec.options);
  } catch (const std::invalid_argument& e) {
    return ipoptInvalid(result, e.what());
  }
  addConsoleIfWanted(*app);
  // "" skips the options file: an ipopt.opt in the working directory would override ours.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return ipoptInvalid(result, "initialization failed");

  // Evaluations on this thread give the turn back while the model runs; parallel finite
  // differences evaluate on other threads, so then the solve keeps it throughout.
  const bool single_thread_evaluations = problem.providesGradients() || fd.threads == 1;
  const TurnGivingProblem turn_giving(problem);
  const NlpProblem& evaluated = single_thread_evaluations ? static_cast<const NlpProblem&>(turn_giving) : problem;
  const std::shared_ptr<const NlpProblem> used = withGradients(evaluated, fd);
  Ipopt::SmartPtr<Tnlp> tnlp = new Tnlp(*used, progress, start, result.history);
  tnlp->setFeasibilityTolerance(spec.max_violation);
  Ipopt::ApplicationReturnStatus status;
  {
    const HeldTurn turn;
    status = app->OptimizeTNLP(GetRawPtr(tnlp));
  }
  if (tnlp->error()) std::rethrow_exception(tnlp->error());

  const FinalPoint& final = tnlp->finalPoint();
  result.status = classify(status, *tnlp, spec.max_violation);
  result.message = message(status, result.status, *tnlp, spec.max_violation);
  if (final.set) {
    result.x = final.x;
    result.objective = final.objective;
    result.max_violation = final.violation;
  }
  const FinalPoint& best = tnlp->bestFeasiblePoint();
  const bool final_worse = !final.set || final.violation > spec.max_violation ||
                           !(final.objective <= best.objective);
  if (result.status != SolveStatus::Solved && best.set && final_worse) {
    result.x = best.x;
    result.objective = best.objective;
    result.max_violation = best.violation;
    result.status = SolveStatus::Feasible;
    result.message += "; returned the best feasible point evaluated";
  }
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
  result.iterations = IsValid(stats) ? int(stats->IterationCount()) : int(result.history.size());
  result.evaluations = tnlp->evaluations();
  result.gradient_evaluations = tnlp->gradientEvaluations();
  result.wall_time_s = secondsSince(start);
  return result;
}

}  // namespace flexplan
