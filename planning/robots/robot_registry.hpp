#pragma once
// The robot-kind registry: the kinds built into flexplan (registered_kinds.cpp, one line per
// kind) and the lookups generic code uses instead of naming a kind. The loader, the commands,
// compare, sweep and Python go through it; nothing else enumerates the kinds.
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "planning/kinds/planning_problem.hpp"
#include "planning/kinds/robot_kind.hpp"

namespace flexplan {

/// The registered kinds, in registration order (registered_kinds.cpp).
const std::vector<RobotKind>& robotKinds();
/// The kind named `name`, or nullptr.
const RobotKind* findRobotKind(std::string_view name);
/// The kind named `name`; throws std::invalid_argument listing the registered kinds.
const RobotKind& robotKind(std::string_view name);
/// "a | b | c" of the registered kinds.
std::string robotKindNames();
/// The names of the kinds for which `has` is true, "a, b" (for "available for ..." messages).
std::string robotKindsWith(const std::function<bool(const RobotKind&)>& has);
/// The names of the kinds that provide `Capability`, "a, b".
template <class Capability>
std::string robotKindsWith() {
  return robotKindsWith([](const RobotKind& kind) { return kind.capability<Capability>() != nullptr; });
}

/// The kinds built into flexplan: defined in registered_kinds.cpp, one line per kind.
std::vector<RobotKind> builtInRobotKinds();

/// Builds the planning problem of spec.robot_type's kind, posed as `formulation` asks. Throws
/// std::invalid_argument when the spec cannot be posed (e.g. no goal), naming the section.
std::unique_ptr<PlanningProblem> makePlanningProblem(const ProblemSpec& spec, const Formulation& formulation);
/// As above, posed for spec.optimizer (its abilities in the solver registry).
std::unique_ptr<PlanningProblem> makePlanningProblem(const ProblemSpec& spec);

}  // namespace flexplan
