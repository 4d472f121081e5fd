#pragma once
// Reading back a run folder written by solve / simulate: its summary.json holds the resolved
// problem document (options.problem_yaml) and the decision vector x by variable name.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "planning/spec/problem_spec.hpp"
#include "planning/kinds/planning_problem.hpp"

namespace flexplan::cli {

struct RunFolder {
  std::filesystem::path dir;
  std::string problem_name;         ///< summary.json "problem"."name"
  std::string problem_yaml;         ///< the resolved document of the run
  std::map<std::string, double> x;  ///< decision variables by name
};

/// Reads dir/summary.json. Throws UsageError naming the file when it is missing, not JSON, or
/// lacks the problem document or x.
RunFolder readRunFolder(const std::filesystem::path& dir);

/// The run's problem (its document, with `overrides` applied on top).
ProblemSpec runProblem(const RunFolder& run, const std::vector<std::string>& overrides = {});

/// The run's x in `problem`'s variable order. Variables the run lacks take the problem's start
/// value and are listed in `missing` (e.g. an epigraph bound of another formulation); names the
/// problem lacks are ignored.
Eigen::VectorXd runPoint(const RunFolder& run, const PlanningProblem& problem,
                         std::vector<std::string>& missing);

}  // namespace flexplan::cli
