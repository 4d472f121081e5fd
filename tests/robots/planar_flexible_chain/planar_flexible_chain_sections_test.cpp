// The flexible arm's own keys of the shared objective and simulation sections: their defaults,
// their parsing and checks, and the loader refusing them for other kinds (and the keys other
// kinds take for the arm) with the kinds that take them named.
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_sections.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "planning/io/problem_file.hpp"
#include "support/problem_file_errors.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;
using flexplan::testing::loadFileError;

const std::string kSeed = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";
const std::string kPuma = std::string(FLEXPLAN_TEST_PROBLEMS) + "/puma-point-to-point.yaml";

TEST(PlanarFlexibleChainSections, DefaultsWhereTheFileIsSilent) {
  const ProblemSpec spec = loadProblemFile(kSeed, {"simulation=~"});
  const PlanarFlexibleChainSections& own = planarFlexibleChainSections(spec);
  EXPECT_EQ(own.method, "bdf");
  EXPECT_EQ(own.max_order, 2);
  EXPECT_DOUBLE_EQ(own.residual_window, 1.0);
  EXPECT_EQ(own.sensitivity.method, "simultaneous");
  EXPECT_FALSE(own.sensitivity.error_control);
}

TEST(PlanarFlexibleChainSections, ReadsTheArmsKeys) {
  const ProblemSpec spec = loadProblemFile(
      kSeed, {"objective={terms: [{type: peak_tip_deflection}, {type: residual_vibration, weight: 3}], "
              "settle_time: 0.4, window: [0, 1.5]}",
              "simulation.method=adams", "simulation.max_order=7", "simulation.residual_window=0.25",
              "simulation.sensitivity={method: staggered, rhs: difference_quotient, error_control: true}",
              "limits.residual=3e-5"});
  const PlanarFlexibleChainSections& own = planarFlexibleChainSections(spec);
  EXPECT_EQ(spec.objective.type, "weighted_sum");
  ASSERT_EQ(own.terms.size(), 2u);
  EXPECT_DOUBLE_EQ(own.terms[1].weight, 3.0);
  EXPECT_DOUBLE_EQ(own.settle_time, 0.4);
  EXPECT_DOUBLE_EQ(own.timeAfterArrival(), 0.4);
  ASSERT_TRUE(own.window.has_value());
  EXPECT_DOUBLE_EQ(own.window->second, 1.5);
  EXPECT_EQ(own.method, "adams");
  EXPECT_EQ(own.max_order, 7);
  EXPECT_DOUBLE_EQ(own.residual_window, 0.25);
  EXPECT_EQ(own.sensitivity.method, "staggered");
  EXPECT_EQ(own.sensitivity.rhs, "difference_quotient");
  EXPECT_TRUE(own.sensitivity.error_control);
  ASSERT_TRUE(own.residual_limit.has_value());
  EXPECT_DOUBLE_EQ(*own.residual_limit, 3e-5);
  EXPECT_FALSE(planarFlexibleChainSections(loadProblemFile(kSeed)).residual_limit.has_value());
}

TEST(PlanarFlexibleChainSections, ChecksTheArmsKeysWithTheirPaths) {
  EXPECT_EQ(loadFileError(kSeed, {"simulation.max_order=6"}).key_path, "simulation.max_order");
  EXPECT_EQ(loadFileError(kSeed, {"simulation.sensitivity.rhs=exactly"}).key_path, "simulation.sensitivity.rhs");
  EXPECT_EQ(loadFileError(kSeed, {"objective.settle_time=-1"}).key_path, "objective.settle_time");
  EXPECT_EQ(loadFileError(kSeed, {"objective.terms=[{type: path_length}]"}).key_path, "objective.terms[0].type");
}

TEST(PlanarFlexibleChainSections, OtherKindsRefuseTheArmsKeysNamingTheArm) {
  const auto window = loadFileError(kPuma, {"objective.window=[0, 1]"});
  EXPECT_EQ(window.key_path, "objective.window");
  EXPECT_THAT(window.detail, HasSubstr("not available for robot.type serial_chain"));
  EXPECT_THAT(window.detail, HasSubstr("available for: planar_flexible_chain"));
  const auto method = loadFileError(kPuma, {"simulation.method=adams"});
  EXPECT_EQ(method.key_path, "simulation.method");
  EXPECT_EQ(loadFileError(kPuma, {"limits.residual=1e-5"}).key_path, "limits.residual");
  EXPECT_EQ(loadFileError(kSeed, {"limits.residual=0"}).key_path, "limits.residual");
}

TEST(PlanarFlexibleChainSections, TheArmRefusesTheKeysOnlyOthersTake) {
  const auto scale = loadFileError(kSeed, {"objective.scale=10"});
  EXPECT_EQ(scale.key_path, "objective.scale");
  EXPECT_THAT(scale.detail, HasSubstr("not available for robot.type planar_flexible_chain"));
}

TEST(PlanarFlexibleChainSections, AnotherKindsSpecIsRefusedByName) {
  try {
    planarFlexibleChainSections(loadProblemFile(kPuma));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("got serial_chain"));
  }
}

}  // namespace
}  // namespace flexplan
