// flexplan.compare() and flexplan.Comparison: several optimizers on one problem on equal terms
// (compare.hpp), with the GIL released while the runs go on and Python callbacks bridged as in
// solve(): errors and Ctrl-C stop the comparison and are raised after it returned.
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "planning/studies/compare.hpp"

namespace flexplan::python {
namespace {

struct Comparison {
  CompareReport report;
  std::string out;  ///< folder written, empty when none
  PlotReport plots;
};

/// None | "evaluations=N" | "seconds=S" | "none" | {"evaluations": N} | {"seconds": S}.
CompareBudget budgetArg(const py::object& budget) {
  if (budget.is_none()) return {};
  if (py::isinstance<py::str>(budget)) return CompareBudget::parse(budget.cast<std::string>());
  if (py::isinstance<py::dict>(budget)) {
    const auto d = budget.cast<py::dict>();
    if (d.size() == 1) {
      const auto [k, v] = *d.begin();
      return CompareBudget::parse(py::str(k).cast<std::string>() + "=" +
                                  py::str(v).cast<std::string>());
    }
  }
  throw py::type_error(
      "budget: expected None, \"evaluations=N\", \"seconds=S\" or a dict "
      "{\"evaluations\": N} / {\"seconds\": S}");
}

CompareOptions compareOptions(const py::object& optimizers, int runs, const py::object& budget,
                              double tolerance, std::optional<unsigned long> seed,
                              double perturbation, int threads, const py::object& options) {
  CompareOptions c;
  if (py::isinstance<py::str>(optimizers)) {
    throw py::type_error("optimizers: expected a list of names, e.g. [\"ipopt\", \"ga\"]");
  }
  c.optimizers = optimizers.cast<std::vector<std::string>>();
  c.runs = runs;
  c.budget = budgetArg(budget);
  c.tolerance = tolerance;
  c.seed = seed;
  c.perturbation = perturbation;
  c.threads = threads;
  if (!options.is_none()) {
    if (!py::isinstance<py::dict>(options)) {
      throw py::type_error("options: expected {optimizer name: {option: value}}");
    }
    for (const auto& [name, opts] : options.cast<py::dict>()) {
      const std::string optimizer = py::str(name).cast<std::string>();
      c.optimizer_options[optimizer] = optionMap(opts, "options[" + optimizer + "]");
    }
  }
  c.validate();
  return c;
}

py::dict traceDict(const std::vector<CompareTracePoint>& trace) {
  const auto n = static_cast<py::ssize_t>(trace.size());
  py::array_t<long> evaluations(n);
  py::array_t<double> elapsed(n), objective(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const CompareTracePoint& p = trace[static_cast<std::size_t>(i)];
    evaluations.mutable_at(i) = p.evaluations;
    elapsed.mutable_at(i) = p.elapsed_s;
    objective.mutable_at(i) = p.objective;
  }
  py::dict d;
  d["evaluations"] = evaluations;
  d["elapsed"] = elapsed;
  d["objective"] = objective;
  return d;
}

/// `report` null (a run just finished, f* not known yet): without success and
/// evaluations_to_target.
py::dict runDict(const CompareRun& run, double max_violation, const CompareReport* report) {
  const SolveResult& r = run.result;
  py::dict d;
  d["optimizer"] = run.optimizer;
  d["run"] = run.run;
  d["seed"] = run.seed;
  d["stochastic"] = run.stochastic;
  d["perturbed_start"] = run.perturbed_start;
  d["variable_names"] = run.variable_names;
  d["start"] = toNumpy(run.start);
  d["status"] = std::string(toString(r.status));
  d["message"] = r.message;
  d["feasible"] = isFeasibleRun(run, max_violation);
  if (report) d["success"] = runSucceeded(run, *report);
  d["objective"] = r.objective;
  d["violation"] = r.max_violation;
  d["kkt_residual"] = r.kkt_residual ? py::object(py::float_(*r.kkt_residual)) : py::object(py::none());
  d["x"] = toNumpy(r.x);
  d["iterations"] = r.iterations;
  d["evaluations"] = run.evaluations;
  d["gradient_evaluations"] = r.gradient_evaluations;
  d["wall_time"] = r.wall_time_s;
  if (report) d["evaluations_to_target"] = evaluationsToTarget(run, *report);
  d["trace"] = traceDict(run.trace);
  d["history"] = historyDict(r.history);
  return d;
}

py::dict summaryDict(const OptimizerSummary& s) {
  py::dict d;
  d["optimizer"] = s.optimizer;
  d["runs"] = s.runs;
  d["feasible_runs"] = s.feasible_runs;
  d["successes"] = s.successes;
  d["success_rate"] = s.success_rate;
  d["median_objective"] = s.median_objective;
  d["best_objective"] = s.best_objective;
  d["worst_objective"] = s.worst_objective;
  d["median_evaluations"] = s.median_evaluations;
  d["median_wall_time"] = s.median_wall_s;
  return d;
}

std::shared_ptr<Comparison> runComparison(const LoadedProblem& problem,
                                          const CompareOptions& options, const py::object& out,
                                          const py::object& progress, const py::object& on_run) {
  auto c = std::make_shared<Comparison>();
  if (!out.is_none())
    c->out = py::str(py::module_::import("os").attr("fspath")(out)).cast<std::string>();
  CallbackBridge bridge;
  CompareCallbacks callbacks;
  callbacks.progress = [&](const std::string& optimizer, int run, const HistoryEntry& e) {
    return bridge.call([&] {
      if (progress.is_none()) return true;
      py::dict d = entryDict(e);
      d["optimizer"] = optimizer;
      d["run"] = run;
      return keepGoing(progress(d));
    });
  };
  callbacks.run_finished = [&](const CompareRun& run) {
    bridge.call([&] {
      if (!on_run.is_none()) on_run(runDict(run, problem.spec.optimizer.max_violation, nullptr));
      return true;
    });
  };
  {
    py::gil_scoped_release release;
    c->report = compareOptimizers(problem.spec, options, callbacks);
  }
  bridge.rethrow();
  if (!c->out.empty()) {
    py::gil_scoped_release release;
    c->plots = writeCompareOutputs(c->out, c->report);
  }
  for (const std::string& w : c->plots.warnings) {
    PyErr_WarnEx(PyExc_RuntimeWarning, ("flexplan: " + w).c_str(), 1);
  }
  return c;
}

void bindComparison(py::module_& m) {
  using C = Comparison;
  py::class_<C, std::shared_ptr<C>>(
      m, "Comparison",
      "The outcome of flexplan.compare(): every run of every optimizer, the best known feasible\n"
      "objective f*, per-optimizer summaries and the Dolan-More performance profile.")
      .def_property_readonly("problem_name", [](const C& c) { return c.report.problem_name; })
      .def_property_readonly("problem_hash", [](const C& c) { return c.report.problem_hash; })
      .def_property_readonly("optimizers", [](const C& c) { return c.report.options.optimizers; })
      .def_property_readonly(
          "max_violation", [](const C& c) { return c.report.max_violation; },
          "The feasibility tolerance every optimizer got.")
      .def_property_readonly("budget", [](const C& c) { return c.report.options.budget.text(); })
      .def_property_readonly(
          "seed", [](const C& c) { return c.report.options.seed; },
          "The base seed as run (run r uses seed + r).")
      .def_property_readonly(
          "interrupted", [](const C& c) { return c.report.interrupted; },
          "A progress callback stopped it; the finished runs are kept.")
      .def_property_readonly(
          "num_variables", [](const C& c) { return c.report.num_variables; },
          "Per optimizer (its problem may have its own variables).")
      .def_property_readonly(
          "best_objective", [](const C& c) { return bestKnownObjective(c.report); },
          "f*: the lowest objective of a feasible run (NaN if none).")
      .def_property_readonly(
          "runs",
          [](const C& c) {
            py::list out;
            for (const CompareRun& run : c.report.runs)
              out.append(runDict(run, c.report.max_violation, &c.report));
            return out;
          },
          "One dict per run, in the order run: optimizer, run, seed, start, status, feasible,\n"
          "success, objective, violation, x, evaluations, evaluations_to_target, trace (best\n"
          "feasible objective so far: numpy evaluations/elapsed/objective), history, ...")
      .def_property_readonly(
          "summary",
          [](const C& c) {
            py::list out;
            for (const OptimizerSummary& s : summarizeComparison(c.report))
              out.append(summaryDict(s));
            return out;
          },
          "One dict per optimizer: runs, feasible_runs, successes, success_rate, median/best/\n"
          "worst objective (feasible runs), median evaluations and wall time.")
      .def(
          "profile",
          [](const C& c, const py::object& taus) {
            const PerformanceProfile p = performanceProfile(c.report);
            py::dict d;
            d["optimizers"] = p.optimizers;
            d["instances"] = p.instances;
            d["cost"] = toNumpy(p.cost);
            d["ratio"] = toNumpy(p.ratio);
            if (!taus.is_none()) {
              const auto tau = taus.cast<std::vector<double>>();
              Eigen::MatrixXd fraction(static_cast<Eigen::Index>(p.optimizers.size()),
                                       static_cast<Eigen::Index>(tau.size()));
              for (Eigen::Index s = 0; s < fraction.rows(); ++s)
                for (Eigen::Index j = 0; j < fraction.cols(); ++j)
                  fraction(s, j) =
                      p.fraction(static_cast<int>(s), tau[static_cast<std::size_t>(j)]);
              d["tau"] = tau;
              d["fraction"] = toNumpy(fraction);
            }
            return d;
          },
          py::arg("tau") = py::none(),
          "The performance profile: optimizers, instances (run indices), cost and ratio\n"
          "(optimizers x instances, inf = never reached the target) and, for a list tau,\n"
          "fraction[s, j] = P_s(tau[j]).")
      .def(
          "csv", [](const C& c) { return compareCsvText(c.report); }, "compare.csv text.")
      .def(
          "history_csv", [](const C& c) { return compareHistoryCsvText(c.report); },
          "compare_history.csv text.")
      .def(
          "markdown", [](const C& c) { return compareMarkdown(c.report); }, "compare.md text.")
      .def(
          "write",
          [](C& c, const py::object& dir) {
            c.out = py::str(py::module_::import("os").attr("fspath")(dir)).cast<std::string>();
            py::gil_scoped_release release;
            c.plots = writeCompareOutputs(c.out, c.report);
            return c.plots.files;
          },
          py::arg("dir"),
          "Writes the comparison's files and plots into dir; returns the PNG names.")
      .def_property_readonly(
          "out", [](const C& c) { return c.out.empty() ? py::object(py::none()) : py::str(c.out); })
      .def_property_readonly("plots", [](const C& c) { return c.plots.files; })
      .def_property_readonly("plot_warnings", [](const C& c) { return c.plots.warnings; })
      .def("__repr__", [](const C& c) {
        return "<flexplan.Comparison " + c.report.problem_name + ": " +
               std::to_string(c.report.options.optimizers.size()) + " optimizers, " +
               std::to_string(c.report.runs.size()) + " runs" +
               (c.report.interrupted ? ", interrupted" : "") + ">";
      });
}

}  // namespace

void bindCompare(py::module_& m) {
  bindComparison(m);
  m.def(
      "compare",
      [](const LoadedProblem& problem, const py::object& optimizers, int runs,
         const py::object& budget, double tolerance, std::optional<unsigned long> seed,
         double perturbation, int threads, const py::object& options, const py::object& out,
         const py::object& progress, const py::object& on_run) {
        const CompareOptions c = compareOptions(optimizers, runs, budget, tolerance, seed,
                                                perturbation, threads, options);
        return runComparison(problem, c, out, progress, on_run);
      },
      py::arg("problem"), py::arg("optimizers"), py::kw_only(), py::arg("runs") = 1,
      py::arg("budget") = py::none(), py::arg("tolerance") = 0.01, py::arg("seed") = py::none(),
      py::arg("perturbation") = 0.1, py::arg("threads") = 1, py::arg("options") = py::none(),
      py::arg("out") = py::none(), py::arg("progress") = py::none(), py::arg("on_run") = py::none(),
      "Runs several optimizers on problem on equal terms, as `flexplan compare` -> Comparison.\n"
      "  optimizers    list of names, e.g. ['ipopt', 'nlopt:LD_SLSQP', 'ga']\n"
      "  runs          runs per optimizer: seeds (GA, NLopt G*) or perturbed starts (local)\n"
      "  budget        per run: 'evaluations=N' / 'seconds=S' or {'evaluations': N}; lifts\n"
      "                the optimizers' own limits. None: each optimizer's own options\n"
      "  tolerance     success: feasible and f - f* <= tolerance |f*|\n"
      "  seed          base seed (default: the file's optimizer.seed)\n"
      "  perturbation  half-width of perturbed starts / variable range\n"
      "  threads       evaluation threads of every optimizer (0: each one's own)\n"
      "  options       {optimizer: {option: value}} over the file's or default options\n"
      "  out           folder for compare.csv, compare_history.csv, compare.md and plots\n"
      "  progress      callable(dict(optimizer, run, iteration, objective, ...)); False stops\n"
      "                (interrupted, finished runs kept). on_run: callable(run dict) after each\n"
      "                run (without success/evaluations_to_target: f* is not known yet).\n"
      "Exceptions in the callbacks, and KeyboardInterrupt, stop it and are raised after it.");
}

}  // namespace flexplan::python
