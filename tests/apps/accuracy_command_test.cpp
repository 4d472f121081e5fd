// flexplan accuracy (the h4 and hybrid_serial_parallel studies), and flexplan kinematics of the
// h4 kind, run as a user runs them.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;

class AccuracyCommand : public FlexplanCommand {};

TEST_F(AccuracyCommand, WritesTheTableSamplesAndSummary) {
  const CommandRun r = run("accuracy h4-accuracy --samples 6 --robots 2 --out study --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["robots"].get<double>(), 2.0);
  EXPECT_GT(j["theta_quadratic_error_fall_percent"].get<double>(), 50.0);
  EXPECT_NE(readFile(dir_ / "study" / "table.md").find("| theta [deg] |"), std::string::npos);
  EXPECT_NE(readFile(dir_ / "study" / "table.csv").find("rms [mm]"), std::string::npos);
  EXPECT_FALSE(readFile(dir_ / "study" / "samples.csv").empty());
}

TEST_F(AccuracyCommand, ASecondRunIntoALockedFolderIsRefusedBeforeTheStudy) {
  // The study created its folder only when writing, with no lock: two studies into one --out
  // replaced each other's files.
  const flexplan::test::FolderLock busy(dir_ / "busy");
  ASSERT_TRUE(busy.locked());
  const CommandRun r = run("accuracy h4-accuracy --samples 6 --robots 2 --out busy");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out busy: another flexplan run is writing this folder"), std::string::npos)
      << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(dir_ / "busy"));
  EXPECT_EQ(r.out, "");  // refused before the study ran
}

TEST_F(AccuracyCommand, BadQueriesAndKindsWithoutTheVerbExitWithTwo) {
  EXPECT_EQ(run("accuracy h4-accuracy").code, 2);
  EXPECT_EQ(run("accuracy h4-accuracy --grid --samples 3").code, 2);
  const CommandRun other = run("accuracy puma-point-to-point --grid");
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("available for: h4"), std::string::npos) << other.err;
}

TEST_F(AccuracyCommand, H4KinematicsTakesAFourValuePose) {
  const CommandRun r = run("kinematics h4-pick-place --pose 0.05,-0.02,-0.45,0.1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["q"].size(), 4u);
  EXPECT_EQ(j["jacobian"].size(), 4u);
  EXPECT_EQ(j["jx"].size(), 4u);
  EXPECT_EQ(j["jq"].size(), 4u);
  EXPECT_GT(j["condition_number"].get<double>(), 1.0);
  const CommandRun six = run("kinematics h4-pick-place --pose 0.05,-0.02,-0.45,0.1,0,0 --json");
  ASSERT_EQ(six.code, 0) << six.err;
  EXPECT_EQ(nlohmann::json::parse(six.out)["q"], j["q"]);
  EXPECT_EQ(run("kinematics h4-pick-place --pose 0,0,-0.5").code, 2);
}

TEST_F(AccuracyCommand, OneConfigurationPrintsTheErrorSixVectors) {
  const CommandRun r =
      run("accuracy iwr-accuracy --q 0.3,0.2,1.4,1.2,0.53,0.52,0.53,0.54,0.52,0.53 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"carriage_error", "hexapod_error", "tool_error", "carriage_std",
                          "hexapod_std", "tool_std"}) {
    ASSERT_EQ(j[key].size(), 6u) << key;
  }
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(j["tool_error"][i].get<double>(),
                j["carriage_error_at_tool"][i].get<double>() + j["hexapod_error"][i].get<double>(),
                1e-15);
  }
}

TEST_F(AccuracyCommand, ASampledStudyWritesItsFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "flexplan_accuracy_command_test";
  std::filesystem::remove_all(dir);
  const CommandRun r =
      run("accuracy iwr-accuracy --samples 4 --robots 2 --json --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["carriage_share_position"].get<double>(), 0.0);
  EXPECT_EQ(j["monte_carlo"].size(), 4u);
  EXPECT_TRUE(std::filesystem::exists(dir / "samples.csv"));
  std::filesystem::remove_all(dir);
}

TEST_F(AccuracyCommand, BadInputExitsWithTwo) {
  EXPECT_EQ(run("accuracy iwr-accuracy --q 1,2,3").code, 2);
  EXPECT_EQ(run("accuracy puma-point-to-point --samples 3").code, 2);
}

}  // namespace
