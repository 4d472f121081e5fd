#include "apps/identify_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <nlohmann/json.hpp>

#include "apps/cli_checks.hpp"
#include "apps/output_location.hpp"
#include "planning/output/atomic_file.hpp"
#include "planning/output/data_table.hpp"
#include "planning/kinds/identification.hpp"

namespace flexplan::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json reportJson(const ProblemSpec& spec, const IdentificationReport& r) {
  json j;
  j["problem"] = spec.name;
  j["robot_type"] = spec.robot_type;
  j["condition_number"] = number(r.condition_number);
  j["rank"] = r.rank;
  j["rows"] = r.rows;
  j["residual_rms"] = r.residual_rms;
  json params = json::array();
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    params.push_back({{"name", r.names[i]},
                      {"estimate", number(r.estimate(k))},
                      {"std_dev", number(r.std_dev(k))},
                      {"nominal", number(r.nominal(k))}});
  }
  j["parameters"] = params;
  return j;
}

/// Each file whole or absent, as in a run folder; identification.json, the summary, last.
void writeFiles(const fs::path& dir, const json& j, const IdentificationReport& r) {
  std::string csv = "name,estimate,std_dev,nominal\n";
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    csv += fmt::format("{},{:.17g},{:.17g},{:.17g}\n", r.names[i], r.estimate(k), r.std_dev(k),
                       r.nominal(k));
  }
  writeFileAtomic(dir, "identification.csv", csv);
  writeFileAtomic(dir, "identification.json", j.dump(2) + "\n");
}

void printText(const ProblemSpec& spec, const IdentificationReport& r) {
  fmt::print("{}: identified from {} rows, rank {}, condition number {:.6g}, residual RMS {:.6g}\n",
             spec.name, r.rows, r.rank, r.condition_number, r.residual_rms);
  fmt::print("  {:<24} {:>14} {:>12} {:>14}\n", "parameter", "estimate", "std_dev", "nominal");
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    fmt::print("  {:<24} {:>14.8g} {:>12.4g} {:>14.8g}\n", r.names[i], r.estimate(k), r.std_dev(k),
               r.nominal(k));
  }
}

}  // namespace

CLI::App* addIdentifyCommand(CLI::App& app, IdentifyOptions& o) {
  auto* cmd = app.add_subcommand(
      "identify", "identify the model parameters from measured data (weighted least squares)");
  cmd->add_option("PROBLEM", o.problem.problem, "problem file, or a name from the problems path")
      ->required();
  cmd->add_option("--set", o.problem.sets,
                  "override a value of the problem file: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
  cmd->add_option("--data", o.data, "CSV of the measurements (header row; the kind's columns)")
      ->required();
  addNumberList(cmd, "--weights", o.weights, "per-actuator weights, e.g. 1/sigma (default: all 1)")
      ->type_name("W1,W2,...");
  cmd->add_option("--out", o.out, "write identification.csv and identification.json here");
  cmd->add_flag("--json", o.json, "print a JSON object");
  return cmd;
}

int runIdentify(const IdentifyOptions& o) {
  const ProblemSpec spec = loadSpec(o.problem.problem, o.problem.sets);
  const auto& identification = capabilityOffered<IdentificationCapability>(spec, "identify");
  // With --out: created, writable and locked before the data is read and fitted, as for solve:
  // a second run into the same folder is refused instead of replacing this one's files.
  const std::optional<OutputFolder> folder =
      o.out.empty() ? std::nullopt : std::optional<OutputFolder>(prepareOutputFolder(o.out, "--out"));
  IdentifyQuery query;
  query.data = readDataTable(o.data);
  query.weights = o.weights;
  const IdentificationReport report = identification.identify(spec, query);
  const json j = reportJson(spec, report);
  if (folder) writeFiles(folder->path(), j, report);
  if (o.json) {
    fmt::print("{}\n", j.dump(2));
  } else {
    printText(spec, report);
  }
  return kExitOk;
}

}  // namespace flexplan::cli
