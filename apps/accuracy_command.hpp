#pragma once
// `flexplan accuracy`: the static accuracy study of a robot kind (its RobotKind::accuracy hook),
// generic over kinds; a kind without the hook says so.
//   flexplan accuracy PROBLEM [--samples N | --q v1,v2,...] [--robots N] [--seed S] [--out DIR]
//                     [--json] [--set key=value]...
// One configuration (--q) prints its named results; random poses (--samples, or the file's
// count) also write the study's files to DIR (default: results/<name>/accuracy).
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"

namespace CLI {
class App;
}

namespace flexplan::cli {

struct AccuracyCommandOptions {
  ProblemOptions problem;
  int samples = 0;
  std::vector<double> q;
  std::optional<int> robots;
  std::optional<unsigned long> seed;
  std::string out;  ///< empty: results/<name>/accuracy
  bool json = false;
};

CLI::App* addAccuracyCommand(CLI::App& app, AccuracyCommandOptions& options);
int runAccuracyCommand(const AccuracyCommandOptions& options);

}  // namespace flexplan::cli
