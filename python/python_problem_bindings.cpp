// Problems defined in Python (pygmo style) solved by flexplan's optimizers:
//   obj.bounds()            -> (lower, upper), n each                       (required)
//   obj.fitness(x)          -> [f, g_1, ..., g_m]                           (required)
//   obj.constraint_bounds() -> (g_lower, g_upper), m each; default: no constraints (m = 0)
//   obj.gradient(x)         -> ∂[f, g]/∂x: (1 + m) x n, or flat in row order (optional; without
//                              it the solvers use finite differences)
//   obj.start()             -> x0, n (optional; default: the bounds' midpoint, 0 where a bound is
//                              infinite, clipped to the bounds)
//   obj.name                -> str (optional, attribute or method)
// _solve_object() runs one optimizer on it with the GIL released; every fitness/gradient call
// takes the GIL back. An exception raised by a callback is stored, the solver is stopped (the
// failed evaluation and the progress callback both say so) and the run's status becomes
// SolverError with "fitness raised <Type>: <message>"; KeyboardInterrupt is raised again.
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>

#include "bindings.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan::python {
namespace {

/// The numbers of `value` (any sequence / numpy array) as a flat vector.
Eigen::VectorXd flatNumbers(const py::handle& value, const std::string& what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) throw py::type_error(what + ": expected a sequence of numbers");
  Eigen::VectorXd v(a.size());
  for (py::ssize_t i = 0; i < a.size(); ++i) v[i] = a.data()[i];
  return v;
}

std::pair<Eigen::VectorXd, Eigen::VectorXd> boundPair(const py::object& pair,
                                                      const std::string& what) {
  const py::sequence s = pair.cast<py::sequence>();
  if (s.size() != 2) throw py::value_error(what + ": expected (lower, upper)");
  Eigen::VectorXd lo = flatNumbers(s[0], what + "[0]"), hi = flatNumbers(s[1], what + "[1]");
  if (lo.size() != hi.size()) {
    throw py::value_error(what + ": lower has " + std::to_string(lo.size()) + " values, upper " +
                          std::to_string(hi.size()));
  }
  for (Eigen::Index i = 0; i < lo.size(); ++i) {
    if (!(lo[i] <= hi[i]))
      throw py::value_error(what + ": expected lower <= upper at index " + std::to_string(i));
  }
  return {lo, hi};
}

class PythonObjectProblem final : public NlpProblem {
 public:
  /// Reads bounds, constraint bounds, name, start and whether there is a gradient (GIL held).
  explicit PythonObjectProblem(py::object obj) : obj_(std::move(obj)) {
    if (!py::hasattr(obj_, "bounds") || !py::hasattr(obj_, "fitness")) {
      throw py::type_error(
          "problem: expected an object with bounds() and fitness(x) (pygmo style)");
    }
    std::tie(lo_, hi_) = boundPair(obj_.attr("bounds")(), "bounds()");
    if (lo_.size() == 0) throw py::value_error("bounds(): expected at least one variable");
    if (py::hasattr(obj_, "constraint_bounds")) {
      std::tie(g_lo_, g_hi_) = boundPair(obj_.attr("constraint_bounds")(), "constraint_bounds()");
    }
    name_ = nameOf();
    has_gradient_ = py::hasattr(obj_, "gradient") && !obj_.attr("gradient").is_none();
    start_ = py::hasattr(obj_, "start") ? flatNumbers(obj_.attr("start")(), "start()") : midpoint();
    if (start_.size() != lo_.size()) {
      throw py::value_error("start(): expected " + std::to_string(lo_.size()) + " values, got " +
                            std::to_string(start_.size()));
    }
  }

