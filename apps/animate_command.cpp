#include "apps/animate_command.hpp"

#include <fmt/format.h>

#include "planning/io/animation.hpp"
#include "apps/run_folder.hpp"
#include "planning/robots/robot_registry.hpp"

namespace flexplan::cli {

void addAnimationOptions(CLI::App* cmd, AnimationSettings& s) {
  cmd->add_option("--fps", s.fps, "images per second of the animation")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  cmd->add_option("--scale", s.scale, "magnify the elastic deflection K times in the drawings")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

CLI::App* addAnimateCommand(CLI::App& app, AnimateOptions& o) {
  auto* cmd =
      app.add_subcommand("animate", "write an animated GIF of a run folder's plan into the folder");
  cmd->add_option("RUN_FOLDER", o.run, "a folder written by solve or simulate")->required();
  addAnimationOptions(cmd, o.animation);
  cmd->add_option("--file", o.animation.file, "file name in the run folder")->capture_default_str();
  return cmd;
}

PlotReport animateRun(const std::filesystem::path& dir, PlanningProblem& problem,
                      const Eigen::VectorXd& x, const AnimationSettings& s) {
  AnimationOptions options;
  options.fps = s.fps;
  options.file = s.file;
  options.title = problem.spec().name;
  options.deflection_scale = s.scale;
  options.validate();
  problem.setDrawing({s.fps, s.scale});
  const RunRecord record = recordAt(problem, x);
  PlotReport report = writeAnimation(dir, record, options);
  for (const std::string& w : report.warnings) fmt::print(stderr, "flexplan: warning: {}\n", w);
  for (const std::string& f : report.files) {
    fmt::print("{:<16} {} ({} images)\n", "animation", (dir / f).string(), record.frames.size());
  }
  return report;
}

int runAnimate(const AnimateOptions& o) {
  const RunFolder run = readRunFolder(o.run);
  const ProblemSpec spec = runProblem(run);
  const auto problem = makePlanningProblem(spec);
  std::vector<std::string> missing;
  const Eigen::VectorXd x = runPoint(run, *problem, missing);
  for (const std::string& name : missing)
    fmt::print(stderr, "flexplan: note: the run has no {}; its start value is used\n", name);
  const PlotReport report = animateRun(run.dir, *problem, x, o.animation);
  return report.files.empty() ? kExitNotSolved : kExitOk;
}

}  // namespace flexplan::cli
