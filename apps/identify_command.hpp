#pragma once
// flexplan identify PROBLEM --data FILE.csv [--weights w1,...] [--out DIR] [--json]: the robot
// kind's parameter identification (RobotKind::identify) from measured data, generic over kinds;
// a kind without it, or a bad data file ("FILE:LINE:COLUMN: ..."), is bad input (exit 2).
// Prints per parameter its name, estimate, standard deviation and nominal value, and the
// weighted regressor's condition number; with --out, writes identification.csv (name, estimate,
// std_dev, nominal) and identification.json (the same plus condition_number, rank, rows,
// residual_rms).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "apps/commands.hpp"

namespace flexplan::cli {

struct IdentifyOptions {
  ProblemOptions problem;
  std::string data;             ///< CSV with the kind's columns
  std::vector<double> weights;  ///< per actuator (kind-defined count); empty: all 1
  std::string out;              ///< empty: print only
  bool json = false;
};

CLI::App* addIdentifyCommand(CLI::App& app, IdentifyOptions& options);
int runIdentify(const IdentifyOptions& options);

}  // namespace flexplan::cli
