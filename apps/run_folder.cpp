#include "apps/run_folder.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/commands.hpp"
#include "planning/io/problem_file.hpp"

namespace flexplan::cli {

RunFolder readRunFolder(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "summary.json";
  std::ifstream in(file);
  if (!in)
    throw UsageError("run folder " + dir.string() +
                     ": no summary.json (expected a folder written by solve or simulate)");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(file.string() + ": not JSON (" + e.what() + ")");
  }
  RunFolder run;
  run.dir = dir;
  const auto yaml = j.find("options");
  if (yaml == j.end() || !yaml->contains("problem_yaml") || !(*yaml)["problem_yaml"].is_string()) {
    throw UsageError(file.string() + ": expected options.problem_yaml, the run's problem document");
  }
  run.problem_yaml = (*yaml)["problem_yaml"].get<std::string>();
  if (j.contains("problem") && j["problem"].contains("name"))
    run.problem_name = j["problem"]["name"].get<std::string>();
  if (!j.contains("x") || !j["x"].is_object())
    throw UsageError(file.string() + ": expected \"x\", the decision variables by name");
  for (const auto& [name, value] : j["x"].items()) {
    if (!value.is_number()) throw UsageError(file.string() + ": x." + name + ": expected a number");
    run.x[name] = value.get<double>();
  }
  return run;
}

ProblemSpec runProblem(const RunFolder& run, const std::vector<std::string>& overrides) {
  return loadProblemText(
      run.problem_yaml, (run.dir / "summary.json").string() + " (options.problem_yaml)", overrides);
}

Eigen::VectorXd runPoint(const RunFolder& run, const PlanningProblem& problem,
                         std::vector<std::string>& missing) {
  Eigen::VectorXd x = problem.startPoint();
  const std::vector<std::string> names = problem.variableNames();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto it = run.x.find(names[i]);
    if (it == run.x.end()) {
      missing.push_back(names[i]);
    } else {
      x[static_cast<Eigen::Index>(i)] = it->second;
    }
  }
  return x;
}

}  // namespace flexplan::cli
