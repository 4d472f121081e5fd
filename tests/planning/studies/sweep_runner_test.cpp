// Running a sweep's cases (sweep_runner.cpp): parallel equals serial, a stop keeps finished cases.
#include "planning/studies/sweep.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/sweep_fixtures.hpp"

namespace flexplan {
namespace {

using namespace sweep_fixtures;
namespace fs = std::filesystem;

TEST_F(SweepRun, ParallelSweepEqualsSerialSweep) {
  SweepOptions serial = parkingOptions("serial"), parallel = parkingOptions("parallel");
  parallel.jobs = 2;
  const SweepReport a = runSweep(problem("diffdrive-parking"), shortParking(), serial);
  const SweepReport b = runSweep(problem("diffdrive-parking"), shortParking(), parallel);
  ASSERT_TRUE(a.complete());
  ASSERT_TRUE(b.complete());
  const std::string csv_a = readFile(dir_ / "serial" / "sweep.csv");
  EXPECT_EQ(withoutWallTime(csv_a), withoutWallTime(readFile(dir_ / "parallel" / "sweep.csv")));
  EXPECT_EQ(dataRows(csv_a), 4);
  for (const SweepRow& row : a.rows) {
    EXPECT_GT(row.evaluations, 3) << row.folder;  // really solved
    const auto ja = nlohmann::json::parse(readFile(dir_ / "serial" / row.folder / "summary.json"));
    const auto jb =
        nlohmann::json::parse(readFile(dir_ / "parallel" / row.folder / "summary.json"));
    EXPECT_EQ(ja["x"], jb["x"]) << row.folder;
    EXPECT_EQ(ja["options"], jb["options"]) << row.folder;  // the single-thread cap is not recorded
    EXPECT_EQ(readFile(dir_ / "serial" / row.folder / "trajectory.csv"),
              readFile(dir_ / "parallel" / row.folder / "trajectory.csv"));
  }

  // And the simulated arm, with -j 2 against -j 1.
  SweepOptions arm1 = armOptions("arm1"), arm2 = armOptions("arm2");
  arm2.jobs = 2;
  runSweep(problem("yue2002-frm3"), smallArm(), arm1);
  runSweep(problem("yue2002-frm3"), smallArm(), arm2);
  EXPECT_EQ(withoutWallTime(readFile(dir_ / "arm1" / "sweep.csv")),
            withoutWallTime(readFile(dir_ / "arm2" / "sweep.csv")));
}

TEST_F(SweepRun, StopEndsTheSweepWithFinishedCasesRecorded) {
  bool stop = false;
  const SweepReport r = runSweep(
      problem("yue2002-frm3"), smallArm(), armOptions("arm"),
      [&](const SweepProgress& p) { stop = p.finished >= 2; }, [&] { return stop; });
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.rows.size(), 2u);  // serial: checked before each case starts
  EXPECT_EQ(dataRows(readFile(dir_ / "arm" / "sweep.csv")), 2);
  EXPECT_FALSE(fs::exists(dir_ / "arm" / "cases" / "0002"));

  // A solve asked to stop mid-way is not recorded.
  int polls = 0;  // 1: before case 0 starts, 2: Ipopt's iteration 0, 3: iteration 1
  const SweepReport t = runSweep(problem("diffdrive-parking"), shortParking(),
                                 parkingOptions("parking"), {}, [&] { return ++polls > 2; });
  EXPECT_TRUE(t.interrupted);
  EXPECT_TRUE(t.rows.empty());
  EXPECT_EQ(dataRows(readFile(dir_ / "parking" / "sweep.csv")), 0);
}

}  // namespace
}  // namespace flexplan
