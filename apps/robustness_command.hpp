#pragma once
// flexplan robustness RUN --vary KEY=LO:HI:N [--vary ...] [--baselines] [--modes 1|2] [--out DIR]:
// the run folder's recorded motion re-simulated (not re-planned) on variants of its problem's
// model — every combination of the varied keys' values, a grid — and with --baselines the
// practitioner's motions beside it (the robot kind's RobustnessCapability; a kind without it
// says so, exit 2). Writes robustness.csv (one row per variant and motion), robustness.dat,
// robustness.png (residual vs frequency ratio, one curve per motion, the 5 % line of the
// unshaped motion's residual) and robustness.gp (redraws it).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "planning/kinds/robustness.hpp"

namespace flexplan::cli {

struct RobustnessOptions {
  std::string run;                 ///< run folder (solve's)
  std::vector<std::string> vary;   ///< KEY=LO:HI:N, one per axis
  bool baselines = false;
  bool equal_duration = false;  ///< with --baselines: each shaper lasting the plan's duration
  int modes = 1;
  std::string out;                 ///< folder; empty: results/<name>/robustness
};

/// One --vary text as an axis: KEY=LO:HI:N (N >= 1 values from LO to HI, evenly spaced; N = 1
/// gives LO) or KEY=V (one value). Throws UsageError naming the option as typed.
RobustnessAxis parseVary(const std::string& text);
/// Every combination of the axes' values, the first axis slowest.
std::vector<std::vector<double>> varyGrid(const std::vector<RobustnessAxis>& axes);

CLI::App* addRobustnessCommand(CLI::App& app, RobustnessOptions& options);
int runRobustness(const RobustnessOptions& options);

}  // namespace flexplan::cli
