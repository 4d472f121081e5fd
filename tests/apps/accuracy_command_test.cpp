// flexplan accuracy, run as a user runs it: one configuration as JSON, a small sampled study with
// its files, and the verb refused for kinds without the hook.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;

class AccuracyCommand : public FlexplanCommand {};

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
