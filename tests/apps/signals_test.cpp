// Stop signals during a solve (apps/signals.hpp), through the command run as a subprocess: the
// run folder is written after SIGTERM as after Ctrl-C, and a repeated signal right after the first
// does not kill the run before it is written.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// A GA solve of the seed arm that would run for hours, writing to "run".
const std::string kLongSolve =
    "solve yue2002-frm3 --optimizer ga --seed 3 --quiet --out run --set "
    "optimizer.options.population=4"
    " --set optimizer.options.generations=1000000 --set optimizer.options.threads=1"
    " --set simulation.output_dt=0.01 --set 'robot.links[0].elements=1' --set "
    "'robot.links[1].elements=1'"
    " --set 'robot.links[2].elements=1'";

class StopSignal : public FlexplanCommand {
 protected:
  /// Starts `flexplan <args>` in dir_ in the background.
  pid_t start(const std::string& args) {
    const std::string command = "cd '" + dir_.string() + "' && FLEXPLAN_PROBLEMS_PATH='" +
                                FLEXPLAN_TEST_PROBLEMS + "' exec '" + FLEXPLAN_COMMAND + "' " +
                                args + " > out.txt 2> err.txt";
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  }

  /// Waits until the solve has created its run folder and is some generations in.
  bool waitUntilSolving() const {
    for (int i = 0; i < 600 && !fs::exists(dir_ / "run"); ++i) std::this_thread::sleep_for(50ms);
    std::this_thread::sleep_for(500ms);
    return fs::exists(dir_ / "run");
  }

  /// The exit status after at most a minute (-1: still running, killed; -2: died by a signal).
  static int finish(pid_t pid) {
    for (int i = 0; i < 1200; ++i) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid)
        return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
      std::this_thread::sleep_for(50ms);
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    return -1;
  }
};

TEST_F(StopSignal, SigtermStopsTheSolveAndTheRunFolderIsWritten) {
  const pid_t pid = start(kLongSolve);
  ASSERT_TRUE(waitUntilSolving()) << readFile(dir_ / "err.txt");
  ::kill(pid, SIGTERM);
  const int code = finish(pid);
  EXPECT_TRUE(code == 0 || code == 1) << code << " " << readFile(dir_ / "err.txt");
  ASSERT_TRUE(fs::exists(dir_ / "run" / "summary.json"));
  const auto summary = nlohmann::json::parse(readFile(dir_ / "run" / "summary.json"));
  EXPECT_EQ(summary["optimizer"], "ga");
  EXPECT_NE(readFile(dir_ / "out.txt").find("interrupted by SIGTERM"), std::string::npos)
      << readFile(dir_ / "out.txt");
}

TEST_F(StopSignal, ASecondInterruptRightAfterTheFirstDoesNotSkipTheFinalWrite) {
  const pid_t pid = start(kLongSolve);
  ASSERT_TRUE(waitUntilSolving()) << readFile(dir_ / "err.txt");
  ::kill(pid, SIGINT);
  ::kill(pid, SIGINT);  // as a terminal and `timeout` both deliver one
  const int code = finish(pid);
  EXPECT_TRUE(code == 0 || code == 1) << code << " " << readFile(dir_ / "err.txt");
  EXPECT_TRUE(fs::exists(dir_ / "run" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir_ / "run" / "history.csv"));
}

TEST_F(StopSignal, ARunFolderRemovedDuringTheSolveIsWrittenAgain) {
  const pid_t pid = start(kLongSolve);
  ASSERT_TRUE(waitUntilSolving()) << readFile(dir_ / "err.txt");
  fs::remove_all(dir_ / "run");  // a cleanup script, a user tidying results/
  ::kill(pid, SIGINT);
  const int code = finish(pid);
  EXPECT_TRUE(code == 0 || code == 1) << code << " " << readFile(dir_ / "err.txt");
  EXPECT_TRUE(fs::exists(dir_ / "run" / "summary.json")) << readFile(dir_ / "err.txt");
  EXPECT_TRUE(fs::exists(dir_ / "run" / "trajectory.csv"));
}

TEST_F(StopSignal, ARunFolderReplacedByAFileDuringTheSolveIsAReportedFailure) {
  // The folder cannot be written again (tests run as root, so a read-only folder would still
  // be writable; a file in its place is not): the final write fails with a message naming the
  // path and exit 1, never a crash, and the file in the way is left as it was. (A tmpfs of a
  // few KB cannot be mounted in the test sandbox; the full disk is the FullDisk tests' limit.)
  const pid_t pid = start(kLongSolve);
  ASSERT_TRUE(waitUntilSolving()) << readFile(dir_ / "err.txt");
  fs::remove_all(dir_ / "run");
  std::ofstream(dir_ / "run") << "in the way\n";
  ::kill(pid, SIGINT);
  const int code = finish(pid);
  EXPECT_EQ(code, 1) << readFile(dir_ / "err.txt");
  EXPECT_NE(readFile(dir_ / "err.txt").find("run folder incomplete: cannot create run"),
            std::string::npos)
      << readFile(dir_ / "err.txt");
  // What was finished is not lost: the result is printed on stdout.
  EXPECT_NE(readFile(dir_ / "out.txt").find("interrupted by Ctrl-C"), std::string::npos)
      << readFile(dir_ / "out.txt");
  EXPECT_EQ(readFile(dir_ / "run"), "in the way\n");
}

}  // namespace
