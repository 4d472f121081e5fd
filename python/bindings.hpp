#pragma once
// Shared pieces of the flexplan Python module (_flexplan): the loaded-problem handle the
// bindings pass around, conversions between Python values and the planning layer, and the
// registration functions of each source file (flexplan_module.cpp calls them in order).
//
// Python never sees a PlanningProblem directly: a Problem remembers the file text, its path and
// the override strings it was loaded with, so that solve() can pose the same document again with
// the optimizer it is asked to use (the objective form may depend on the optimizer), exactly as
// the command does with its --set list.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <atomic>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "planning/nlp/nlp.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/spec/problem_spec.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan::python {

namespace py = pybind11;

/// A problem file loaded with overrides, validated and posed.
struct LoadedProblem {
  std::string path;                    ///< file it was read from (ProblemSpec::source)
  std::string text;                    ///< the file's text when it was read
  std::vector<std::string> overrides;  ///< "key.path=value", applied in order
  ProblemSpec spec;
  std::shared_ptr<const PlanningProblem> problem;
};

/// A name or path that finds no problem file: raised as flexplan.ProblemNotFoundError.
struct ProblemNotFound : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Problem directories searched for names, in order: $FLEXPLAN_PROBLEMS_PATH (colon-separated),
/// ./problems, the source tree's and the installed problems/ (the command's order).
std::vector<std::string> problemSearchDirs();

/// Reads the file at `path` and poses it with `overrides`. Throws ProblemFileError (bad file or
/// key), std::invalid_argument (a spec that cannot be posed, an unknown optimizer or
/// initial_guess name).
std::shared_ptr<LoadedProblem> loadFromPath(const std::string& path,
                                            std::vector<std::string> overrides);
/// The text `base` was read from, posed with exactly `overrides` (the file is not read again).
std::shared_ptr<LoadedProblem> reposed(const LoadedProblem& base,
                                       std::vector<std::string> overrides);

/// A Python value as YAML text for an override: None → ~, bool → true/false, int, float
/// (shortest round trip), str → double-quoted string, sequences → [..], mappings → {..}; numpy
/// arrays and scalars through tolist(). Throws py::type_error naming `what` for anything else.
std::string yamlText(const py::handle& value, const std::string& what);
/// overrides=None | {"key.path": value, ...} | ["key.path=value", ...] as override strings.
std::vector<std::string> overrideList(const py::object& overrides);

/// A 1-D float array (any sequence of numbers) of exactly n values as a vector; py::value_error
/// saying expected vs actual for another shape. `what` names the argument, `per` what each
/// value stands for ("expected 6 values (one per joint), got shape (3)").
Eigen::VectorXd vectorArg(const py::handle& x, Eigen::Index n, const std::string& what,
                          const std::string& per = "decision variable");
/// A copy as a 1-D numpy array.
py::array_t<double> toNumpy(const Eigen::VectorXd& v);
/// A copy as a 2-D numpy array (rows x cols, C order).
py::array_t<double> toNumpy(const Eigen::MatrixXd& m);
/// An optimizer option as a Python bool, int, float or str.
py::object optionToPython(const OptionValue& value);
/// {name, seed, max_violation, options}.
py::dict solverSpecDict(const SolverSpec& spec);

/// The value at `key_path` ("robot.links[0].youngs_modulus", "trajectory") of a YAML document
/// as Python data: mappings → dict, sequences → list, plain scalars → int, float, bool, None or
/// str as the loader would read them. Throws py::key_error naming the part that is missing.
py::object documentValue(const std::string& yaml, const std::string& key_path);

/// The Python-side wrapper of a RunRecord (the simulation of one decision vector).
struct Trajectory {
  std::shared_ptr<const RunRecord> record;
};

/// record(x) with an exception from the model turned into a failed record (as the command does);
/// std::invalid_argument (x of the wrong shape) still propagates. Call without the GIL.
RunRecord recordOf(const PlanningProblem& problem, const Eigen::VectorXd& x);

/// Python code called from a running back-end (a solver's progress callback, a sweep worker):
/// each call takes the GIL, checks for Ctrl-C first (PyErr_CheckSignals: a KeyboardInterrupt
/// in the main thread) and stores whatever the code throws instead of letting it unwind through
/// the back-end; once an error is stored, call() runs nothing and returns false, so the caller
/// asks the back-end to stop. rethrow() raises the stored error after the back-end returned.
class CallbackBridge {
 public:
  /// Runs body() -> bool with the GIL held; false when an error is (or was) stored.
  template <class Body>
  bool call(Body&& body) {
    py::gil_scoped_acquire gil;
    if (error_) return false;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      return body();
    } catch (...) {
      error_ = std::current_exception();
      failed_.store(true);
      return false;
    }
  }
  /// Safe from any thread, with or without the GIL.
  bool failed() const { return failed_.load(); }
  /// Raises the stored error, if any. Call with the GIL held.
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::exception_ptr error_;  ///< written and read with the GIL held only
  std::atomic<bool> failed_{false};
};

/// The answer of a Python progress callback: None (a callback that only prints) and true values
/// continue, false values stop. Throws py::error_already_set when truth testing fails.
bool keepGoing(const py::object& answer);

/// {iteration, objective, violation, evaluations, elapsed}: what progress callbacks get.
py::dict entryDict(const HistoryEntry& entry);
/// A solver history as numpy arrays: iteration, objective, violation, evaluations, elapsed.
py::dict historyDict(const std::vector<HistoryEntry>& history);

/// OptionMap entries from {name: value}: bool, int (→ long), float (→ double) or str;
/// py::type_error naming `what` and the key for another type.
OptionMap optionMap(const py::handle& options, const std::string& what);

void bindErrors(py::module_& m);
void bindProblem(py::module_& m);
void bindSolve(py::module_& m);
void bindCompare(py::module_& m);
void bindSweep(py::module_& m);
/// After bindProblem: robot_kinds() and the inspection verbs on Problem.
void bindInspect(py::module_& m);
void bindPythonProblems(py::module_& m);  ///< python_problem_bindings.cpp: pygmo-style objects

}  // namespace flexplan::python
