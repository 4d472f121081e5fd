#pragma once
// Runs the flexplan command as a subprocess (FLEXPLAN_COMMAND) the way a user runs it, in a fresh
// temporary directory per test, with the test problems on the search path.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace flexplan::test {

namespace fs = std::filesystem;

struct CommandRun {
  int code = -1;
  std::string out;
  std::string err;
};

inline std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh temporary directory per test, removed afterwards.
class FlexplanCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("flexplan_cmd_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `flexplan <args>` in dir_ through the shell (args are shell words, quoted by the
  /// caller), with the test problems on the search path; `launcher` (shell words, e.g. mpirun
  /// and its options) goes before the command.
  CommandRun run(const std::string& args, const std::string& launcher = "") const {
    const fs::path err = dir_ / "stderr.txt";
    const std::string command = "cd '" + dir_.string() + "' && FLEXPLAN_PROBLEMS_PATH='" +
                                FLEXPLAN_TEST_PROBLEMS + "' " + launcher + " '" + FLEXPLAN_COMMAND + "' " + args +
                                " 2> '" + err.string() + "'";
    CommandRun r;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buffer{};
    while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe)) r.out += buffer.data();
    const int status = pclose(pipe);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = readFile(err);
    return r;
  }

  fs::path dir_;
};

}  // namespace flexplan::test
