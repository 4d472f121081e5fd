// The robot-kind registry (robot_registry.cpp, registered_kinds.cpp): every registered kind is
// complete and used by a named problem, lookups by name, capability queries, and the problem of
// a spec posed by its kind.
#include "planning/robots/robot_registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/io/problem_search.hpp"
#include "planning/kinds/inspection.hpp"
#include "planning/kinds/modes.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

std::vector<std::string> problemNames() { return listProblems({FLEXPLAN_TEST_PROBLEMS}); }

ProblemSpec load(const std::string& name, const std::vector<std::string>& sets = {}) {
  return loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/" + name + ".yaml", sets);
}

TEST(RobotRegistry, NamesAndLookupsAgree) {
  std::vector<std::string> names;
  for (const RobotKind& kind : robotKinds()) names.push_back(kind.name);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size()) << "a name twice";
  for (const std::string& name : names) {
    ASSERT_NE(findRobotKind(name), nullptr) << name;
    EXPECT_EQ(&robotKind(name), findRobotKind(name));
    EXPECT_THAT(robotKindNames(), HasSubstr(name));
  }
  EXPECT_EQ(findRobotKind("hexapod"), nullptr);
  try {
    robotKind("hexapod");
    FAIL() << "an unknown kind was found";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown robot kind \"hexapod\""));
    EXPECT_THAT(e.what(), HasSubstr("planar_flexible_chain"));
  }
}

TEST(RobotRegistry, KindsWithACapabilityAreListed) {
  // Only the flexible chain has elastic modes; every kind has the inspection verbs.
  EXPECT_EQ(robotKindsWith<ModesCapability>(), "planar_flexible_chain");
  const std::string with_kinematics = robotKindsWith<KinematicsCapability>();
  for (const RobotKind& kind : robotKinds()) EXPECT_THAT(with_kinematics, HasSubstr(kind.name));
  EXPECT_EQ(robotKindsWith([](const RobotKind&) { return false; }), "");
}

TEST(RobotRegistry, ACapabilityCannotBeProvidedTwice) {
  RobotKind kind;
  kind.name = "test";
  kind.provide(ModesCapability{[](const ProblemSpec&, const ModesQuery&) { return std::vector<double>{1.0}; }});
  ASSERT_NE(kind.capability<ModesCapability>(), nullptr);
  EXPECT_EQ(kind.capability<KinematicsCapability>(), nullptr);
  EXPECT_THROW(kind.provide(ModesCapability{}), std::logic_error);
}

TEST(RobotRegistry, MakePlanningProblemPosesTheSpecsKind) {
  const ProblemSpec spec = load("diffdrive-parking");
  const auto problem = makePlanningProblem(spec);
  ASSERT_NE(problem, nullptr);
  EXPECT_EQ(problem->spec().robot_type, "differential_drive");
  EXPECT_EQ(problem->numVariables(), static_cast<int>(problem->variables().size()));
  EXPECT_GT(problem->numVariables(), 0);
}

TEST(RobotRegistry, EveryKindIsCompleteAndHasANamedProblem) {
  std::set<std::string> used;
  for (const std::string& name : problemNames()) used.insert(load(name).robot_type);
  for (const RobotKind& kind : robotKinds()) {
    SCOPED_TRACE(kind.name);
    EXPECT_FALSE(kind.summary.empty());
    EXPECT_NE(kind.schema, nullptr);
    EXPECT_TRUE(kind.parse && kind.makeProblem && kind.recordColumns);
    EXPECT_FALSE(kind.rules.objectives.empty());
    EXPECT_FALSE(kind.rules.gradients.empty());
    EXPECT_TRUE(kind.capability<KinematicsCapability>() && kind.capability<DynamicsCapability>()) << "every kind answers the inspection verbs";
    EXPECT_TRUE(used.count(kind.name)) << "no file in problems/ uses robot.type " << kind.name;
  }
}

TEST(RobotRegistry, UnknownTypeIsAnErrorListingTheRegisteredKinds) {
  try {
    load("yue2002-frm3", {"robot.type=hexapod"});
    FAIL() << "an unknown robot.type was accepted";
  } catch (const ProblemFileError& e) {
    EXPECT_EQ(e.key_path, "robot.type");
    for (const RobotKind& kind : robotKinds()) EXPECT_THAT(e.detail, HasSubstr(kind.name));
  }
  EXPECT_THROW(robotKind("hexapod"), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
