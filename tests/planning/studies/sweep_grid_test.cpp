// The sweep's grid (sweep_grid.cpp): --grid parsing, the cases of a product or a zip, options.
#include "planning/studies/sweep.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/sweep_fixtures.hpp"

namespace flexplan {
namespace {

using namespace sweep_fixtures;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(ParseGridArgument, ListValuesAreVerbatimYaml) {
  SweepAxis a = parseGridArgument("objective.type=peak_tip_deflection,energy");
  EXPECT_EQ(a.key, "objective.type");
  EXPECT_THAT(a.values, ElementsAre("peak_tip_deflection", "energy"));
  EXPECT_EQ(a.spacing, SweepAxis::Spacing::List);
  // Commas inside flow sequences, mappings and quotes do not split; spaces around values go.
  a = parseGridArgument("limits.tau=[1, 1, 1], [2,2,2] ,{a: 1, b: 2},'x,y'");
  EXPECT_THAT(a.values, ElementsAre("[1, 1, 1]", "[2,2,2]", "{a: 1, b: 2}", "'x,y'"));
  EXPECT_THAT(parseGridArgument("robot.links[0].elements=3").values, ElementsAre("3"));
}

TEST(ParseGridArgument, LinearRangeIncludesBothEnds) {
  const SweepAxis a = parseGridArgument("robot.links[0].length=0.1:0.3:3");
  EXPECT_EQ(a.key, "robot.links[0].length");
  EXPECT_THAT(a.values, ElementsAre("0.1", "0.2", "0.3"));
  EXPECT_EQ(a.spacing, SweepAxis::Spacing::Linear);
  EXPECT_THAT(parseGridArgument("k=1:-1:5").values, ElementsAre("1", "0.5", "0", "-0.5", "-1"));
}

TEST(ParseGridArgument, LogRangeIsGeometric) {
  const SweepAxis a = parseGridArgument("robot.damping.beta=1e-4:1e-2:3:log");
  EXPECT_THAT(a.values, ElementsAre("0.0001", "0.001", "0.01"));
  EXPECT_EQ(a.spacing, SweepAxis::Spacing::Log);
  EXPECT_THAT(parseGridArgument("k=1:8:4:log").values, ElementsAre("1", "2", "4", "8"));
}

TEST(ParseGridArgument, BadSyntaxSaysWhatWasExpected) {
  auto message = [](const std::string& arg) {
    return invalidArgument([&] { parseGridArgument(arg); });
  };
  EXPECT_THAT(message("robot.damping.beta"), HasSubstr("no '='"));
  EXPECT_THAT(message("=1,2"), HasSubstr("key path before '=' is empty"));
  EXPECT_THAT(message("k="), HasSubstr("no values"));
  EXPECT_THAT(message("k=1,,2"), HasSubstr("value 2 of 3 is empty"));
  EXPECT_THAT(message("k=1:2"), HasSubstr("got 2 ':'-separated fields"));
  EXPECT_THAT(message("k=a:2:3"), HasSubstr("LO must be a finite number, got 'a'"));
  EXPECT_THAT(message("k=1:2:1"), HasSubstr("N must be an integer in [2,"));
  EXPECT_THAT(message("k=1:2:2.5"), HasSubstr("got '2.5'"));
  EXPECT_THAT(message("k=1:2:3:lin"), HasSubstr("must be 'log', got 'lin'"));
  EXPECT_THAT(message("k=0:1:3:log"), HasSubstr("LO > 0 and HI > 0, got LO = 0"));
  EXPECT_THAT(message("k=1:-1:3:log"), HasSubstr("HI = -1"));
  EXPECT_THAT(message("k=0:1:3:log"), HasSubstr("--grid 'k=0:1:3:log'"));  // quotes the argument
}

TEST(SweepCases, ProductRunsTheLastAxisFastest) {
  const auto cases = sweepCases({axis("a", {"1", "2"}), axis("b", {"x", "y", "z"})}, false);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_THAT(cases[0].values, ElementsAre("1", "x"));
  EXPECT_THAT(cases[1].values, ElementsAre("1", "y"));
  EXPECT_THAT(cases[3].values, ElementsAre("2", "x"));
  EXPECT_THAT(cases[5].overrides, ElementsAre("a=2", "b=z"));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(cases[static_cast<std::size_t>(i)].index, i);
  EXPECT_EQ(cases[5].id, "0005");
}

TEST(SweepCases, ZipPairsValuesAndNeedsEqualLengths) {
  const auto cases = sweepCases({axis("a", {"1", "2", "3"}), axis("b", {"x", "y", "z"})}, true);
  ASSERT_EQ(cases.size(), 3u);
  EXPECT_THAT(cases[1].values, ElementsAre("2", "y"));
  const std::string message = invalidArgument([] {
    sweepCases({axis("a", {"1", "2", "3"}), axis("b", {"x", "y"})}, true);
  });
  EXPECT_THAT(message, HasSubstr("--zip"));
  EXPECT_THAT(message, HasSubstr("3 (a), 2 (b)"));
}

TEST(SweepOptions, ValidateRejectsDuplicateKeysJobsAndMissingAxes) {
  SweepOptions o;
  EXPECT_THAT(invalidArgument([&] { o.validate(); }), HasSubstr("no --grid"));
  o.axes = {axis("a", {"1"}), axis("a", {"2"})};
  EXPECT_THAT(invalidArgument([&] { o.validate(); }), HasSubstr("swept twice"));
  o.axes = {axis("a", {"1"})};
  o.jobs = 0;
  EXPECT_THAT(invalidArgument([&] { o.validate(); }), HasSubstr("got 0"));
  o.jobs = 2;
  EXPECT_NO_THROW(o.validate());
}

}  // namespace
}  // namespace flexplan
