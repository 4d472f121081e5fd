// flexplan.load(), flexplan.Problem and flexplan.Trajectory: problem files with overrides, one
// evaluation of the NLP at x, and the simulated time histories of x (a RunRecord).
#include <pybind11/stl.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "planning/nlp/nlp_tools.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/io/problem_search.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan::python {

// ---------------------------------------------------------------------------------------------
// Loading

std::vector<std::string> problemSearchDirs() {
  return flexplan::problemSearchDirs({
#ifdef FLEXPLAN_SOURCE_PROBLEMS
      FLEXPLAN_SOURCE_PROBLEMS,
#endif
#ifdef FLEXPLAN_INSTALLED_PROBLEMS
      FLEXPLAN_INSTALLED_PROBLEMS,
#endif
  });
}

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ProblemFileError(path, 0, 0, "", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Validates and poses the document as the command does before any work: the optimizer section
/// is checked early and an unknown initial_guess name is an error at load time.
std::shared_ptr<LoadedProblem> pose(std::string path, std::string text,
                                    std::vector<std::string> overrides) {
  auto loaded = std::make_shared<LoadedProblem>();
  loaded->spec = loadProblemText(text, path, overrides);
  validateSolverSpec(loaded->spec.optimizer);
  loaded->problem = makePlanningProblem(loaded->spec);
  loaded->problem->startPoint();
  loaded->path = std::move(path);
  loaded->text = std::move(text);
  loaded->overrides = std::move(overrides);
  return loaded;
}

std::string findPath(const std::string& name_or_path) {
  try {
    return findProblem(name_or_path, problemSearchDirs());
  } catch (const std::runtime_error& e) {
    throw ProblemNotFound(e.what());
  }
}

std::string pathText(const py::handle& p) {
  return py::str(py::module_::import("os").attr("fspath")(p)).cast<std::string>();
}

}  // namespace

std::shared_ptr<LoadedProblem> loadFromPath(const std::string& path,
                                            std::vector<std::string> overrides) {
  return pose(path, readText(path), std::move(overrides));
}

std::shared_ptr<LoadedProblem> reposed(const LoadedProblem& base,
                                       std::vector<std::string> overrides) {
  return pose(base.path, base.text, std::move(overrides));
}

// ---------------------------------------------------------------------------------------------
// Python values as YAML override text

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char escape[5];
      std::snprintf(escape, sizeof escape, "\\x%02x", c);
      out += escape;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

}  // namespace

std::string yamlText(const py::handle& value, const std::string& what) {
  if (value.is_none()) return "~";
  if (PyBool_Check(value.ptr())) return value.ptr() == Py_True ? "true" : "false";
  if (py::isinstance<py::str>(value)) return quoted(value.cast<std::string>());
  if (PyLong_Check(value.ptr())) return py::str(value).cast<std::string>();
  if (PyFloat_Check(value.ptr())) return py::repr(value).cast<std::string>();  // shortest exact
  if (py::isinstance<py::dict>(value)) {
    std::string out;
    for (const auto& [k, v] : value.cast<py::dict>()) {
      const std::string key = py::str(k).cast<std::string>();
      out += (out.empty() ? "" : ", ") + quoted(key) + ": " + yamlText(v, what + "." + key);
    }
    return "{" + out + "}";
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    std::string out;
    std::size_t i = 0;
    for (const auto& item : value) {
      out += (out.empty() ? "" : ", ") + yamlText(item, what + "[" + std::to_string(i++) + "]");
    }
    return "[" + out + "]";
  }
  if (py::hasattr(value, "tolist")) return yamlText(value.attr("tolist")(), what);  // numpy
  throw py::type_error(what + ": cannot write a " +
                       py::str(value.get_type().attr("__name__")).cast<std::string>() +
                       " as a YAML value (expected None, bool, int, float, str, list, tuple, "
                       "dict or a numpy array/scalar)");
}

