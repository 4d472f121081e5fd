#pragma once
// `flexplan accuracy`: the static accuracy study of a robot kind (its RobotKind::accuracy hook),
// generic over kinds; a kind without the hook says so.
//   flexplan accuracy PROBLEM [--grid | --samples N | --q v1,v2,...] [--robots N] [--seed S]
//                     [--out DIR] [--json] [--set key=value]...
// A kind's tables are printed (Markdown) with its metrics and notes, or one JSON object with
// --json, and written as DIR/<table>.md, DIR/<table>.csv, DIR/samples.csv and DIR/summary.json;
// a kind's named values are printed like the inspection verbs (default DIR:
// results/<name>/accuracy).
#include <optional>
#include <string>
#include <vector>

#include "apps/commands.hpp"

namespace CLI {
class App;
}

namespace flexplan::cli {

struct AccuracyCommandOptions {
  ProblemOptions problem;
  bool grid = false;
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
