// flexplan robustness, run as a user runs it: --vary's forms and errors, the grid, the CSV and
// plot of a run re-simulated on payload variants (its nominal row the run's own residual), and
// kinds without the capability refused with exit code 2.
#include "apps/robustness_command.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/flexplan_command.hpp"

namespace {

namespace fs = std::filesystem;
using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(RobustnessVary, RangesSingleValuesAndErrorsNameTheOption) {
  const flexplan::RobustnessAxis axis = flexplan::cli::parseVary("robot.payload.mass=0.08:0.12:3");
  EXPECT_EQ(axis.key, "robot.payload.mass");
  EXPECT_THAT(axis.values, ElementsAre(0.08, 0.1, 0.12));
  EXPECT_THAT(flexplan::cli::parseVary("robot.damping.alpha=0.5").values, ElementsAre(0.5));
  EXPECT_THAT(flexplan::cli::parseVary("k=2:9:1").values, ElementsAre(2.0));
  for (const char* bad : {"mass", "=1", "k=1:2", "k=a:2:3", "k=1:2:0", "k=1:2:x", "k=1:2:3:4", "k=inf"}) {
    try {
      flexplan::cli::parseVary(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const flexplan::cli::UsageError& e) {
      EXPECT_THAT(e.what(), HasSubstr("--vary")) << bad;
    }
  }
}

TEST(RobustnessVary, TheGridIsEveryCombinationFirstAxisSlowest) {
  const auto grid = flexplan::cli::varyGrid({{"a", {1, 2}}, {"b", {10, 20, 30}}});
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_THAT(grid[0], ElementsAre(1, 10));
  EXPECT_THAT(grid[2], ElementsAre(1, 30));
  EXPECT_THAT(grid[3], ElementsAre(2, 10));
}

class RobustnessCommand : public FlexplanCommand {};

const std::string kCoarse =
    " --set robot.links[0].elements=1 --set robot.links[1].elements=1 --set robot.links[2].elements=1"
    " --set simulation.output_dt=0.01";

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  return out;
}

/// The number after "key": in a JSON text.
double jsonNumber(const std::string& text, const std::string& key) {
  const std::size_t at = text.find("\"" + key + "\":");
  if (at == std::string::npos) return -1.0;
  return std::stod(text.substr(at + key.size() + 3));
}

TEST_F(RobustnessCommand, WritesTheStudyAndItsNominalRowIsTheRunsOwnResidual) {
  const CommandRun sim = run("simulate yue2002-frm3 --out run" + kCoarse);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const CommandRun r = run("robustness run --vary robot.payload.mass=0.08:0.12:3 --baselines --out study");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_THAT(r.out, HasSubstr("ZVD: worst residual"));
  const std::string csv = readFile(dir_ / "study" / "robustness.csv");
  EXPECT_EQ(csv.rfind("motion,robot.payload.mass,frequency_ratio,peak,residual,duration,ok,message\n", 0), 0u);
  // 3 variants x (plan, quintic, 4 shapers).
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 6);
  std::istringstream rows(csv);
  bool nominal = false;
  const double recorded = jsonNumber(readFile(dir_ / "run" / "summary.json"), "residual_tip_deflection");
  for (std::string line; std::getline(rows, line);) {
    const std::vector<std::string> f = fields(line);
    if (f.size() < 5 || f[0] != "plan (run)" || f[1] != "0.1") continue;
    nominal = true;
    EXPECT_EQ(f[2], "1");                                      // the nominal frequency
    EXPECT_NEAR(std::stod(f[4]), recorded, 1e-9 * recorded);  // the run's own residual
  }
  EXPECT_TRUE(nominal) << csv;
  EXPECT_TRUE(fs::exists(dir_ / "study" / "robustness.gp"));
  EXPECT_THAT(readFile(dir_ / "study" / "robustness.gp"), HasSubstr("5 % of the unshaped residual"));
}

TEST_F(RobustnessCommand, BadVariationsAndKindsWithoutItAreBadInput) {
  const CommandRun sim = run("simulate yue2002-frm3 --out run" + kCoarse);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const CommandRun typo = run("robustness run --vary robot.payload.mas=0.1");
  EXPECT_EQ(typo.code, 2);
  EXPECT_THAT(typo.err, HasSubstr("--vary: robot.payload.mas"));
  const CommandRun negative = run("robustness run --vary robot.payload.mass=-1");
  EXPECT_EQ(negative.code, 2);
  EXPECT_THAT(negative.err, HasSubstr("robot.payload.mass=-1"));
  EXPECT_EQ(run("robustness run").code, 2);  // --vary is required
  EXPECT_EQ(run("robustness nowhere --vary robot.payload.mass=0.1").code, 2);
  {
    const flexplan::test::FolderLock lock(dir_ / "locked");
    ASSERT_TRUE(lock.locked());
    const CommandRun locked = run("robustness run --vary robot.payload.mass=0.1 --out locked");
    EXPECT_EQ(locked.code, 2) << locked.err;
    EXPECT_FALSE(fs::exists(dir_ / "locked" / "robustness.csv"));
  }
  const CommandRun puma = run("simulate puma-point-to-point --out p");
  ASSERT_EQ(puma.code, 0) << puma.err;
  const CommandRun refused = run("robustness p --vary robot.payload.mass=1");
  EXPECT_EQ(refused.code, 2);
  EXPECT_THAT(refused.err, HasSubstr("robustness: not available for robot.type serial_chain"));
}

}  // namespace
