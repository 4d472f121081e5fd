#pragma once
// flexplan animate RUN_FOLDER [--fps F] [--scale K] [--file NAME.gif]: an animated GIF of a run
// folder's plan (the problem and x from its summary.json), the robot drawn F times a second of
// the record (the settling window after arrival included), elastic deformation magnified K
// times; obstacles and targets as in frames.png; written into the run folder. `solve --animate`
// does the same right after the solve.
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "apps/commands.hpp"
#include "planning/io/run_output.hpp"
#include "planning/kinds/planning_problem.hpp"

namespace flexplan::cli {

struct AnimationSettings {
  double fps = 20.0;   ///< images per second
  double scale = 1.0;  ///< deflection magnification
  std::string file = "animation.gif";
};

struct AnimateOptions {
  std::string run;  ///< run folder
  AnimationSettings animation;
};

/// Adds --fps and --scale (and --file) to a command.
void addAnimationOptions(CLI::App* cmd, AnimationSettings& settings);
CLI::App* addAnimateCommand(CLI::App& app, AnimateOptions& options);
int runAnimate(const AnimateOptions& options);

/// Draws `problem` at x with the settings into dir (setDrawing, record, writeAnimation) and
/// prints what was written or why not.
PlotReport animateRun(const std::filesystem::path& dir, PlanningProblem& problem,
                      const Eigen::VectorXd& x, const AnimationSettings& settings);

}  // namespace flexplan::cli
