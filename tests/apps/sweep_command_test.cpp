// flexplan sweep (apps/sweep_command.cpp), run as a subprocess: a killed sweep resumes to the
// same table, and bad grids are bad input.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;
using namespace flexplan::test;
namespace fs = std::filesystem;

TEST_F(FlexplanCommand, SweepKilledAfterFirstCaseResumesToTheSameTable) {
  // Start the sweep (exec: the pid is flexplan's) and SIGKILL it once sweep.csv holds a row.
  const fs::path csv = dir_ / "killed" / "sweep.csv";
  const std::string command = "cd '" + dir_.string() + "' && FLEXPLAN_PROBLEMS_PATH='" + FLEXPLAN_TEST_PROBLEMS +
                              "' exec '" + FLEXPLAN_COMMAND + "' " + armSweep("killed") + " > /dev/null 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  bool exited = false;
  while (!exited && lineCount(readFile(csv)) < 2) {
    exited = waitpid(pid, &status, WNOHANG) == pid;
    if (!exited) usleep(1000);
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  const std::string at_kill = readFile(csv);
  const int finished = lineCount(at_kill) - 1;
  ASSERT_GE(finished, 1);
  // Never half-written: whole rows only, and every recorded case has a complete run folder.
  std::istringstream rows(at_kill);
  std::string row;
  std::getline(rows, row);
  while (std::getline(rows, row)) {
    int commas = 0;
    for (char c : row) commas += c == ',';
    ASSERT_EQ(commas, 8) << row;
    const fs::path folder = dir_ / "killed" / row.substr(row.rfind(',') + 1);
    EXPECT_NO_THROW(nlohmann::json::parse(readFile(folder / "summary.json"))) << folder;
    EXPECT_TRUE(fs::exists(folder / "trajectory.csv")) << folder;
  }

  const CommandRun resumed = run(armSweep("killed"));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("(" + std::to_string(finished) + " resumed"), std::string::npos) << resumed.out;
  const CommandRun fresh = run(armSweep("uninterrupted"));
  ASSERT_EQ(fresh.code, 0) << fresh.err;
  const std::string final_csv = readFile(csv);
  EXPECT_EQ(lineCount(final_csv), 9);
  EXPECT_EQ(withoutWallTime(final_csv), withoutWallTime(readFile(dir_ / "uninterrupted" / "sweep.csv")));
  EXPECT_EQ(withoutWallTime(final_csv).rfind(withoutWallTime(at_kill), 0), 0u);  // finished rows kept
  for (const auto& entry : fs::recursive_directory_iterator(dir_ / "killed"))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

TEST_F(FlexplanCommand, SweepBadGridKeyOrZipIsBadInput) {
  CommandRun r = run("sweep yue2002-frm3 --simulate --grid robot.damping.beta=1:2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--grid 'robot.damping.beta=1:2'"), std::string::npos) << r.err;
  r = run("sweep yue2002-frm3 --simulate --grid robot.damping.beta=0:1:3:log");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("LO > 0"), std::string::npos) << r.err;
  r = run("sweep yue2002-frm3 --simulate --grid robot.colour=red,blue --out s");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("robot.colour"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "s"));  // nothing ran
  r = run("sweep yue2002-frm3 --simulate --zip --grid robot.damping.beta=0,1e-3 --grid robot.payload.mass=1,2,3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("2 (robot.damping.beta), 3 (robot.payload.mass)"), std::string::npos) << r.err;
  EXPECT_EQ(run("sweep yue2002-frm3 --simulate").code, 2);  // --grid missing
}

}  // namespace