std::vector<std::string> overrideList(const py::object& overrides) {
  std::vector<std::string> out;
  if (overrides.is_none()) return out;
  if (py::isinstance<py::dict>(overrides)) {
    for (const auto& [k, v] : overrides.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k))
        throw py::type_error("overrides: keys must be key paths (str)");
      const std::string key = k.cast<std::string>();
      out.push_back(key + "=" + yamlText(v, key));
    }
    return out;
  }
  if (py::isinstance<py::list>(overrides) || py::isinstance<py::tuple>(overrides)) {
    for (const auto& item : overrides) {
      if (!py::isinstance<py::str>(item)) {
        throw py::type_error("overrides: list entries must be \"key.path=value\" strings, got " +
                             py::repr(item).cast<std::string>());
      }
      out.push_back(item.cast<std::string>());
    }
    return out;
  }
  throw py::type_error(
      "overrides: expected None, a dict {\"key.path\": value} or a list of "
      "\"key.path=value\" strings, got " +
      py::str(overrides.get_type().attr("__name__")).cast<std::string>());
}

// ---------------------------------------------------------------------------------------------
// numpy and option conversions

Eigen::VectorXd vectorArg(const py::handle& x, Eigen::Index n, const std::string& what,
                          const std::string& per) {
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Array a = Array::ensure(x);
  if (!a) {
    PyErr_Clear();
    throw py::value_error(what + ": expected a sequence of " + std::to_string(n) + " numbers");
  }
  if (a.ndim() != 1 || a.size() != n) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d)
      shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw py::value_error(what + ": expected " + std::to_string(n) +
                          " values (one per " + per + "), got shape (" + shape + ")");
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), n);
}

