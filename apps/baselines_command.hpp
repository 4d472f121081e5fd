#pragma once
// flexplan baselines PROBLEM [--out DIR] [--run RUN_FOLDER] [--modes 1|2] [--set ...]: the motions
// a practitioner would run instead of an optimized plan (the robot kind's RobotKind::baselines; a
// kind without them says so, exit 2), each simulated with the problem's model, and with --run the
// plan of that run folder: baselines.md / .csv (one row per motion), baselines.dat and
// baselines.png (the overlay of their signals), baselines.gp (redraws it).
#include <CLI/CLI.hpp>
#include <string>

#include "apps/commands.hpp"

namespace flexplan::cli {

struct BaselinesOptions {
  ProblemOptions problem;
  std::string out;  ///< folder; empty: results/<name>/baselines
  std::string run;  ///< run folder whose plan joins the table; empty: none
  int modes = 1;    ///< modes the shapers are designed on
  bool equal_duration = false;  ///< add each shaper lasting the plan's duration
  bool min_time = false;        ///< add each shaper's shortest limit-respecting motion
};

CLI::App* addBaselinesCommand(CLI::App& app, BaselinesOptions& options);
int runBaselines(const BaselinesOptions& options);

}  // namespace flexplan::cli
