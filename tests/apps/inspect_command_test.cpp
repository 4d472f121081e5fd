// flexplan kinematics | dynamics, run as a user runs them: JSON fields at full precision, every
// kind answering, and bad input refused with exit code 2.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;

class InspectCommand : public FlexplanCommand {};

TEST_F(InspectCommand, SerialChainKinematicsJsonHasPoseRotationJacobianAndMassMatrix) {
  const CommandRun r = run("kinematics puma-point-to-point --q 0.6,0.7,-1.2,0.25,0.05,0.4 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["robot_type"], "serial_chain");
  for (const char* key : {"x", "y", "z", "alpha", "beta", "gamma"}) EXPECT_TRUE(j["pose"].contains(key)) << key;
  ASSERT_EQ(j["rotation"].size(), 3u);
  ASSERT_EQ(j["jacobian"].size(), 6u);
  EXPECT_EQ(j["jacobian"][0].size(), 6u);
  EXPECT_EQ(j["mass_matrix"].size(), 6u);
  EXPECT_GT(j["jacobian_condition"].get<double>(), 1.0);
  // Round-trip precision: the inverse kinematics of the printed pose gives the same pose back.
  const auto& p = j["pose"];
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", p["x"].get<double>(), p["y"].get<double>(),
                p["z"].get<double>(), p["alpha"].get<double>(), p["beta"].get<double>(), p["gamma"].get<double>());
  const CommandRun inverse = run(std::string("kinematics puma-point-to-point --json --pose ") + buffer);
  ASSERT_EQ(inverse.code, 0) << inverse.err;
  const auto k = nlohmann::json::parse(inverse.out);
  for (const char* key : {"x", "y", "z", "alpha", "beta", "gamma"}) {
    EXPECT_NEAR(k["pose"][key].get<double>(), p[key].get<double>(), 1e-9) << key;
  }
}

TEST_F(InspectCommand, SerialChainDynamicsSplitsTheTorque) {
  const CommandRun r = run("dynamics puma-point-to-point --q 0,0.5,-0.8,0,0.5,0 --qd 0.3,0,0,0,0,0 --qdd 0,1,0,0,0,0 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["tau"].size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    const double sum = j["inertial"][i].get<double>() + j["gravity"][i].get<double>() + j["friction"][i].get<double>();
    EXPECT_NEAR(j["tau"][i].get<double>(), sum, 1e-9) << i;
  }
}

TEST_F(InspectCommand, GoughStewartKinematicsAndDynamicsJsonHaveTheLegFields) {
  const CommandRun k = run("kinematics palida-circle --pose 0,0,0.6,0,0,0 --json");
  ASSERT_EQ(k.code, 0) << k.err;
  const auto kj = nlohmann::json::parse(k.out);
  for (const char* key : {"leg_lengths", "alpha", "beta"}) EXPECT_EQ(kj[key].size(), 6u) << key;
  ASSERT_EQ(kj["inverse_jacobian"].size(), 6u);
  EXPECT_EQ(kj["inverse_jacobian"][0].size(), 6u);
  EXPECT_GT(kj["condition_number"].get<double>(), 1.0);
  const CommandRun d = run("dynamics palida-circle --pose 0,0,0.6,0,0,0 --velocity 0.1,0,0,0,0,0.2 "
                           "--acceleration 0,0,1,0,0,0 --regressor --json");
  ASSERT_EQ(d.code, 0) << d.err;
  const auto dj = nlohmann::json::parse(d.out);
  ASSERT_EQ(dj["forces"].size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    const double sum = dj["inertial"][i].get<double>() + dj["gravity"][i].get<double>() + dj["friction"][i].get<double>();
    EXPECT_NEAR(dj["forces"][i].get<double>(), sum, 1e-9) << i;
  }
  EXPECT_EQ(dj["base_parameters"].size(), 10u);
  EXPECT_EQ(dj["regressor"][0].size(), 10u);
  const CommandRun refused = run("dynamics puma-point-to-point --q 0,0,0,0,0,0 --qd 0,0,0,0,0,0 --qdd 0,0,0,0,0,0 --regressor");
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("gough_stewart"), std::string::npos) << refused.err;
  const CommandRun help = run("dynamics --help");
  EXPECT_NE(help.out.find("base frame"), std::string::npos);
}

TEST_F(InspectCommand, EveryKindAnswersKinematics) {
  for (const char* problem : {"yue2002-frm3", "diffdrive-parking", "puma-point-to-point", "palida-circle"}) {
    const CommandRun r = run(std::string("kinematics ") + problem + " --json");
    ASSERT_EQ(r.code, 0) << problem << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["jacobian"].size(), 6u) << problem;
    EXPECT_TRUE(j.contains("pose")) << problem;
  }
  const CommandRun arm = run("kinematics yue2002-frm3 --q 0.2,0.8,0.6");
  ASSERT_EQ(arm.code, 0) << arm.err;
  EXPECT_NE(arm.out.find("pose"), std::string::npos);
}

TEST_F(InspectCommand, BadInputIsExitCodeTwo) {
  const CommandRun length = run("kinematics puma-point-to-point --q 1,2");
  EXPECT_EQ(length.code, 2);
  EXPECT_NE(length.err.find("--q: expected 6 values"), std::string::npos) << length.err;
  const CommandRun pose = run("kinematics puma-point-to-point --pose 1,2,3");
  EXPECT_EQ(pose.code, 2);
  const CommandRun unreachable = run("kinematics puma-point-to-point --pose 5,5,5,0,0,0");
  EXPECT_EQ(unreachable.code, 2);
  EXPECT_NE(unreachable.err.find("did not converge"), std::string::npos) << unreachable.err;
  const CommandRun no_modes = run("modes puma-point-to-point");
  EXPECT_EQ(no_modes.code, 2);
  EXPECT_NE(no_modes.err.find("planar_flexible_chain"), std::string::npos) << no_modes.err;
  const CommandRun missing = run("dynamics puma-point-to-point --q 0,0,0,0,0,0");
  EXPECT_EQ(missing.code, 2);
}

}  // namespace
