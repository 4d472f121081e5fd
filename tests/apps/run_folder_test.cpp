// Run folders read back (apps/run_folder.cpp) through the verbs that take them: the problem
// document and x of summary.json; missing, broken and foreign folders are bad input (exit 2).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "support/flexplan_command.hpp"

namespace {

namespace fs = std::filesystem;
using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using ::testing::HasSubstr;

class RunFolder : public FlexplanCommand {};

TEST_F(RunFolder, MissingBrokenAndIncompleteFoldersAreBadInput) {
  const CommandRun r = run("animate nowhere");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("no summary.json"));
  fs::create_directories(dir_ / "broken");
  std::ofstream(dir_ / "broken" / "summary.json") << "{not json";
  const CommandRun broken = run("animate broken");
  EXPECT_EQ(broken.code, 2);
  EXPECT_THAT(broken.err, HasSubstr("not JSON"));
  fs::create_directories(dir_ / "no_x");
  std::ofstream(dir_ / "no_x" / "summary.json") << R"({"options": {"problem_yaml": "name: a"}})";
  const CommandRun no_x = run("animate no_x");
  EXPECT_EQ(no_x.code, 2);
  EXPECT_THAT(no_x.err, HasSubstr("expected \"x\""));
}

TEST_F(RunFolder, ARunOfAnotherProblemIsRefused) {
  ASSERT_EQ(run("simulate diffdrive-parking --out drive").code, 0);
  const CommandRun r = run("baselines yue2002-frm3 --run drive --set robot.links[0].elements=1");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("a run of problem diffdrive-parking"));
}

}  // namespace
