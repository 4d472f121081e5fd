// flexplan.sweep() and flexplan.Sweep: one problem file solved (or simulated) once per grid case,
// resumable, on several threads (sweep.hpp), exactly as `flexplan sweep`.
//
// runSweep() calls its callbacks from worker threads, where Python cannot see Ctrl-C. So the
// sweep runs on its own thread while the calling (main) thread waits with the GIL released and
// looks for Ctrl-C every 100 ms; a KeyboardInterrupt, an exception in the progress callback or a
// False from it asks the sweep to stop (finished cases stay recorded for a resume), and the
// exception is raised once the sweep thread has returned.
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <future>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "planning/studies/sweep.hpp"

namespace flexplan::python {
namespace {

struct SweepOutcome {
  SweepReport report;
  std::vector<SweepAxis> axes;
  bool zip = false;
  PlotReport plot;
};

/// {key: [values] | "V1,V2" | "LO:HI:N[:log]"} or ["KEY=...", ...] (the command's --grid).
std::vector<SweepAxis> gridArg(const py::object& grid) {
  std::vector<SweepAxis> axes;
  if (py::isinstance<py::dict>(grid)) {
    for (const auto& [k, v] : grid.cast<py::dict>()) {
      const std::string key = py::str(k).cast<std::string>();
      if (py::isinstance<py::str>(v)) {
        axes.push_back(parseGridArgument(key + "=" + v.cast<std::string>()));
        continue;
      }
      const py::object values = py::hasattr(v, "tolist") ? py::object(v.attr("tolist")())
                                                         : py::reinterpret_borrow<py::object>(v);
      if (!py::isinstance<py::list>(values) && !py::isinstance<py::tuple>(values)) {
        throw py::type_error("grid[" + key +
                             "]: expected a list of values or a \"LO:HI:N\" string");
      }
      SweepAxis axis{key, {}, SweepAxis::Spacing::List};
      for (const auto& value : values) axis.values.push_back(yamlText(value, "grid[" + key + "]"));
      axes.push_back(std::move(axis));
    }
    return axes;
  }
  if (py::isinstance<py::list>(grid) || py::isinstance<py::tuple>(grid)) {
    for (const auto& item : grid)
      axes.push_back(parseGridArgument(py::str(item).cast<std::string>()));
    return axes;
  }
  throw py::type_error(
      "grid: expected {key: [values] or \"LO:HI:N\"} or a list of \"KEY=...\" strings");
}

py::dict progressDict(const SweepProgress& p) {
  py::dict d;
  d["total"] = p.total;
  d["finished"] = p.finished;
  d["resumed"] = p.resumed;
  d["failures"] = p.failures;
  d["running"] = p.running;
  d["elapsed"] = p.elapsed_s;
  d["eta"] = p.eta_s;
  return d;
}

py::dict rowDict(const SweepRow& row, const SweepReport& report) {
  py::dict d;
  d["case"] = row.sweep_case.index;
  d["id"] = row.sweep_case.id;
  for (std::size_t j = 0; j < report.keys.size() && j < row.sweep_case.values.size(); ++j) {
    d[py::str(report.keys[j])] = documentValue(row.sweep_case.values[j], "");
  }
  d["status"] = row.status;
  d["success"] = row.success;
  d["objective"] = row.objective;
  d["violation"] = row.violation;
  d["evaluations"] = row.evaluations;
  d["wall_time"] = row.wall_s;
  d["folder"] = (std::filesystem::path(report.dir) / row.folder).string();
  return d;
}

/// Runs the sweep on its own thread; the calling thread watches for Ctrl-C (see the top).
SweepReport runWatched(const LoadedProblem& problem, const std::vector<std::string>& base,
                       const SweepOptions& options, const py::object& progress) {
  CallbackBridge bridge;
  std::atomic<bool> stop_asked{false};
  const SweepProgressCallback report = [&](const SweepProgress& p) {
    if (progress.is_none()) return;
    if (!bridge.call([&] { return keepGoing(progress(progressDict(p))); })) stop_asked.store(true);
  };
  const SweepStopRequest stop = [&] { return stop_asked.load() || bridge.failed(); };
  std::future<SweepReport> done;
  {
    py::gil_scoped_release release;
    done = std::async(std::launch::async,
                      [&] { return runSweep(problem.path, base, options, report, stop); });
    while (done.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      bridge.call([] { return true; });  // KeyboardInterrupt is stored, and stops the sweep
    }
  }
  SweepReport result = done.get();  // rethrows what runSweep threw (bad key, unwritable file)
  bridge.rethrow();
  return result;
}

void bindSweepClass(py::module_& m) {
  using S = SweepOutcome;
  py::class_<S, std::shared_ptr<S>>(
      m, "Sweep",
      "The outcome of flexplan.sweep(): one row per finished case (= sweep.csv), in case order.")
      .def_property_readonly(
          "dir", [](const S& s) { return s.report.dir; }, "The sweep directory.")
      .def_property_readonly("problem_name", [](const S& s) { return s.report.problem_name; })
      .def_property_readonly(
          "keys", [](const S& s) { return s.report.keys; }, "Swept key paths.")
      .def_property_readonly("total", [](const S& s) { return s.report.total; })
      .def_property_readonly(
          "resumed", [](const S& s) { return s.report.resumed; },
          "Cases finished by an earlier run of the same sweep (skipped).")
      .def_property_readonly("ran", [](const S& s) { return s.report.ran; })
      .def_property_readonly("failures", [](const S& s) { return s.report.failures; })
      .def_property_readonly("interrupted", [](const S& s) { return s.report.interrupted; })
      .def_property_readonly("complete", [](const S& s) { return s.report.complete(); })
      .def_property_readonly("notes", [](const S& s) { return s.report.notes; })
      .def_property_readonly(
          "rows",
          [](const S& s) {
            py::list out;
            for (const SweepRow& row : s.report.rows) out.append(rowDict(row, s.report));
            return out;
          },
          "One dict per finished case: case, id, each swept key with its value (parsed from\n"
          "YAML), status, success, objective, violation, evaluations, wall_time, folder (the\n"
          "case's run folder). pandas.DataFrame(sweep.rows) makes a table of it.")
      .def(
          "csv", [](const S& s) { return sweepCsvText(s.report.keys, s.report.rows); },
          "sweep.csv text.")
      .def(
          "plot",
          [](S& s) {
            py::gil_scoped_release release;
            s.plot = writeSweepPlot(s.report, s.axes, s.zip);
            return s.plot.files;
          },
          "Writes sweep.png into the sweep directory (gnuplot); returns the files written.")
      .def_property_readonly("plots", [](const S& s) { return s.plot.files; })
      .def_property_readonly("plot_warnings", [](const S& s) { return s.plot.warnings; })
      .def("__len__", [](const S& s) { return s.report.rows.size(); })
      .def("__repr__", [](const S& s) {
        return "<flexplan.Sweep " + s.report.problem_name + ": " +
               std::to_string(s.report.rows.size()) + "/" + std::to_string(s.report.total) +
               " cases, " + std::to_string(s.report.failures) + " failures" +
               (s.report.interrupted ? ", interrupted" : "") + ", in " + s.report.dir + ">";
      });
}

}  // namespace

void bindSweep(py::module_& m) {
  bindSweepClass(m);
  m.def(
      "sweep",
      [](const LoadedProblem& problem, const py::object& grid, bool zip, int jobs, bool simulate,
         const std::optional<std::string>& optimizer, const py::object& options,
         const py::object& out, bool case_plots, bool fresh, bool plot,
         const py::object& progress) {
        auto s = std::make_shared<SweepOutcome>();
        s->axes = gridArg(grid);
        s->zip = zip;
        SweepOptions o;
        o.axes = s->axes;
        o.zip = zip;
        o.jobs = jobs;
        o.simulate = simulate;
        o.optimizer = optimizer.value_or("");
        if (!out.is_none())
          o.out_dir = py::str(py::module_::import("os").attr("fspath")(out)).cast<std::string>();
        o.case_plots = case_plots;
        o.fresh = fresh;
        o.validate();
        std::vector<std::string> base = problem.overrides;
        if (!options.is_none()) {
          if (!py::isinstance<py::dict>(options))
            throw py::type_error("options: expected a dict {name: value}");
          for (const auto& [k, v] : options.cast<py::dict>()) {
            const std::string key = py::str(k).cast<std::string>();
            base.push_back("optimizer.options." + key + "=" + yamlText(v, "options." + key));
          }
        }
        s->report = runWatched(problem, base, o, progress);
        if (plot) {
          py::gil_scoped_release release;
          s->plot = writeSweepPlot(s->report, s->axes, s->zip);
        }
        for (const std::string& w : s->plot.warnings) {
          PyErr_WarnEx(PyExc_RuntimeWarning, ("flexplan: " + w).c_str(), 1);
        }
        return s;
      },
      py::arg("problem"), py::arg("grid"), py::kw_only(), py::arg("zip") = false,
      py::arg("jobs") = 1, py::arg("simulate") = false, py::arg("optimizer") = py::none(),
      py::arg("options") = py::none(), py::arg("out") = py::none(), py::arg("case_plots") = false,
      py::arg("fresh") = false, py::arg("plot") = false, py::arg("progress") = py::none(),
      "Solves problem once per grid case, as `flexplan sweep` -> Sweep.\n"
      "  grid        {key: [values]} (written as YAML) or {key: \"LO:HI:N\" | \"LO:HI:N:log\" |\n"
      "              \"V1,V2\"} or [\"KEY=...\"] (the command's --grid); product of the axes,\n"
      "              last fastest, or zip=True\n"
      "  jobs        cases at once (each then runs its optimizer single-threaded)\n"
      "  simulate    simulate each case's start point instead of solving\n"
      "  optimizer   another optimizer than the file's starts from its defaults; options: dict\n"
      "              of optimizer options applied to every case\n"
      "  out         sweep directory (default results/<name>/sweep); a rerun of the same sweep\n"
      "              resumes, fresh=True discards a different one; case_plots: gnuplot figures\n"
      "              per case; plot: sweep.png\n"
      "  progress    callable(dict(total, finished, resumed, failures, running, elapsed, eta)),\n"
      "              from worker threads; False stops the sweep (interrupted, resumable).\n"
      "Exceptions in progress, and KeyboardInterrupt, stop the sweep and are raised after it.\n"
      "The problem's file is read again by path, with problem.overrides applied first.");
}

}  // namespace flexplan::python
