#include "planning/robots/robot_registry.hpp"

#include <stdexcept>

#include "planning/kinds/planning_problem.hpp"
#include "planning/kinds/robust_problem.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan {

const std::vector<RobotKind>& robotKinds() {
  static const std::vector<RobotKind> kinds = builtInRobotKinds();
  return kinds;
}

const RobotKind* findRobotKind(std::string_view name) {
  for (const RobotKind& kind : robotKinds()) {
    if (kind.name == name) return &kind;
  }
  return nullptr;
}

std::string robotKindNames() {
  std::string out;
  for (const RobotKind& kind : robotKinds()) out += (out.empty() ? "" : " | ") + kind.name;
  return out;
}

const RobotKind& robotKind(std::string_view name) {
  if (const RobotKind* kind = findRobotKind(name)) return *kind;
  throw std::invalid_argument("robot.type: unknown robot kind \"" + std::string(name) +
                              "\" (registered: " + robotKindNames() + ")");
}

std::string robotKindsWith(const std::function<bool(const RobotKind&)>& has) {
  std::string out;
  for (const RobotKind& kind : robotKinds()) {
    if (has(kind)) out += (out.empty() ? "" : ", ") + kind.name;
  }
  return out;
}

std::unique_ptr<PlanningProblem> makePlanningProblem(const ProblemSpec& spec, const Formulation& formulation) {
  const RobotKind& kind = robotKind(spec.robot_type);
  if (spec.robustness.variants.empty()) return kind.makeProblem(spec, formulation);
  std::vector<std::unique_ptr<PlanningProblem>> members;
  for (const auto& variant : spec.robustness.variants) members.push_back(kind.makeProblem(*variant, formulation));
  return std::make_unique<RobustPlanningProblem>(spec, kind.makeProblem(spec, formulation), std::move(members));
}

std::unique_ptr<PlanningProblem> makePlanningProblem(const ProblemSpec& spec) {
  return makePlanningProblem(spec, formulationFor(spec.optimizer.name));
}

}  // namespace flexplan
