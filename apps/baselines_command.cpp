#include "apps/baselines_command.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <stdexcept>

#include "planning/output/gnuplot.hpp"
#include "planning/io/run_output.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/kinds/baselines.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "apps/output_location.hpp"
#include "apps/run_folder.hpp"

namespace flexplan::cli {
namespace {

namespace fs = std::filesystem;

BaselineQuery query(const BaselinesOptions& o, const ProblemSpec& spec) {
  BaselineQuery q;
  q.modes = o.modes;
  q.equal_duration = o.equal_duration;
  q.min_time = o.min_time;
  q.formulation = formulationFor(spec.optimizer.name);
  if (o.run.empty()) return q;
  const RunFolder run = readRunFolder(o.run);
  if (!run.problem_name.empty() && run.problem_name != spec.name) {
    throw UsageError(
        fmt::format("--run {}: a run of problem {}, not {}", o.run, run.problem_name, spec.name));
  }
  std::vector<std::string> missing;
  q.plan_x = runPoint(run, *makePlanningProblem(spec), missing);
  for (const std::string& name : missing) {
    fmt::print(stderr, "flexplan: note: --run has no {}; its start value is used\n", name);
  }
  q.plan_label = "plan (" + fs::path(o.run).lexically_normal().filename().string() + ")";
  return q;
}

}  // namespace

CLI::App* addBaselinesCommand(CLI::App& app, BaselinesOptions& o) {
  auto* cmd = app.add_subcommand(
      "baselines",
      "simulate the practitioner's motions (straight quintic, input shapers) and, "
      "with --run, a run's plan; write a table and an overlay plot");
  cmd->add_option("PROBLEM", o.problem.problem, "problem file, or a name from the problems path")
      ->required();
  cmd->add_option("--set", o.problem.sets,
                  "override a value of the problem file: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
  cmd->add_option("--out", o.out, "output folder (default: results/<name>/baselines)");
  cmd->add_option("--run", o.run, "run folder (solve's) whose plan joins the table");
  cmd->add_option("--modes", o.modes, "lowest modes each shaper is designed on")
      ->check(CLI::Range(1, 2))
      ->capture_default_str();
  cmd->add_flag("--equal-duration", o.equal_duration,
                "add each shaper on a quintic shortened by its delay, so that the shaped motion lasts "
                "exactly the plan's duration (rows <S>@equal)");
  cmd->add_flag("--min-time", o.min_time,
                "add each shaper's shortest shaped quintic within the problem's limits (rows <S>@min-time)");
  return cmd;
}

int runBaselines(const BaselinesOptions& o) {
  const ProblemSpec spec = loadSpec(o.problem.problem, o.problem.sets);
  const auto& baselines = capabilityOffered<BaselinesCapability>(spec, "baselines");
  const BaselineQuery q = query(o, spec);
  // Created, writable and locked before the simulations run, as for solve: a second run into
  // the same folder is refused instead of replacing this one's files.
  const OutputFolder folder = prepareRunFolder(o.out, spec.name, "baselines");
  const fs::path& dir = folder.path();
  const BaselineReport report = baselines.baselines(spec, q);
  const std::string markdown = baselineMarkdown(report);
  writeFileAtomic(dir, "baselines.md", markdown);
  writeFileAtomic(dir, "baselines.csv", baselineCsv(report));
  writeFileAtomic(dir, "baselines.dat", baselineSignalData(report));
  GnuplotScriptOptions script;
  script.file = "baselines.gp";
  script.header = "# flexplan baselines: gnuplot baselines.gp redraws baselines.png\n";
  const PlotReport plots =
      drawGnuplotFigures(dir, script, {{"baselines", baselinePlotScript(report), 1100, 600}});
  fmt::print("{}\n", markdown);
  for (const std::string& w : plots.warnings) fmt::print(stderr, "flexplan: warning: {}\n", w);
  fmt::print("wrote {}\n", dir.string());
  bool all_ok = true;
  for (const BaselineRun& run : report.runs) all_ok = all_ok && run.ok;
  return all_ok ? kExitOk : kExitNotSolved;
}

}  // namespace flexplan::cli
