// flexplan simulate --controller, run as a user runs it: kinds without controllers refuse it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;

class ControlCommand : public FlexplanCommand {};

TEST_F(ControlCommand, KindWithoutControllersRefusesWithExitTwo) {
  const CommandRun r = run("simulate puma-point-to-point --controller joint_pd");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--controller: not available for robot.type serial_chain"),
            std::string::npos)
      << r.err;
}

TEST_F(ControlCommand, ControllerIsNotCombinedWithAGoal) {
  const CommandRun r = run("simulate puma-point-to-point --controller joint_pd --x 1");
  EXPECT_EQ(r.code, 2);
}

TEST_F(ControlCommand, GoughStewartComputedForceControlWritesTrajectoryAndSummary) {
  const CommandRun r = run("simulate palida-circle --controller cfc_friction --out run");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = flexplan::test::readFile(dir_ / "run" / "trajectory.csv");
  EXPECT_EQ(csv.rfind("t,x,y,z,a,b,c,", 0), 0u);
  EXPECT_NE(csv.find(",e1,"), std::string::npos);
  const auto j = nlohmann::json::parse(flexplan::test::readFile(dir_ / "run" / "summary.json"));
  EXPECT_EQ(j["controller"], "cfc_friction");
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_LT(j["peak_error"].get<double>(), 1e-4);
  // The same data identified: the verb reads the run's own columns.
  const CommandRun id = run("identify palida-circle --data run/trajectory.csv --json");
  ASSERT_EQ(id.code, 0) << id.err;
  const auto k = nlohmann::json::parse(id.out);
  EXPECT_EQ(k["parameters"].size(), 24u);
  EXPECT_LT(k["residual_rms"].get<double>(), 1e-6);
}

TEST_F(ControlCommand, UnknownControllerIsNamed) {
  const CommandRun r = run("simulate palida-circle --controller pid");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("expected joint_pd | cfc_rigid | cfc_friction"), std::string::npos) << r.err;
}

TEST_F(ControlCommand, ASecondRunIntoALockedFolderIsRefusedBeforeSimulating) {
  // The controlled run created its folder only after simulating, with no lock: two runs into one
  // --out replaced each other's files.
  std::filesystem::create_directories(dir_ / "busy");
  const int fd = ::open((dir_ / "busy").c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // as a running flexplan holds it
  const CommandRun r = run("simulate palida-circle --controller cfc_friction --out busy");
  ::close(fd);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("another flexplan run is writing this folder"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(dir_ / "busy"));
  EXPECT_EQ(r.out.find("simulated"), std::string::npos) << r.out;  // refused before the run
}

TEST_F(ControlCommand, OutIntoAnExistingFileIsRefused) {
  std::ofstream(dir_ / "taken") << "x";
  const CommandRun r = run("simulate palida-circle --controller cfc_friction --out taken");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out taken: expected a folder"), std::string::npos) << r.err;
}

}  // namespace
