#include "apps/robustness_command.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>

#include "apps/output_location.hpp"
#include "apps/run_folder.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/io/run_output.hpp"
#include "planning/output/atomic_file.hpp"
#include "planning/output/gnuplot.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/spec/problem_file_error.hpp"

namespace flexplan::cli {
namespace {

namespace fs = std::filesystem;

constexpr long kMaxValuesPerAxis = 1000;
constexpr std::size_t kMaxVariants = 10000;

double numberIn(const std::string& option, const std::string& part) {
  double value = 0.0;
  const char* end = part.data() + part.size();
  const auto [ptr, ec] = std::from_chars(part.data(), end, value);
  if (part.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw UsageError(fmt::format("--vary {}: expected a number, got \"{}\"", option, part));
  }
  return value;
}

std::vector<std::string> splitColons(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (std::size_t colon; (colon = text.find(':', begin)) != std::string::npos; begin = colon + 1) {
    parts.push_back(text.substr(begin, colon - begin));
  }
  parts.push_back(text.substr(begin));
  return parts;
}

/// "key=value" overrides of one variant.
std::vector<std::string> variantSets(const std::vector<RobustnessAxis>& axes, const std::vector<double>& values) {
  std::vector<std::string> sets;
  for (std::size_t a = 0; a < axes.size(); ++a) sets.push_back(fmt::format("{}={:.17g}", axes[a].key, values[a]));
  return sets;
}

ProblemSpec variantSpec(const RunFolder& run, const std::vector<RobustnessAxis>& axes,
                        const std::vector<double>& values) {
  const std::vector<std::string> sets = variantSets(axes, values);
  try {
    return runProblem(run, sets);
  } catch (const ProblemFileError& e) {
    std::string typed;
    for (const std::string& set : sets) typed += (typed.empty() ? "" : ", ") + set;
    throw UsageError(fmt::format("--vary: {}: {} (the variant {})", e.key_path, e.detail, typed));
  }
}

void writeOutputs(const fs::path& dir, const RobustnessReport& report) {
  writeFileAtomic(dir, "robustness.csv", robustnessCsv(report));
  writeFileAtomic(dir, "robustness.dat", robustnessData(report));
  GnuplotScriptOptions script;
  script.file = "robustness.gp";
  script.header = "# flexplan robustness: gnuplot robustness.gp redraws robustness.png\n";
  const PlotReport plots =
      drawGnuplotFigures(dir, script, {{"robustness", robustnessPlotScript(report), 1000, 600}});
  for (const std::string& w : plots.warnings) fmt::print(stderr, "flexplan: warning: {}\n", w);
}

}  // namespace

RobustnessAxis parseVary(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UsageError(fmt::format("--vary {}: expected KEY=LO:HI:N or KEY=VALUE", text));
  }
  RobustnessAxis axis{text.substr(0, eq), {}};
  const std::vector<std::string> parts = splitColons(text.substr(eq + 1));
  if (parts.size() == 1) {
    axis.values = {numberIn(text, parts[0])};
    return axis;
  }
  if (parts.size() != 3) throw UsageError(fmt::format("--vary {}: expected KEY=LO:HI:N or KEY=VALUE", text));
  const double lo = numberIn(text, parts[0]), hi = numberIn(text, parts[1]);
  long n = 0;
  const auto [ptr, ec] = std::from_chars(parts[2].data(), parts[2].data() + parts[2].size(), n);
  if (parts[2].empty() || ec != std::errc() || ptr != parts[2].data() + parts[2].size() || n < 1 ||
      n > kMaxValuesPerAxis) {
    throw UsageError(fmt::format("--vary {}: expected N, a whole number of values from 1 to {}, got \"{}\"", text,
                                 kMaxValuesPerAxis, parts[2]));
  }
  for (long i = 0; i < n; ++i) axis.values.push_back(n == 1 ? lo : lo + (hi - lo) * static_cast<double>(i) / (n - 1));
  return axis;
}

std::vector<std::vector<double>> varyGrid(const std::vector<RobustnessAxis>& axes) {
  std::vector<std::vector<double>> values;
  for (const RobustnessAxis& axis : axes) values.push_back(axis.values);
  return variantGrid(values);
}

CLI::App* addRobustnessCommand(CLI::App& app, RobustnessOptions& o) {
  auto* cmd = app.add_subcommand(
      "robustness",
      "re-simulate a run's motion on variants of its model (and, with --baselines, the practitioner's motions); "
      "write robustness.csv and the residual vs frequency-ratio plot");
  cmd->add_option("RUN", o.run, "run folder (solve's)")->required();
  cmd->add_option("--vary", o.vary, "a numeric problem key and its values: KEY=LO:HI:N or KEY=VALUE (repeatable: a grid)")
      ->required()
      ->allow_extra_args(false)
      ->type_name("KEY=LO:HI:N");
  cmd->add_flag("--baselines", o.baselines, "also the straight quintic and each input shaper (designed on the nominal model)");
  cmd->add_flag("--equal-duration", o.equal_duration,
                "with --baselines: each shaper on a quintic shortened by its delay, lasting the plan's duration");
  cmd->add_option("--modes", o.modes, "lowest modes each shaper is designed on")
      ->check(CLI::Range(1, 2))
      ->capture_default_str();
  cmd->add_option("--out", o.out, "output folder (default: results/<name>/robustness)");
  return cmd;
}

int runRobustness(const RobustnessOptions& o) {
  if (o.equal_duration && !o.baselines) throw UsageError("--equal-duration needs --baselines");
  std::vector<RobustnessAxis> axes;
  for (const std::string& text : o.vary) axes.push_back(parseVary(text));
  std::size_t combinations = 1;
  for (const RobustnessAxis& axis : axes) combinations *= axis.values.size();
  if (combinations > kMaxVariants) {
    throw UsageError(fmt::format("--vary: {} variants, at most {}", combinations, kMaxVariants));
  }
  const RunFolder run = readRunFolder(o.run);
  const ProblemSpec nominal = runProblem(run);
  const auto& capability = capabilityOffered<RobustnessCapability>(nominal, "robustness");
  std::vector<RobustnessVariant> variants;
  for (const std::vector<double>& values : varyGrid(axes)) variants.push_back({values, variantSpec(run, axes, values)});
  RobustnessQuery query;
  query.formulation = formulationFor(nominal.optimizer.name);
  std::vector<std::string> missing;
  query.plan_x = runPoint(run, *makePlanningProblem(nominal, query.formulation), missing);
  for (const std::string& name : missing) fmt::print(stderr, "flexplan: note: the run has no {}; its start value is used\n", name);
  query.plan_label = "plan (" + fs::path(o.run).lexically_normal().filename().string() + ")";
  query.baselines = o.baselines;
  query.equal_duration = o.equal_duration;
  query.modes = o.modes;
  // Created, writable and locked before the simulations run, as for solve.
  const OutputFolder folder = prepareRunFolder(o.out, nominal.name, "robustness");
  const fs::path& dir = folder.path();
  RobustnessReport report = capability.robustness(nominal, variants, query);
  for (const RobustnessAxis& axis : axes) report.keys.push_back(axis.key);
  writeOutputs(dir, report);
  for (const std::string& note : report.notes) fmt::print("- {}\n", note);
  for (const std::string& line : worstResiduals(report)) fmt::print("{}\n", line);
  fmt::print("wrote {}\n", dir.string());
  bool all_ok = true;
  for (const RobustnessRow& row : report.rows) all_ok = all_ok && row.ok;
  return all_ok ? kExitOk : kExitNotSolved;
}

}  // namespace flexplan::cli
