#include "apps/accuracy_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "apps/cli_checks.hpp"
#include "apps/inspect_command.hpp"
#include "apps/output_location.hpp"
#include "planning/kinds/accuracy.hpp"
#include "planning/output/atomic_file.hpp"

namespace flexplan::cli {
namespace {

using json = nlohmann::ordered_json;

json summaryJson(const ProblemSpec& spec, const AccuracyReport& report) {
  json j;
  j["problem"] = spec.name;
  j["robot_type"] = spec.robot_type;
  for (const auto& [name, value] : report.metrics)
    j[name] = std::isfinite(value) ? json(value) : json(nullptr);
  j["notes"] = report.notes;
  return j;
}

bool hasTables(const AccuracyReport& report) {
  return !report.tables.empty() || report.samples.values.size() > 0 || !report.metrics.empty();
}

/// Each file whole or absent, as in a run folder; summary.json last, so that it is only there
/// when the tables are.
void writeTables(const std::filesystem::path& dir, const ProblemSpec& spec,
                 const AccuracyReport& report) {
  for (const AccuracyTable& t : report.tables) {
    writeFileAtomic(dir, t.name + ".md", "# " + t.title + "\n\n" + t.markdown());
    writeFileAtomic(dir, t.name + ".csv", t.csv());
  }
  if (report.samples.values.size() > 0) writeFileAtomic(dir, "samples.csv", report.samples.csv());
  writeFileAtomic(dir, "summary.json", summaryJson(spec, report).dump(2) + "\n");
}

void printTables(const ProblemSpec& spec, const AccuracyReport& report,
                 const std::filesystem::path& dir) {
  fmt::print("{} ({}): accuracy\n\n", spec.name, spec.robot_type);
  for (const AccuracyTable& t : report.tables) fmt::print("{}\n\n{}\n", t.title, t.markdown());
  for (const auto& [name, value] : report.metrics) fmt::print("  {}: {:.6g}\n", name, value);
  for (const std::string& note : report.notes) fmt::print("  note: {}\n", note);
  fmt::print("written to {}\n", dir.string());
}

AccuracyQuery queryOf(const AccuracyCommandOptions& o, const ProblemSpec& spec) {
  AccuracyQuery query;
  query.grid = o.grid;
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
  try {
    query.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return query;
}

}  // namespace

CLI::App* addAccuracyCommand(CLI::App& app, AccuracyCommandOptions& o) {
  auto* cmd = app.add_subcommand(
      "accuracy",
      "static accuracy study: real robots with geometric errors, at one configuration (--q), "
      "over the file's pose grid (--grid) or random workspace poses (--samples)");
  cmd->add_option("PROBLEM", o.problem.problem, "problem file, or a name from the problems path")
      ->required();
  cmd->add_option("--set", o.problem.sets,
                  "override a value of the problem file: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
  auto* grid = cmd->add_flag("--grid", o.grid, "the problem file's pose grid");
  auto* samples = cmd->add_option("--samples", o.samples,
                                  "this many random workspace poses (default: the file's study)")
                      ->check(CLI::PositiveNumber);
  auto* q = addNumberList(cmd, "--q", o.q, "one joint configuration instead");
  grid->excludes(samples)->excludes(q);
  samples->excludes(q);
  cmd->add_option("--robots", o.robots, "Monte Carlo real robots (default: the problem file's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o.seed, "seed of the random poses and draws (default: the file's)");
  cmd->add_option("--out", o.out, "folder of the study's files (default: results/<name>/accuracy)");
  cmd->add_flag("--json", o.json, "print a JSON object");
  return cmd;
}

namespace {

int reportAccuracy(const AccuracyCommandOptions& o, const ProblemSpec& spec,
                   const AccuracyReport& report, const std::filesystem::path& dir) {
  for (const std::string& warning : report.warnings) fmt::print(stderr, "warning: {}\n", warning);
  if (hasTables(report)) {
    writeTables(dir, spec, report);
    if (o.json && report.values.items.empty()) {
      fmt::print("{}\n", summaryJson(spec, report).dump(2));
      return kExitOk;
    }
    if (!o.json) printTables(spec, report, dir);
  }
  if (!o.json) {
    for (const std::string& line : report.lines) fmt::print("{}\n", line);
    for (const std::string& file : report.files) fmt::print("wrote {}\n", (dir / file).string());
  }
  if (report.values.items.empty()) return kExitOk;
  return printReport(spec, "accuracy", report.values, o.json);
}

}  // namespace

int runAccuracyCommand(const AccuracyCommandOptions& o) {
  const ProblemSpec spec = loadSpec(o.problem.problem, o.problem.sets);
  const auto& study = capabilityOffered<AccuracyCapability>(spec, "accuracy");
  AccuracyQuery query = queryOf(o, spec);
  // Created, writable and locked before the study (many Monte Carlo robots) runs, as for solve:
  // a second study into the same folder is refused instead of replacing this one's files.
  const OutputFolder folder = prepareRunFolder(o.out, spec.name, "accuracy");
  query.out_dir = folder.path().string();
  return reportAccuracy(o, spec, study.accuracy(spec, query), folder.path());
}

}  // namespace flexplan::cli
