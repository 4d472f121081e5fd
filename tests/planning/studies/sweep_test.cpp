// flexplan sweep (planning/studies/sweep.hpp): a real simulated sweep end to end, and a bad key
// found before any case runs.
#include "planning/studies/sweep.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/sweep_fixtures.hpp"

namespace flexplan {
namespace {

using namespace sweep_fixtures;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST_F(SweepRun, SimulatedArmSweepWritesRowsAndRunFolders) {
  const SweepReport r = runSweep(problem("yue2002-frm3"), smallArm(), armOptions("arm"));
  ASSERT_EQ(r.total, 6);
  ASSERT_TRUE(r.complete());
  EXPECT_EQ(r.ran, 6);
  EXPECT_EQ(r.failures, 0);
  EXPECT_FALSE(r.interrupted);
  const std::string csv = readFile(dir_ / "arm" / "sweep.csv");
  EXPECT_EQ(csv.rfind("case,robot.payload.mass,robot.damping.beta,status,objective,violation,"
                      "evaluations,wall_s,folder\n",
                      0),
            0u);
  EXPECT_EQ(dataRows(csv), 6);
  EXPECT_THAT(csv, HasSubstr("\n0004,0.2,0.0005,simulated,"));
  for (const SweepRow& row : r.rows) {
    EXPECT_EQ(row.status, "simulated");
    EXPECT_GT(row.objective, 0.0);  // peak tip deflection of the start point
    const fs::path folder = dir_ / "arm" / row.folder;
    EXPECT_TRUE(fs::exists(folder / "trajectory.csv")) << folder;
    const auto j = nlohmann::json::parse(readFile(folder / "summary.json"));
    EXPECT_EQ(j["status"], "simulated");
    EXPECT_NE(
        j["options"]["problem_yaml"].get<std::string>().find("mass: " + row.sweep_case.values[0]),
        std::string::npos);
  }
  // A heavier payload deflects the tip more (same motion): the values really reach the model.
  EXPECT_GT(r.rows[3].objective, r.rows[0].objective);
}

TEST_F(SweepRun, BadKeyIsFoundBeforeAnyCaseRuns) {
  SweepOptions o = armOptions("arm");
  o.axes.push_back(parseGridArgument("robot.colour=red,blue"));
  const std::string message =
      invalidArgument([&] { runSweep(problem("yue2002-frm3"), smallArm(), o); });
  EXPECT_THAT(message, HasSubstr("robot.colour"));
  EXPECT_THAT(message, HasSubstr("sweep case 0000"));
  EXPECT_FALSE(fs::exists(dir_ / "arm"));

  o = armOptions("arm");
  o.axes[0] = parseGridArgument("robot.payload.mass=0.1,heavy");
  EXPECT_THAT(invalidArgument([&] { runSweep(problem("yue2002-frm3"), smallArm(), o); }),
              HasSubstr("robot.payload.mass"));
  EXPECT_FALSE(fs::exists(dir_ / "arm"));
}

}  // namespace
}  // namespace flexplan
