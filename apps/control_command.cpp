#include "apps/control_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/output_location.hpp"
#include "planning/kinds/control.hpp"
#include "planning/robots/robot_registry.hpp"

namespace flexplan::cli {
namespace {

namespace fs = std::filesystem;

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " | ") + n;
  return out;
}

const RobotKind& controlledKind(const ProblemSpec& spec, const std::string& controller) {
  const RobotKind& kind = kindOffering(spec, "--controller", [](const RobotKind& k) {
    return k.capability<ControlCapability>() != nullptr;
  });
  const auto& control = *kind.capability<ControlCapability>();
  if (std::find(control.controllers.begin(), control.controllers.end(), controller) ==
      control.controllers.end()) {
    throw UsageError(fmt::format("--controller: expected {} for robot.type {}, got '{}'",
                                 joined(control.controllers), kind.name, controller));
  }
  return kind;
}

void writeTable(const fs::path& file, const ControlledRun& run) {
  std::ofstream out(file);
  for (std::size_t c = 0; c < run.columns.size(); ++c) out << (c ? "," : "") << run.columns[c];
  out << '\n';
  for (Eigen::Index r = 0; r < run.table.rows(); ++r) {
    for (Eigen::Index c = 0; c < run.table.cols(); ++c)
      out << (c ? "," : "") << fmt::format("{:.17g}", run.table(r, c));
    out << '\n';
  }
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

void writeSummary(const fs::path& file, const ProblemSpec& spec, const std::string& controller,
                  const ControlledRun& run) {
  nlohmann::ordered_json j;
  j["problem"] = spec.name;
  j["robot_type"] = spec.robot_type;
  j["controller"] = controller;
  j["ok"] = run.ok;
  j["message"] = run.message;
  for (const ReportItem& item : run.summary.items) j[item.name] = item.value(0, 0);
  std::ofstream(file) << j.dump(2) << '\n';
}

}  // namespace

int runControlledSimulate(const SimulateOptions& options) {
  if (!options.x.empty() || !options.to.empty())
    throw UsageError("--controller: not combined with --x or --to");
  const ProblemSpec spec = loadSpec(options.problem.problem, options.problem.sets);
  const RobotKind& kind = controlledKind(spec, options.controller);
  // Created and locked before the run, as solve and simulate do: a second run into the same
  // folder is refused up front instead of replacing this one's files.
  const OutputFolder folder = prepareRunFolder(options.out, spec.name, "simulate-" + options.controller);
  const fs::path& dir = folder.path();
  const ControlledRun run = kind.capability<ControlCapability>()->simulate(spec, options.controller);
  if (run.table.rows() > 0) writeTable(dir / "trajectory.csv", run);
  writeSummary(dir / "summary.json", spec, options.controller, run);
  fmt::print("{}: {} with {}\n", spec.name,
             run.ok ? "simulated" : "simulation failed: " + run.message, options.controller);
  for (const ReportItem& item : run.summary.items) {
    fmt::print("  {:<18} {:.6g} {}\n", item.name, item.value(0, 0), item.unit);
  }
  fmt::print("run folder: {}\n", dir.string());
  return run.ok ? kExitOk : kExitNotSolved;
}

}  // namespace flexplan::cli
