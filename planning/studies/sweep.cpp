// The public entry point of sweeps: runSweep prepares every case (each case's document loaded
// and posed before anything runs), opens the sweep directory (sweep_resume.cpp) and runs the
// cases (sweep_runner.cpp). The axes and cases are in sweep_grid.cpp, sweep.png in
// sweep_plot.cpp.
#include "planning/studies/sweep.hpp"

#include <fmt/format.h>

#include <exception>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/studies/sweep_internal.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan {
namespace fs = std::filesystem;
using sweep_detail::PreparedSweep;
using sweep_detail::readText;

// =============================================================================================
// Preparation: every case's document loaded and posed before anything runs

namespace {

/// The --optimizer of `solve`: another optimizer than the file's starts from its own defaults,
/// because optimizer.options belong to one back-end; --set optimizer.options.* still apply.
/// Errors at optimizer.name name --optimizer, which is what the user typed.
std::vector<OverrideText> baseSets(const std::string& text, const std::string& path,
                                   const std::vector<std::string>& base,
                                   const std::string& optimizer) {
  std::vector<OverrideText> sets = setOverrides(base);
  if (optimizer.empty()) return sets;
  const OverrideText name{"optimizer.name=" + optimizer, "--optimizer", optimizer};
  if (loadProblemText(text, path, base).optimizer.name != optimizer)
    sets.insert(sets.begin(), {name, {"optimizer.options={}", "--optimizer", optimizer}});
  sets.push_back(name);
  return sets;
}

std::string caseLabel(const SweepCase& c) {
  std::string s;
  for (const std::string& o : c.overrides) s += (s.empty() ? "" : ", ") + o;
  return s;
}

ProblemSpec prepareCase(const std::string& text, const std::string& path,
                        const std::vector<OverrideText>& base, const SweepCase& c, bool simulate) {
  std::vector<OverrideText> sets = base;
  for (const std::string& o : c.overrides) sets.emplace_back(o);
  try {
    ProblemSpec spec = loadProblemText(text, path, sets);
    if (!simulate) validateSolverSpec(spec.optimizer);
    makePlanningProblem(spec)->startPoint();  // posable, initial_guess names valid
    return spec;
  } catch (const std::exception& e) {
    throw std::invalid_argument(
        fmt::format("sweep case {} ({}): {}", c.id, caseLabel(c), e.what()));
  }
}

}  // namespace

PreparedSweep sweep_detail::prepare(const std::string& path, const std::vector<std::string>& base_overrides,
                      const SweepOptions& options) {
  options.validate();
  const std::string text = readText(path);
  if (text.empty() && !fs::exists(path))
    throw std::invalid_argument(fmt::format("sweep: problem file {} not found", path));
  PreparedSweep p;
  const std::vector<OverrideText> base = baseSets(text, path, base_overrides, options.optimizer);
  const ProblemSpec base_spec = loadProblemText(text, path, base);
  p.problem_name = base_spec.name;
  p.base_hash = problemHash(base_spec);
  for (const SweepAxis& a : options.axes) p.keys.push_back(a.key);
  p.cases = sweepCases(options.axes, options.zip);
  p.specs.reserve(p.cases.size());
  for (const SweepCase& c : p.cases)
    p.specs.push_back(prepareCase(text, path, base, c, options.simulate));
  p.dir = options.out_dir.empty() ? fs::path("results") / p.problem_name / "sweep"
                                  : fs::path(options.out_dir);
  return p;
}

SweepReport runSweep(const std::string& problem_path,
                     const std::vector<std::string>& base_overrides, const SweepOptions& options,
                     const SweepProgressCallback& progress, const SweepStopRequest& stop) {
  const PreparedSweep prepared = sweep_detail::prepare(problem_path, base_overrides, options);
  std::vector<std::string> notes;
  std::vector<std::optional<SweepRow>> rows =
      sweep_detail::openSweepDir(prepared, options, problem_path, base_overrides, notes);
  SweepReport report = sweep_detail::runCases(prepared, options, progress, stop, std::move(rows));
  report.notes.insert(report.notes.begin(), notes.begin(), notes.end());
  return report;
}

}  // namespace flexplan
