#include "accuracy_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>

#include "inspect_command.hpp"
#include "planning/robots/robot_kind.hpp"

namespace flexplan::cli {

CLI::App* addAccuracyCommand(CLI::App& app, AccuracyCommandOptions& o) {
  auto* cmd = app.add_subcommand("accuracy",
                                 "static accuracy of the kinematic error model: one configuration "
                                 "(--q) or random workspace poses (--samples)");
  cmd->add_option("PROBLEM", o.problem.problem, "problem file, or a name from the problems path")
      ->required();
  cmd->add_option("--set", o.problem.sets,
                  "override a value of the problem file: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
  auto* samples = cmd->add_option("--samples", o.samples,
                                  "random workspace poses (default: the problem file's)")
                      ->check(CLI::PositiveNumber);
  auto* q = cmd->add_option("--q", o.q, "one joint configuration instead")
                ->delimiter(',')
                ->allow_extra_args(false)
                ->type_name("V1,V2,...");
  q->excludes(samples);
  cmd->add_option("--robots", o.robots, "Monte Carlo real robots per pose")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o.seed, "seed of the random poses and draws");
  cmd->add_option("--out", o.out, "folder of the study's files (default: results/<name>/accuracy)");
  cmd->add_flag("--json", o.json, "print a JSON object");
  return cmd;
}

int runAccuracyCommand(const AccuracyCommandOptions& o) {
  const ProblemSpec spec = loadSpec(o.problem.problem, o.problem.sets);
  const RobotKind& kind = robotKind(spec.robot_type);
  if (!kind.accuracy) {
    throw UsageError(
        fmt::format("accuracy: not available for robot.type {} (available for: {})", kind.name,
                    robotKindsWith([](const RobotKind& k) { return bool(k.accuracy); })));
  }
  AccuracyQuery query;
  query.samples = o.samples;
  query.robots = o.robots;
  query.seed = o.seed;
  if (!o.q.empty()) {
    const int n = spec.robot->joints();
    if (o.q.size() != static_cast<std::size_t>(n)) {
      throw UsageError(
          fmt::format("--q: expected {} values (one per joint), got {}", n, o.q.size()));
    }
    query.q = Eigen::Map<const Eigen::VectorXd>(o.q.data(), n);
  }
  query.out_dir = o.out.empty() ? "results/" + spec.name + "/accuracy" : o.out;
  query.validate();
  const AccuracyReport report = kind.accuracy(spec, query);
  if (!o.json) {
    for (const std::string& line : report.lines) fmt::print("{}\n", line);
    for (const std::string& file : report.files) fmt::print("wrote {}/{}\n", query.out_dir, file);
  }
  for (const std::string& warning : report.warnings) fmt::print(stderr, "warning: {}\n", warning);
  return printReport(spec, "accuracy", report.values, o.json);
}

}  // namespace flexplan::cli