py::array_t<double> toNumpy(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

py::array_t<double> toNumpy(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return a;
}

py::object optionToPython(const OptionValue& value) {
  return std::visit([](const auto& v) -> py::object { return py::cast(v); }, value);
}

py::dict solverSpecDict(const SolverSpec& spec) {
  py::dict options;
  for (const auto& [k, v] : spec.options) options[py::str(k)] = optionToPython(v);
  py::dict d;
  d["name"] = spec.name;
  d["seed"] = spec.seed;
  d["max_violation"] = spec.max_violation;
  d["kkt_tolerance"] = spec.kkt_tolerance;
  d["options"] = options;
  return d;
}

RunRecord recordOf(const PlanningProblem& problem, const Eigen::VectorXd& x) {
  try {
    return problem.record(x);
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    RunRecord failed;
    failed.ok = false;
    failed.message = e.what();
    return failed;
  }
}

// ---------------------------------------------------------------------------------------------
// Bindings

namespace {

/// The finite-difference settings a solver would use for this optimizer section (fd_step,
/// fd_threads), for evaluate(x, gradients=True) on problems without analytic gradients.
FiniteDifferenceOptions fdOptions(const SolverSpec& spec) {
  FiniteDifferenceOptions fd;
  const auto number = [&](const char* key) -> std::optional<double> {
    const auto it = spec.options.find(key);
    if (it == spec.options.end()) return std::nullopt;
    if (const auto* l = std::get_if<long>(&it->second)) return static_cast<double>(*l);
    if (const auto* d = std::get_if<double>(&it->second)) return *d;
    return std::nullopt;
  };
  if (const auto step = number("fd_step")) fd.relative_step = *step;
  if (const auto threads = number("fd_threads")) fd.threads = static_cast<int>(*threads);
  return fd;
}

py::dict evaluateAt(const LoadedProblem& p, const py::handle& x_arg, bool gradients) {
  const PlanningProblem& problem = *p.problem;
  const Eigen::VectorXd x = vectorArg(x_arg, problem.numVariables(), "x");
  NlpEvaluation eval;
  double violation = 0.0;
  {
    py::gil_scoped_release release;
    if (gradients) {
      withGradients(problem, fdOptions(p.spec.optimizer))->evaluate(x, true, eval);
    } else {
      problem.evaluate(x, false, eval);
    }
    violation = maxViolation(problem, x, eval);
  }
  py::dict d;
  d["objective"] = eval.objective;
  d["constraints"] = toNumpy(eval.constraints);
  d["violation"] = violation;
  d["gradient"] = eval.has_gradients ? py::object(toNumpy(eval.gradient)) : py::none();
  d["jacobian"] = eval.has_gradients ? py::object(toNumpy(eval.jacobian)) : py::none();
  d["ok"] = eval.ok;
  d["error"] = eval.error;
  return d;
}

Trajectory simulateAt(const LoadedProblem& p, const py::object& x_arg) {
  const PlanningProblem& problem = *p.problem;
  const Eigen::VectorXd x =
      x_arg.is_none() ? problem.startPoint() : vectorArg(x_arg, problem.numVariables(), "x");
  py::gil_scoped_release release;
  return Trajectory{std::make_shared<const RunRecord>(recordOf(problem, x))};
}

py::list variablesList(const PlanningProblem& problem) {
  const Eigen::VectorXd start = problem.startPoint();  // with initial_guess applied
  py::list out;
  const auto& vars = problem.variables();
  for (std::size_t i = 0; i < vars.size(); ++i) {
    py::dict v;
    v["name"] = vars[i].name;
    v["unit"] = vars[i].unit;
    v["description"] = vars[i].description;
    v["lower"] = vars[i].lower;
    v["upper"] = vars[i].upper;
    v["start"] = start[static_cast<Eigen::Index>(i)];
    out.append(v);
  }
  return out;
}

py::array_t<double> column(const RunRecord& r, const std::string& name) {
  for (std::size_t j = 0; j < r.columns.size(); ++j) {
    if (r.columns[j] == name)
      return toNumpy(Eigen::VectorXd(r.table.col(static_cast<Eigen::Index>(j))));
  }
  std::string names;
  for (const auto& c : r.columns) names += (names.empty() ? "" : ", ") + c;
  throw py::key_error("no column \"" + name + "\" (columns: " + (names.empty() ? "none" : names) +
                      ")");
}

py::dict statsDict(const IntegratorStats& s) {
  py::dict d;
  d["steps"] = s.steps;
  d["rhs_evaluations"] = s.rhs_evaluations;
  d["jacobian_evaluations"] = s.jacobian_evaluations;
  d["linear_setups"] = s.linear_setups;
  d["error_test_failures"] = s.error_test_failures;
  d["nonlinear_iterations"] = s.nonlinear_iterations;
  d["nonlinear_failures"] = s.nonlinear_failures;
  d["wall_time"] = s.wall_time_s;
  return d;
}

void bindTrajectory(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory",
                         "The simulation of one decision vector: time histories by column name\n"
                         "(t, q1.., qd1.., qdd1.., tau1.., then the robot's own, e.g. tip_dx,\n"
                         "tip_dy, tip_deflection), scalar metrics and integrator statistics.\n"
                         "traj['t'] is a column (a numpy copy); traj.columns all of them.")
      .def_property_readonly(
          "ok", [](const Trajectory& t) { return t.record->ok; }, "The simulation completed.")
      .def_property_readonly(
          "message", [](const Trajectory& t) { return t.record->message; },
          "Why not, when not ok (the integrator's message).")
      .def_property_readonly("column_names", [](const Trajectory& t) { return t.record->columns; })
      .def_property_readonly(
          "columns",
          [](const Trajectory& t) {
            py::dict d;
            for (const auto& c : t.record->columns) d[py::str(c)] = column(*t.record, c);
            return d;
          },
          "dict: column name -> 1-D numpy array (samples), in trajectory.csv order.")
      .def_property_readonly(
          "table", [](const Trajectory& t) { return toNumpy(t.record->table); },
          "2-D numpy array, samples x columns (trajectory.csv without the header).")
      .def_property_readonly(
          "metrics",
          [](const Trajectory& t) {
            return std::map<std::string, double>(t.record->metrics.begin(),
                                                 t.record->metrics.end());
          },
          "dict of scalar results, e.g. peak_tip_deflection (m), objective, motion_duration (s).")
      .def_property_readonly(
          "stats", [](const Trajectory& t) { return statsDict(t.record->stats); },
          "Integrator statistics: steps, rhs_evaluations, ..., wall_time (s).")
      .def_property_readonly(
          "column_limits", [](const Trajectory& t) { return t.record->column_limits; },
          "dict: column name -> (lower, upper), the limits the plots draw.")
      .def_property_readonly(
          "frames",
          [](const Trajectory& t) {
            py::list out;
            for (const RobotFrame& f : t.record->frames) {
              py::list lines;
              for (const Eigen::Matrix3Xd& l : f.polylines)
                lines.append(toNumpy(t.record->planar ? Eigen::MatrixXd(l.topRows<2>()) : Eigen::MatrixXd(l)));
              py::dict d;
              d["t"] = f.t;
              d["polylines"] = lines;
              out.append(d);
            }
            return out;
          },
          "Drawings at a few instants: [{'t': s, 'polylines': [2 x K arrays (x; y) for planar robots,\n"
          "3 x K (x; y; z) otherwise, ...]}].")
      .def_property_readonly(
          "obstacles",
          [](const Trajectory& t) {
            py::list out;
            for (const ObstacleSpec& o : t.record->obstacles) {
              py::dict d;
              d["shape"] = toString(o.shape);
              d["center"] = py::make_tuple(o.center.x(), o.center.y(), o.center.z());
              d["radius"] = o.radius;
              d["half_extents"] = py::make_tuple(o.half_extents.x(), o.half_extents.y(), o.half_extents.z());
              out.append(d);
            }
            return out;
          },
          "Obstacles: [{'shape': 'sphere' | 'box' | 'cylinder', 'center': (x, y, z), 'radius': r,\n"
          "'half_extents': (hx, hy, hz)}] in m.")
      .def_property_readonly(
          "targets",
          [](const Trajectory& t) {
            py::list out;
            for (const Eigen::Vector3d& p : t.record->targets)
              out.append(t.record->planar ? py::make_tuple(p.x(), p.y()) : py::make_tuple(p.x(), p.y(), p.z()));
            return out;
          },
          "Points to mark in drawings (start, goal): (x, y) for planar robots, else (x, y, z), in m.")
      .def("__getitem__",
           [](const Trajectory& t, const std::string& c) { return column(*t.record, c); })
      .def("__contains__",
           [](const Trajectory& t, const std::string& c) {
             return std::find(t.record->columns.begin(), t.record->columns.end(), c) !=
                    t.record->columns.end();
           })
      .def("keys", [](const Trajectory& t) { return t.record->columns; })
      .def("__iter__", [](const Trajectory& t) { return py::iter(py::cast(t.record->columns)); })
      .def(
          "__len__", [](const Trajectory& t) { return t.record->table.rows(); },
          "Number of samples.")
      .def("__repr__", [](const Trajectory& t) {
        return "<flexplan.Trajectory " + std::string(t.record->ok ? "ok" : "failed") + ", " +
               std::to_string(t.record->table.rows()) + " samples x " +
               std::to_string(t.record->columns.size()) + " columns>";
      });
}

void bindProblemClass(py::module_& m) {
  using P = LoadedProblem;
  py::class_<P, std::shared_ptr<P>>(
      m, "Problem",
      "A validated planning problem from a problem file (flexplan.load). x is its decision\n"
      "vector (n = len(problem.variables)); g(x) its constraints with bounds\n"
      "constraint_lower <= g <= constraint_upper.")
      .def_property_readonly("name", [](const P& p) { return p.spec.name; })
      .def_property_readonly(
          "path", [](const P& p) { return p.path; }, "The file it was read from.")
      .def_property_readonly(
          "overrides", [](const P& p) { return p.overrides; },
          "The override strings applied, in order (\"key.path=value\").")
      .def_property_readonly(
          "yaml", [](const P& p) { return p.spec.resolved_yaml; },
          "The resolved document (after the overrides).")
      .def_property_readonly(
          "hash", [](const P& p) { return problemHash(p.spec); },
          "problemHash of the resolved document (summary.json's problem_hash).")
      .def_property_readonly(
          "optimizer", [](const P& p) { return solverSpecDict(p.spec.optimizer); },
          "The file's optimizer section: {name, seed, max_violation, kkt_tolerance, options}.")
      .def_property_readonly(
          "variables", [](const P& p) { return variablesList(*p.problem); },
          "[{name, unit, description, lower, upper, start}], start with\n"
          "the file's initial_guess applied.")
      .def_property_readonly("variable_names",
                             [](const P& p) { return p.problem->variableNames(); })
      .def_property_readonly(
          "start", [](const P& p) { return toNumpy(p.problem->startPoint()); },
          "The start point x0 (n), numpy.")
      .def_property_readonly("lower", [](const P& p) { return toNumpy(p.problem->lowerBounds()); })
      .def_property_readonly("upper", [](const P& p) { return toNumpy(p.problem->upperBounds()); })
      .def_property_readonly("constraint_names",
                             [](const P& p) { return p.problem->constraintNames(); })
      .def_property_readonly("constraint_lower",
                             [](const P& p) { return toNumpy(p.problem->constraintLower()); })
      .def_property_readonly("constraint_upper",
                             [](const P& p) { return toNumpy(p.problem->constraintUpper()); })
      .def_property_readonly("num_variables", [](const P& p) { return p.problem->numVariables(); })
      .def_property_readonly("num_constraints",
                             [](const P& p) { return p.problem->numConstraints(); })
      .def_property_readonly("provides_gradients",
                             [](const P& p) { return p.problem->providesGradients(); })
      .def(
          "get",
          [](const P& p, const std::string& key_path) {
            return documentValue(p.spec.resolved_yaml, key_path);
          },
          py::arg("key_path"),
          "The value at key_path in the resolved document, e.g. "
          "get('robot.links[0].youngs_modulus')\n"
          "-> 71000000000.0 or get('trajectory') -> dict; KeyError when it is not there.")
      .def("evaluate", &evaluateAt, py::arg("x"), py::arg("gradients") = false,
           "One evaluation of the NLP at x (n): dict(objective, constraints (m), violation,\n"
           "gradient (n) and jacobian (m x n) or None, ok, error). gradients=True without\n"
           "analytic gradients uses finite differences with the optimizer's fd_step/fd_threads.\n"
           "A failed model evaluation gives ok=False and the reason in error (no exception).")
      .def("simulate", &simulateAt, py::arg("x") = py::none(),
           "Simulates x (n; default: the start point) on the output grid -> Trajectory.")
      .def(
          "with_overrides",
          [](const P& p, const py::object& overrides) {
            std::vector<std::string> all = p.overrides;
            const std::vector<std::string> more = overrideList(overrides);
            all.insert(all.end(), more.begin(), more.end());
            return reposed(p, std::move(all));
          },
          py::arg("overrides"),
          "A new Problem: this document with more overrides (dict or list of \"k=v\") applied.")
      .def("__repr__",
           [](const P& p) {
             return "<flexplan.Problem " + p.spec.name + ": " +
                    std::to_string(p.problem->numVariables()) + " variables, " +
                    std::to_string(p.problem->numConstraints()) + " constraints, from " + p.path +
                    ">";
           })
      .def(py::pickle([](const P& p) { return py::make_tuple(p.path, p.text, p.overrides); },
                      [](const py::tuple& t) {
                        if (t.size() != 3)
                          throw py::value_error("Problem pickle: expected (path, text, overrides)");
                        return pose(t[0].cast<std::string>(), t[1].cast<std::string>(),
                                    t[2].cast<std::vector<std::string>>());
                      }));
}

}  // namespace