  std::string name() const override { return name_; }
  int numVariables() const override { return static_cast<int>(lo_.size()); }
  int numConstraints() const override { return static_cast<int>(g_lo_.size()); }
  Eigen::VectorXd lowerBounds() const override { return lo_; }
  Eigen::VectorXd upperBounds() const override { return hi_; }
  Eigen::VectorXd startPoint() const override { return start_; }
  Eigen::VectorXd constraintLower() const override { return g_lo_; }
  Eigen::VectorXd constraintUpper() const override { return g_hi_; }
  bool providesGradients() const override { return has_gradient_; }

  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    out.ok = false;
    out.has_gradients = false;
    py::gil_scoped_acquire gil;
    if (failed()) {
      out.error = "stopped: " + message();
      return;
    }
    try {
      const py::array_t<double> px(x.size(), x.data());
      const Eigen::VectorXd f = flatNumbers(obj_.attr("fitness")(px), "fitness(x)");
      const int m = numConstraints(), n = numVariables();
      if (f.size() != 1 + m) {
        throw py::value_error("fitness(x): expected 1 + " + std::to_string(m) +
                              " values (objective, constraints), got " + std::to_string(f.size()));
      }
      out.objective = f[0];
      out.constraints = f.tail(m);
      if (want_gradients && has_gradient_) {
        const Eigen::VectorXd d = flatNumbers(obj_.attr("gradient")(px), "gradient(x)");
        if (d.size() != (1 + m) * n) {
          throw py::value_error("gradient(x): expected (1 + " + std::to_string(m) + ") x " +
                                std::to_string(n) + " values, got " + std::to_string(d.size()));
        }
        const Eigen::Map<
            const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
            D(d.data(), 1 + m, n);
        out.gradient = D.row(0).transpose();
        out.jacobian = D.bottomRows(m);
        out.has_gradients = true;
      }
      out.ok = std::isfinite(out.objective) && out.constraints.allFinite();
      if (!out.ok) out.error = "fitness(x) is not finite";
    } catch (py::error_already_set& e) {
      store(e);
      out.error = message();
    } catch (const std::exception& e) {
      store(std::string(e.what()));
      out.error = message();
    }
  }

  bool failed() const { return failed_.load(); }
  /// "fitness raised ValueError: ...". Read with the GIL held or after the solve.
  std::string message() const {
    std::lock_guard lock(mutex_);
    return message_;
  }
  /// Raises a stored KeyboardInterrupt (GIL held): Ctrl-C is not a run status.
  void rethrowInterrupt() const {
    if (interrupt_) std::rethrow_exception(interrupt_);
  }

 private:
  std::string nameOf() const {
    if (!py::hasattr(obj_, "name"))
      return py::str(obj_.get_type().attr("__name__")).cast<std::string>();
    py::object n = obj_.attr("name");
    if (PyCallable_Check(n.ptr())) n = n();
    return py::str(n).cast<std::string>();
  }
  Eigen::VectorXd midpoint() const {
    Eigen::VectorXd x(lo_.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double mid =
          std::isfinite(lo_[i]) && std::isfinite(hi_[i]) ? 0.5 * (lo_[i] + hi_[i]) : 0.0;
      x[i] = std::clamp(mid, lo_[i], hi_[i]);
    }
    return x;
  }
  // Called in evaluate()'s catch with the GIL held: the first error is the run's.
  void store(py::error_already_set& e) const {
    if (e.matches(PyExc_KeyboardInterrupt)) interrupt_ = std::current_exception();
    store("fitness raised " + py::str(e.type().attr("__name__")).cast<std::string>() + ": " +
          py::str(e.value()).cast<std::string>());
  }
  void store(const std::string& text) const {
    std::lock_guard lock(mutex_);
    if (!failed_.exchange(true)) message_ = text;
  }

  py::object obj_;
  std::string name_;
  Eigen::VectorXd lo_, hi_, start_, g_lo_, g_hi_;
  bool has_gradient_ = false;
  mutable std::mutex mutex_;
  mutable std::string message_;
  mutable std::atomic<bool> failed_{false};
  mutable std::exception_ptr interrupt_;  ///< a KeyboardInterrupt, raised again after the solve
};

py::dict resultDict(const SolveResult& r, const std::string& name) {
  py::dict d;
  d["problem"] = name;
  d["optimizer"] = r.optimizer;
  d["status"] = std::string(toString(r.status));
  d["success"] = isSuccess(r.status);
  d["message"] = r.message;
  d["x"] = toNumpy(r.x);
  d["objective"] = r.objective;
  d["violation"] = r.max_violation;
  d["kkt_residual"] = r.kkt_residual ? py::object(py::float_(*r.kkt_residual)) : py::object(py::none());
  d["iterations"] = r.iterations;
  d["evaluations"] = r.evaluations;
  d["gradient_evaluations"] = r.gradient_evaluations;
  d["wall_time"] = r.wall_time_s;
  d["history"] = historyDict(r.history);
  return d;
}

py::dict solveObject(const py::object& obj, const std::string& optimizer, const py::object& options,
                     unsigned long seed, double max_violation, double kkt_tolerance) {
  PythonObjectProblem problem(obj);
  SolverSpec spec;
  spec.name = optimizer;
  spec.options = optionMap(options, "options");
  spec.seed = seed;
  spec.max_violation = max_violation;
  spec.kkt_tolerance = kkt_tolerance;
  validateSolverSpec(spec);
  SolveResult result;
  {
    py::gil_scoped_release release;
    // A failed callback stops the solver at its next progress report.
    result = solve(problem, spec, [&problem](const HistoryEntry&) { return !problem.failed(); });
  }
  problem.rethrowInterrupt();
  if (problem.failed()) {
    result.status = SolveStatus::SolverError;
    result.message = problem.message();
  }
  if (result.status == SolveStatus::InvalidProblem) {
    throw py::value_error("optimizer " + optimizer + ": " + result.message);
  }
  return resultDict(result, problem.name());
}

}  // namespace

void bindPythonProblems(py::module_& m) {
  m.def(
      "_solve_object", &solveObject, py::arg("problem"), py::arg("optimizer"),
      py::arg("options") = py::none(), py::arg("seed") = 1, py::arg("max_violation") = 1e-6,
      py::arg("kkt_tolerance") = 1e-3,
      "Solves a Python-defined problem (bounds(), fitness(x), optional gradient(x),\n"
      "constraint_bounds(), start(), name) with one optimizer -> dict(problem, optimizer, status,\n"
      "success, message, x, objective, violation, kkt_residual (None: not checked), iterations, evaluations, gradient_evaluations,\n"
      "wall_time, history). Use flexplan.solve(obj, optimizer), which dispatches here.");
}

}  // namespace flexplan::python
