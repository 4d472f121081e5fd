#pragma once
// `flexplan sweep`: a parameter sweep of one problem (planning/sweep.hpp does the work).
//   flexplan sweep PROBLEM --grid key=v1,v2,... [--grid key=lo:hi:n[:log]]... [--zip] [-j N]
//                  [--simulate] [--optimizer NAME] [--set k=v]... [--out DIR] [--plot]
//                  [--case-plots] [--fresh] [--quiet]
// Exit codes: 0 every case finished and succeeded; 1 interrupted (Ctrl-C) or some case did not
// succeed (sweep.csv says which); 2 bad input (a --grid, a key, a value, zip lengths, a
// results folder holding a different sweep).
#include <string>
#include <vector>

#include "apps/commands.hpp"

namespace CLI {
class App;
}

namespace flexplan::cli {

struct SweepCommandOptions {
  ProblemOptions problem;          ///< PROBLEM and the base --set overrides
  std::vector<std::string> grids;  ///< --grid arguments, in order
  bool zip = false;
  int jobs = 1;
  bool simulate = false;
  std::string optimizer;  ///< empty: the problem's
  std::string out;        ///< empty: results/<name>/sweep
  bool plot = false;
  bool case_plots = false;
  bool fresh = false;
  bool quiet = false;
};

/// Adds the `sweep` subcommand to `app`, parsing into `options`.
CLI::App* addSweepCommand(CLI::App& app, SweepCommandOptions& options);

int runSweepCommand(const SweepCommandOptions& options);

}  // namespace flexplan::cli
