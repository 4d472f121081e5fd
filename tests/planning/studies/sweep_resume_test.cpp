// Resuming a sweep (sweep_resume.cpp): sweep.csv, finished cases skipped, a changed sweep refused.
#include "planning/studies/sweep.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/sweep_fixtures.hpp"

namespace flexplan {
namespace {

using namespace sweep_fixtures;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(SweepCsv, QuotesFieldsWithCommasAndWritesNan) {
  SweepRow row;
  row.sweep_case = sweepCases({axis("limits.tau", {"[1, 2]"})}, false)[0];
  row.status = "Infeasible";
  row.evaluations = 7;
  row.folder = "cases/0000";
  EXPECT_EQ(sweepCsvText({"limits.tau"}, {row}),
            "case,limits.tau,status,objective,violation,evaluations,wall_s,folder\n"
            "0000,\"[1, 2]\",Infeasible,nan,nan,7,0.000,cases/0000\n");
}

TEST_F(SweepRun, RerunSkipsFinishedCasesAndLeavesTheirFoldersAlone) {
  const SweepOptions o = armOptions("arm");
  runSweep(problem("yue2002-frm3"), smallArm(), o);
  const fs::path csv = dir_ / "arm" / "sweep.csv";
  const std::string complete = readFile(csv);

  // As if killed after four cases: the table has four rows; case 4 left a half-written file.
  std::istringstream in(complete);
  std::string truncated, line;
  for (int i = 0; i < 5 && std::getline(in, line); ++i) truncated += line + "\n";
  std::ofstream(csv) << truncated;
  std::ofstream(dir_ / "arm" / "cases" / "0004" / "summary.json.tmp") << "{\"stat";
  std::ofstream(dir_ / "arm" / "cases" / "0000" / "marker") << "untouched";
  const auto stamp = fs::last_write_time(dir_ / "arm" / "cases" / "0001" / "summary.json");

  int progress_calls = 0;
  const SweepReport r =
      runSweep(problem("yue2002-frm3"), smallArm(), o, [&](const SweepProgress& p) {
        ++progress_calls;
        EXPECT_EQ(p.resumed, 4);
        EXPECT_EQ(p.total, 6);
      });
  EXPECT_EQ(r.resumed, 4);
  EXPECT_EQ(r.ran, 2);
  EXPECT_GT(progress_calls, 0);
  EXPECT_TRUE(fs::exists(dir_ / "arm" / "cases" / "0000" / "marker"));
  EXPECT_EQ(fs::last_write_time(dir_ / "arm" / "cases" / "0001" / "summary.json"), stamp);
  EXPECT_FALSE(fs::exists(dir_ / "arm" / "cases" / "0004" / "summary.json.tmp"));
  EXPECT_EQ(withoutWallTime(readFile(csv)), withoutWallTime(complete));

  // Everything finished: a third run does nothing.
  const SweepReport again = runSweep(problem("yue2002-frm3"), smallArm(), o);
  EXPECT_EQ(again.resumed, 6);
  EXPECT_EQ(again.ran, 0);
}

TEST_F(SweepRun, ChangedSweepIsRefusedUnlessFresh) {
  SweepOptions o = armOptions("arm");
  runSweep(problem("yue2002-frm3"), smallArm(), o);
  o.axes[0] = parseGridArgument("robot.payload.mass=0.05,0.3");
  EXPECT_THAT(invalidArgument([&] { runSweep(problem("yue2002-frm3"), smallArm(), o); }),
              HasSubstr("different sweep (it differs in the --grid axes"));
  // Another base override changes the problem hash.
  std::vector<std::string> other = smallArm();
  other.push_back("robot.damping.alpha=0.1");
  EXPECT_THAT(invalidArgument([&] { runSweep(problem("yue2002-frm3"), other, armOptions("arm")); }),
              HasSubstr("the problem (file, --set or --optimizer"));
  o.fresh = true;
  const SweepReport r = runSweep(problem("yue2002-frm3"), smallArm(), o);
  EXPECT_EQ(r.ran, 6);
  EXPECT_EQ(r.resumed, 0);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_THAT(r.notes[0], HasSubstr("discarded"));
  EXPECT_THAT(readFile(dir_ / "arm" / "sweep.csv"), HasSubstr(",0.3,"));
}

}  // namespace
}  // namespace flexplan
