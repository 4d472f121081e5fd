// flexplan.solve() and flexplan.Result: one solve of a Problem with a chosen optimizer, as
// `flexplan solve` does it (same overrides, same checks, same run folder), with the GIL released
// while the solver runs.
//
// Python code runs only in the progress callback, which takes the GIL back for each call. An
// exception raised there (and a KeyboardInterrupt, checked on every call) is stored, the solver
// is asked to stop, and the exception is raised again once the solver has returned: nothing
// Python-side ever unwinds through Ipopt's, NLopt's or the GA's frames.
#include <pybind11/stl.h>

#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/io/run_output.hpp"

namespace flexplan::python {
namespace {

/// A finished solve with everything the Python Result shows.
struct SolveOutcome {
  SolveResult result;
  std::shared_ptr<LoadedProblem> problem;  ///< the problem solved (optimizer resolved)
  ProblemSpec spec;                        ///< its spec
  std::vector<std::string> variable_names;
  Trajectory trajectory;  ///< record(result.x)
  std::string out;        ///< run folder, empty when none was written
  PlotReport plots;
};

/// The command's solveOverrides: another optimizer than the file's drops the file's options
/// first (they belong to one back-end), the problem's own overrides follow, then the chosen
/// optimizer, its options (merged key by key) and the seed, so they win and the resolved
/// document says what was solved.
std::vector<std::string> solveOverrides(const LoadedProblem& p,
                                        const std::optional<std::string>& optimizer,
                                        const py::object& options,
                                        const std::optional<unsigned long>& seed) {
  std::vector<std::string> sets;
  if (optimizer && p.spec.optimizer.name != *optimizer) {
    sets = {"optimizer.name=" + *optimizer, "optimizer.options={}"};
  }
  sets.insert(sets.end(), p.overrides.begin(), p.overrides.end());
  if (optimizer) sets.push_back("optimizer.name=" + *optimizer);
  if (!options.is_none()) {
    if (!py::isinstance<py::dict>(options)) {
      throw py::type_error("options: expected a dict {name: value} of optimizer options");
    }
    for (const auto& [k, v] : options.cast<py::dict>()) {
      const std::string key = py::str(k).cast<std::string>();
      sets.push_back("optimizer.options." + key + "=" + yamlText(v, "options." + key));
    }
  }
  if (seed) sets.push_back("optimizer.seed=" + std::to_string(*seed));
  return sets;
}

void writeRunFolder(SolveOutcome& o, const PlanningProblem& problem, bool plots) {
  const std::filesystem::path dir = o.out;
  o.plots = writeSolveRunFolder(dir, o.spec, problem, o.result, *o.trajectory.record, plots);
}

std::shared_ptr<SolveOutcome> solveProblem(const LoadedProblem& base,
                                           const std::optional<std::string>& optimizer,
                                           const py::object& options,
                                           const std::optional<unsigned long>& seed,
                                           const py::object& out, const py::object& progress,
                                           bool plots) {
  // Posed again from the document with the chosen optimizer in its spec (the objective form
  // may depend on the optimizer), as the command does.
  const std::shared_ptr<LoadedProblem> posed =
      reposed(base, solveOverrides(base, optimizer, options, seed));
  auto o = std::make_shared<SolveOutcome>();
  o->problem = posed;
  o->spec = posed->spec;
  const PlanningProblem& problem = *posed->problem;
  o->variable_names = problem.variableNames();
  if (!out.is_none()) {
    o->out = py::str(py::module_::import("os").attr("fspath")(out)).cast<std::string>();
  }

  CallbackBridge bridge;
  const ProgressCallback report = [&](const HistoryEntry& e) {
    return bridge.call([&] { return progress.is_none() || keepGoing(progress(entryDict(e))); });
  };
  try {
    py::gil_scoped_release release;
    o->result = solve(problem, o->spec.optimizer, report);
  } catch (...) {
    bridge.rethrow();  // the callback's exception caused the failure: it is the one to report
    throw;
  }
  bridge.rethrow();
  if (o->result.status == SolveStatus::InvalidProblem) {
    // Options the back-end rejected are bad input, found only once it started (as the command).
    throw py::value_error("optimizer " + o->spec.optimizer.name + ": " + o->result.message);
  }

  py::gil_scoped_release release;
  RunRecord record;
  if (o->result.x.size() == problem.numVariables()) {
    record = recordOf(problem, o->result.x);
  } else {
    record.ok = false;
    record.message = "the solver returned no point to simulate";
  }
  o->trajectory.record = std::make_shared<const RunRecord>(std::move(record));
  if (!o->out.empty()) writeRunFolder(*o, problem, plots);
  return o;
}

}  // namespace

py::dict entryDict(const HistoryEntry& e) {
  py::dict d;
  d["iteration"] = e.iteration;
  d["objective"] = e.objective;
  d["violation"] = e.violation;
  d["evaluations"] = e.evaluations;
  d["elapsed"] = e.elapsed_s;
  return d;
}

bool keepGoing(const py::object& answer) {
  if (answer.is_none()) return true;
  const int truth = PyObject_IsTrue(answer.ptr());
  if (truth < 0) throw py::error_already_set();
  return truth == 1;
}

namespace {

OptionValue optionValue(const py::handle& v, const std::string& what) {
  if (PyBool_Check(v.ptr())) return v.cast<bool>();
  if (PyLong_Check(v.ptr())) return v.cast<long>();
  if (PyFloat_Check(v.ptr())) return v.cast<double>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::hasattr(v, "item")) return optionValue(v.attr("item")(), what);  // numpy scalars
  throw py::type_error(what + ": expected a bool, int, float or str, got " +
                       py::str(v.get_type().attr("__name__")).cast<std::string>());
}

}  // namespace

