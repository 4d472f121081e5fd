// The compiled part of `import flexplan` (flexplan._flexplan): errors and the module itself.
// The bindings live in problem_bindings.cpp (load, Problem, Trajectory), inspect_bindings.cpp
// (robot_kinds, Problem.kinematics/dynamics/modes), solve_bindings.cpp (solve, Result),
// compare_bindings.cpp and sweep_bindings.cpp; flexplan/__init__.py re-exports everything under
// `flexplan`.
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "planning/io/problem_file.hpp"
#include "flexplan/version.hpp"

namespace flexplan::python {
namespace {

// The exception types live as long as the interpreter: never destroyed (a static py::object
// would be released after Python has shut down).
PyObject* g_problem_file_error = nullptr;
PyObject* g_problem_not_found_error = nullptr;

PyObject* newException(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string full = std::string("flexplan.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(full.c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(type));
  return type;
}

/// Raises `type` with the attributes file, line, column, key_path and detail set.
void raiseWithLocation(PyObject* type, const std::string& what, const std::string& file, int line,
                       int column, const std::string& key_path, const std::string& detail) {
  py::object error = py::reinterpret_borrow<py::object>(type)(what);
  error.attr("file") = file;
  error.attr("line") = line;
  error.attr("column") = column;
  error.attr("key_path") = key_path;
  error.attr("detail") = detail;
  PyErr_SetObject(type, error.ptr());
}

}  // namespace

void bindErrors(py::module_& m) {
  g_problem_file_error = newException(
      m, "ProblemFileError", PyExc_ValueError,
      "A problem file or override that cannot be used. str(e) reads like a compiler message,\n"
      "'problems/x.yaml:12:7: robot.links[1].elements: expected an integer >= 1, got \"abc\"';\n"
      "the parts are in e.file, e.line, e.column (0 when there is no position, e.g. for an\n"
      "override, whose file is \"--set\"), e.key_path and e.detail.");
  PyObject* bases = PyTuple_Pack(2, g_problem_file_error, PyExc_FileNotFoundError);
  if (!bases) throw py::error_already_set();
  g_problem_not_found_error = newException(
      m, "ProblemNotFoundError", bases,
      "No problem file of that name or path; the message lists the places searched and the\n"
      "names available. A ProblemFileError and a FileNotFoundError.");
  Py_DECREF(bases);

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ProblemFileError& e) {
      raiseWithLocation(g_problem_file_error, e.what(), e.file, e.line, e.column, e.key_path,
                        e.detail);
    } catch (const ProblemNotFound& e) {
      raiseWithLocation(g_problem_not_found_error, e.what(), "", 0, 0, "", e.what());
    }
  });
}

}  // namespace flexplan::python

PYBIND11_MODULE(_flexplan, m) {
  namespace fp = flexplan::python;
  m.doc() =
      "flexplan: optimization-based motion planning for flexible manipulators, serial robots and\n"
      "mobile robots; the robot kinds (robot.type) are plug-ins, listed by robot_kinds().\n"
      "load() a problem file, evaluate()/simulate() decision vectors, inspect its robot with\n"
      "kinematics()/dynamics()/modes() where the kind has them, solve() with Ipopt, NLopt or\n"
      "the genetic algorithm, compare() optimizers on equal terms, sweep() parameters.";
  m.attr("__version__") = flexplan::kVersion;
  fp::bindErrors(m);
  fp::bindProblem(m);
  fp::bindInspect(m);
  fp::bindSolve(m);
  fp::bindCompare(m);
  fp::bindSweep(m);
  fp::bindPythonProblems(m);
}
