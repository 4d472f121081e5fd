#pragma once
// The one NLP contract every solver takes (pagmo's problem, ifopt's shape):
//   minimize f(x)  subject to  x_lo <= x <= x_hi,  g_lo <= g(x) <= g_hi,   x ∈ R^n, g ∈ R^m.
// One evaluate() call at x yields f and all of g (one simulation serves both) and, when asked and
// available, ∇f (n) and the Jacobian ∂g/∂x (m x n, dense). Optional abilities are detected.
#include <chrono>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace flexplan {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct NlpEvaluation {
  double objective = 0.0;
  Eigen::VectorXd constraints;   ///< m
  bool has_gradients = false;    ///< gradient and jacobian below are filled
  Eigen::VectorXd gradient;      ///< n
  Eigen::MatrixXd jacobian;      ///< m x n
  bool ok = true;                ///< false: the model could not be evaluated at x (see error)
  std::string error;
};

class NlpProblem {
 public:
  virtual ~NlpProblem() = default;
  virtual std::string name() const = 0;
  virtual int numVariables() const = 0;
  virtual int numConstraints() const = 0;
  virtual Eigen::VectorXd lowerBounds() const = 0;
  virtual Eigen::VectorXd upperBounds() const = 0;
  virtual Eigen::VectorXd startPoint() const = 0;
  virtual Eigen::VectorXd constraintLower() const;   ///< default: all -inf (m)
  virtual Eigen::VectorXd constraintUpper() const;   ///< default: all 0  (m), i.e. g(x) <= 0
  virtual std::vector<std::string> variableNames() const;    ///< default x0, x1, ...
  virtual std::vector<std::string> constraintNames() const;  ///< default g0, g1, ...
  /// True when evaluate(x, true, ...) fills gradients.
  virtual bool providesGradients() const { return false; }
  /// Must be safe to call concurrently from several threads (the GA evaluates in parallel).
  /// Never throws for a bad x: report ok = false with an error message instead.
  virtual void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const = 0;
};

/// Largest bound or constraint violation: max(0, g_lo - g, g - g_hi, x_lo - x, x - x_hi).
/// +inf when eval.ok is false, a value is NaN or eval.constraints has the wrong size.
/// Fetches the bounds on every call; hot loops use ProblemBounds (nlp_tools.hpp) instead.
double maxViolation(const NlpProblem& problem, const Eigen::VectorXd& x, const NlpEvaluation& eval);

enum class SolveStatus {
  Solved,             ///< converged to the requested tolerance, feasible; for a deterministic
                      ///< back-end also first-order stationary (solve()'s KKT check passed)
  Feasible,           ///< stopped by a budget (generations, time) with a feasible best point
  MaxIterations,      ///< budget exhausted without convergence / feasibility
  Infeasible,         ///< solver reports (local) infeasibility, or converged to a point that
                      ///< violates SolverSpec::max_violation
  EvaluationFailed,   ///< the model failed at points the solver could not avoid
  InvalidProblem,     ///< bad options or problem definition
  SolverError,        ///< the back-end failed for another reason
  Stalled,            ///< the back-end reported convergence (its x or f tolerance) at a feasible
                      ///< point that solve()'s KKT check does not confirm stationary
};
const char* toString(SolveStatus status);
/// True for Solved and Feasible. Stalled is not: the point is feasible but not verified to be a
/// (local) optimum, so the run "ran but did not converge" (exit code 1).
bool isSuccess(SolveStatus status);

struct HistoryEntry {
  int iteration = 0;         ///< iteration or generation
  double objective = 0.0;    ///< best (or current, for local solvers) objective
  double violation = 0.0;    ///< its max violation
  long evaluations = 0;      ///< evaluations so far
  double elapsed_s = 0.0;
};

struct SolveResult {
  SolveStatus status = SolveStatus::SolverError;
  std::string message;
  std::string optimizer;
  Eigen::VectorXd x;
  double objective = std::numeric_limits<double>::quiet_NaN();
  double max_violation = std::numeric_limits<double>::quiet_NaN();
  /// Scale-free first-order optimality residual at x (kkt_check.hpp), when solve() checked it:
  /// deterministic back-ends that reported Solved. Empty otherwise, or when x had no derivatives.
  std::optional<double> kkt_residual;
  int iterations = 0;
  /// evaluate() calls on the problem given to solve(), with or without gradients, including the
  /// perturbed points of finite differences: the cost of the run in model evaluations.
  long evaluations = 0;
  /// Gradients (∇f and ∂g/∂x together) delivered to the solver, analytic or by finite differences.
  long gradient_evaluations = 0;
  double wall_time_s = 0.0;
  std::vector<HistoryEntry> history;
};

using OptionValue = std::variant<bool, long, double, std::string>;
using OptionMap = std::map<std::string, OptionValue>;

/// A problem's bounds, fetched once: the NlpProblem accessors build fresh vectors on every call.
struct ProblemBounds {
  Eigen::VectorXd x_lo, x_hi;   ///< n
  Eigen::VectorXd g_lo, g_hi;   ///< m

  static ProblemBounds of(const NlpProblem& problem);
  /// Same value as maxViolation(problem, x, eval).
  double violation(const Eigen::VectorXd& x, const NlpEvaluation& eval) const;
};

}  // namespace flexplan