OptionMap optionMap(const py::handle& options, const std::string& what) {
  OptionMap out;
  if (options.is_none()) return out;
  if (!py::isinstance<py::dict>(options))
    throw py::type_error(what + ": expected a dict {name: value}");
  for (const auto& [k, v] : options.cast<py::dict>()) {
    const std::string key = py::str(k).cast<std::string>();
    out[key] = optionValue(v, what + "." + key);
  }
  return out;
}

py::dict historyDict(const std::vector<HistoryEntry>& h) {
  const auto n = static_cast<py::ssize_t>(h.size());
  py::array_t<long> iteration(n), evaluations(n);
  py::array_t<double> objective(n), violation(n), elapsed(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const HistoryEntry& e = h[static_cast<std::size_t>(i)];
    iteration.mutable_at(i) = e.iteration;
    evaluations.mutable_at(i) = e.evaluations;
    objective.mutable_at(i) = e.objective;
    violation.mutable_at(i) = e.violation;
    elapsed.mutable_at(i) = e.elapsed_s;
  }
  py::dict d;
  d["iteration"] = iteration;
  d["objective"] = objective;
  d["violation"] = violation;
  d["evaluations"] = evaluations;
  d["elapsed"] = elapsed;
  return d;
}

namespace {

void bindResult(py::module_& m) {
  using O = SolveOutcome;
  py::class_<O, std::shared_ptr<O>>(
      m, "Result",
      "The outcome of flexplan.solve(): the solver-neutral result, the simulation of its x and\n"
      "the document that was solved. success is True for the statuses Solved and Feasible\n"
      "(not for Stalled: feasible, but not verified stationary).")
      .def_property_readonly(
          "status", [](const O& o) { return std::string(toString(o.result.status)); },
          "Solved | Feasible | Stalled | MaxIterations | Infeasible | EvaluationFailed\n"
          "| SolverError (InvalidProblem raises ValueError instead).")
      .def_property_readonly("success", [](const O& o) { return isSuccess(o.result.status); })
      .def_property_readonly("message", [](const O& o) { return o.result.message; })
      .def_property_readonly("optimizer", [](const O& o) { return o.result.optimizer; })
      .def_property_readonly(
          "solver", [](const O& o) { return solverSpecDict(o.spec.optimizer); },
          "The resolved optimizer section used: {name, seed, max_violation, kkt_tolerance, options}.")
      .def_property_readonly("x", [](const O& o) { return toNumpy(o.result.x); })
      .def_property_readonly(
          "x_by_name",
          [](const O& o) {
            py::dict d;
            if (o.result.x.size() != static_cast<Eigen::Index>(o.variable_names.size())) return d;
            for (std::size_t i = 0; i < o.variable_names.size(); ++i)
              d[py::str(o.variable_names[i])] = o.result.x[static_cast<Eigen::Index>(i)];
            return d;
          })
      .def_property_readonly("variable_names", [](const O& o) { return o.variable_names; })
      .def_property_readonly("objective", [](const O& o) { return o.result.objective; })
      .def_property_readonly(
          "violation", [](const O& o) { return o.result.max_violation; },
          "Largest bound or constraint violation at x.")
      .def_property_readonly(
          "kkt_residual",
          [](const O& o) { return o.result.kkt_residual ? py::object(py::float_(*o.result.kkt_residual)) : py::object(py::none()); },
          "Scale-free first-order optimality residual at x (checked when a deterministic\n"
          "optimizer reported convergence; above optimizer.kkt_tolerance the status is Stalled),\n"
          "or None when not checked.")
      .def_property_readonly("iterations", [](const O& o) { return o.result.iterations; })
      .def_property_readonly(
          "evaluations", [](const O& o) { return o.result.evaluations; },
          "Model evaluations, including finite-difference points.")
      .def_property_readonly("gradient_evaluations",
                             [](const O& o) { return o.result.gradient_evaluations; })
      .def_property_readonly(
          "wall_time", [](const O& o) { return o.result.wall_time_s; },
          "Seconds spent in the solver.")
      .def_property_readonly(
          "history", [](const O& o) { return historyDict(o.result.history); },
          "dict of numpy arrays: iteration, objective, violation, evaluations,\n"
          "elapsed (s); one entry per progress report of the solver.")
      .def_property_readonly(
          "trajectory", [](const O& o) { return o.trajectory; },
          "The simulation of x (Trajectory), as Problem.simulate(x) gives.")
      .def_property_readonly(
          "problem", [](const O& o) { return o.problem; },
          "The Problem that was solved: the given one posed with the chosen optimizer, options\n"
          "and seed. Its variables are those of x (they can depend on the optimizer, e.g. an\n"
          "epigraph variable for gradient solvers), so r.problem.evaluate(r.x) is valid.")
      .def_property_readonly("problem_name", [](const O& o) { return o.spec.name; })
      .def_property_readonly("problem_hash", [](const O& o) { return problemHash(o.spec); })
      .def_property_readonly(
          "yaml", [](const O& o) { return o.spec.resolved_yaml; },
          "The resolved document that was solved.")
      .def_property_readonly(
          "out", [](const O& o) { return o.out.empty() ? py::object(py::none()) : py::str(o.out); },
          "The run folder written, or None.")
      .def_property_readonly(
          "plots", [](const O& o) { return o.plots.files; },
          "PNG files written into the run folder.")
      .def_property_readonly("plot_warnings", [](const O& o) { return o.plots.warnings; })
      .def("__repr__", [](const O& o) {
        return "<flexplan.Result " + o.spec.name + " " + o.result.optimizer + ": " +
               toString(o.result.status) + ", objective " +
               py::repr(py::float_(o.result.objective)).cast<std::string>() + ", violation " +
               py::repr(py::float_(o.result.max_violation)).cast<std::string>() + ", " +
               std::to_string(o.result.evaluations) + " evaluations>";
      });
}

}  // namespace

