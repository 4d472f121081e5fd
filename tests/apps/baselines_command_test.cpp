// flexplan baselines, run as a user runs it: the table, the CSV and the overlay in the folder,
// a run folder's plan joining the table, and kinds without baselines refused with exit code 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "support/flexplan_command.hpp"

namespace {

namespace fs = std::filesystem;
using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;
using ::testing::HasSubstr;

class BaselinesCommand : public FlexplanCommand {};

// The seed arm, coarse: one element per link, 10 ms output.
const std::string kCoarse =
    " --set robot.links[0].elements=1 --set robot.links[1].elements=1 --set "
    "robot.links[2].elements=1"
    " --set simulation.output_dt=0.01";

TEST_F(BaselinesCommand, ASecondRunIntoALockedFolderIsRefusedBeforeSimulating) {
  // The baselines were simulated and then written into a folder nobody had locked: two runs
  // into one --out replaced each other's files.
  const flexplan::test::FolderLock busy(dir_ / "busy");
  ASSERT_TRUE(busy.locked());
  const CommandRun r = run("baselines yue2002-frm3 --out busy" + kCoarse);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--out busy: another flexplan run is writing this folder"));
  EXPECT_TRUE(fs::is_empty(dir_ / "busy"));
  EXPECT_EQ(r.out, "");  // refused before the baselines were simulated
}

TEST_F(BaselinesCommand, WritesTheTableAndTheOverlayWithARunsPlan) {
  const CommandRun sim = run("simulate yue2002-frm3 --out run" + kCoarse);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const CommandRun r = run("baselines yue2002-frm3 --out b --run run" + kCoarse);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const std::string md = readFile(dir_ / "b" / "baselines.md");
  EXPECT_THAT(md, HasSubstr("| quintic |"));
  EXPECT_THAT(md, HasSubstr("| ZVDD@goal |"));
  EXPECT_THAT(md, HasSubstr("| plan (run) |"));
  EXPECT_THAT(md, HasSubstr("peak residual after arrival [mm]"));
  EXPECT_THAT(r.out, HasSubstr("| EI@mid |"));
  const std::string csv = readFile(dir_ / "b" / "baselines.csv");
  EXPECT_EQ(
      csv.rfind("name,peak_tip_deflection,residual_tip_deflection,motion_duration,peak_abs_tau1",
                0),
      0u);
  EXPECT_TRUE(fs::exists(dir_ / "b" / "baselines.gp"));
  EXPECT_TRUE(fs::exists(dir_ / "b" / "baselines.dat"));
  // The simulated start point is the straight line: its plan row has the simulate run's peak.
  EXPECT_THAT(readFile(dir_ / "run" / "summary.json"), HasSubstr("residual_tip_deflection"));
}

TEST_F(BaselinesCommand, KindsWithoutBaselinesAndBadRunsAreBadInput) {
  const CommandRun drive = run("baselines diffdrive-parking --out b");
  EXPECT_EQ(drive.code, 2);
  EXPECT_THAT(drive.err, HasSubstr("not available for robot.type differential_drive"));
  const CommandRun missing = run("baselines yue2002-frm3 --run nowhere" + kCoarse);
  EXPECT_EQ(missing.code, 2);
  EXPECT_THAT(missing.err, HasSubstr("no summary.json"));
  EXPECT_EQ(run("baselines yue2002-frm3 --modes 3").code, 2);
}

}  // namespace
