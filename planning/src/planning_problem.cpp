#include "flexplan/planning/planning_problem.hpp"

#include <stdexcept>
#include <type_traits>

#include "flexplan/planning/diff_drive_problem.hpp"
#include "flexplan/planning/flexible_arm_problem.hpp"

namespace flexplan {

Eigen::VectorXd PlanningProblem::lowerBounds() const {
  const auto& vars = variables();
  Eigen::VectorXd lo(static_cast<Eigen::Index>(vars.size()));
  for (std::size_t i = 0; i < vars.size(); ++i) lo[static_cast<Eigen::Index>(i)] = vars[i].lower;
  return lo;
}

Eigen::VectorXd PlanningProblem::upperBounds() const {
  const auto& vars = variables();
  Eigen::VectorXd hi(static_cast<Eigen::Index>(vars.size()));
  for (std::size_t i = 0; i < vars.size(); ++i) hi[static_cast<Eigen::Index>(i)] = vars[i].upper;
  return hi;
}

std::vector<std::string> PlanningProblem::variableNames() const {
  std::vector<std::string> names;
  for (const auto& v : variables()) names.push_back(v.name);
  return names;
}

Eigen::VectorXd PlanningProblem::startPoint() const {
  const auto& vars = variables();
  Eigen::VectorXd x(static_cast<Eigen::Index>(vars.size()));
  for (std::size_t i = 0; i < vars.size(); ++i) x[static_cast<Eigen::Index>(i)] = vars[i].start;
  for (const auto& [name, value] : spec_.initial_guess) {
    std::size_t i = 0;
    while (i < vars.size() && vars[i].name != name) ++i;
    if (i == vars.size()) {
      std::string valid;
      for (const auto& v : vars) valid += (valid.empty() ? "" : ", ") + v.name;
      throw std::invalid_argument("initial_guess." + name + ": no decision variable of that name; " +
                                  "the variables are: " + (valid.empty() ? "(none)" : valid));
    }
    x[static_cast<Eigen::Index>(i)] = value;
  }
  return x;
}

std::unique_ptr<PlanningProblem> makePlanningProblem(const ProblemSpec& spec) {
  return std::visit(
      [&](const auto& robot) -> std::unique_ptr<PlanningProblem> {
        using Robot = std::decay_t<decltype(robot)>;
        if constexpr (std::is_same_v<Robot, FlexibleChainParams>) {
          if (!spec.environment.empty()) {
            throw std::invalid_argument(
                "environment: obstacles and workspaces are not supported for a flexible arm yet");
          }
          return std::make_unique<FlexibleArmProblem>(spec);
        } else if constexpr (std::is_same_v<Robot, DiffDriveRobotSpec>) {
          return std::make_unique<DiffDriveProblem>(spec);
        }
      },
      spec.robot);
}

}  // namespace flexplan