void bindSolve(py::module_& m) {
  bindResult(m);
  m.def(
      "solve",
      [](const LoadedProblem& problem, const std::optional<std::string>& optimizer,
         const py::object& options, const std::optional<unsigned long>& seed, const py::object& out,
         const py::object& progress, bool plots) {
        const auto outcome = solveProblem(problem, optimizer, options, seed, out, progress, plots);
        for (const std::string& w : outcome->plots.warnings) {
          PyErr_WarnEx(PyExc_RuntimeWarning, ("flexplan: " + w).c_str(), 1);
        }
        return outcome;
      },
      py::arg("problem"), py::arg("optimizer") = py::none(), py::arg("options") = py::none(),
      py::arg("seed") = py::none(), py::arg("out") = py::none(), py::arg("progress") = py::none(),
      py::arg("plots") = true,
      "Solves problem -> Result, as `flexplan solve` does.\n"
      "  optimizer  'ipopt', 'nlopt:<ALG>' or 'ga'; None: the file's. Another optimizer than the\n"
      "             file's starts from its own defaults (the file's options are dropped).\n"
      "  options    dict of optimizer options, merged over those (e.g. {'maxeval': 50}).\n"
      "  seed       optimizer.seed.\n"
      "  out        run folder to write (trajectory.csv, history.csv, summary.json, PNG plots\n"
      "             unless plots=False); None: nothing is written.\n"
      "  progress   callable(dict(iteration, objective, violation, evaluations, elapsed)),\n"
      "             called after each iteration (NLopt: evaluation, GA: generation); returning\n"
      "             False stops the solver (None continues). An exception raised in it stops\n"
      "             the solver and is re-raised after it returned; so is KeyboardInterrupt.\n"
      "The GIL is released while the solver runs. Bad options raise ValueError.");
}

}  // namespace flexplan::python