void bindProblem(py::module_& m) {
  bindTrajectory(m);
  bindProblemClass(m);
  m.def(
      "load",
      [](const py::object& name_or_path, const py::object& overrides) {
        std::vector<std::string> sets = overrideList(overrides);
        return loadFromPath(findPath(pathText(name_or_path)), std::move(sets));
      },
      py::arg("name_or_path"), py::arg("overrides") = py::none(),
      "Loads a problem file by path or by name (searched in $FLEXPLAN_PROBLEMS_PATH, ./problems,\n"
      "the source tree's problems/, the installed share/flexplan/problems) and applies overrides:\n"
      "a dict {\"robot.links[0].length\": 0.3} (values written as YAML) or a list of\n"
      "\"key.path=value\" strings (values are YAML text, as the command's --set). Raises\n"
      "ProblemNotFoundError, ProblemFileError (file:line:col: key.path: what), ValueError.");
  m.def(
      "list_problems", [] { return listProblems(problemSearchDirs()); },
      "Names of the problem files on the search path.");
  m.def(
      "find_problem", [](const py::object& name) { return findPath(pathText(name)); },
      py::arg("name_or_path"), "The file load() would read for this name or path.");
  m.def("problem_search_dirs", &problemSearchDirs, "The directories load() searches, in order.");
  m.def(
      "yaml_value", [](const py::object& v) { return yamlText(v, "value"); }, py::arg("value"),
      "How an override value from Python is written as YAML (for checking overrides).");
}

}  // namespace flexplan::python
