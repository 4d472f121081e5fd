#pragma once
// Runs the flexplan command as a subprocess (FLEXPLAN_COMMAND) the way a user runs it, in a fresh
// temporary directory per test, with the test problems on the search path.
#include <fcntl.h>
#include <sys/file.h>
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

/// The folder `dir` (created), locked for this object's life as a running flexplan locks its
/// output folder.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) {
    fs::create_directories(dir);
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    locked_ = fd_ >= 0 && ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
  }
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  bool locked() const { return locked_; }

 private:
  int fd_ = -1;
  bool locked_ = false;
};

/// Overrides for a small, fast model of the flagship arm.
inline std::string elements(int per_link) {
  std::string s;
  for (int i = 0; i < 3; ++i) s += " --set 'robot.links[" + std::to_string(i) + "].elements=" + std::to_string(per_link) + "'";
  return s;
}

inline bool haveGnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

/// The flagship arm simulated at its start point over 8 cases (1 element per link), into `out`.
inline std::string armSweep(const std::string& out) {
  return "sweep yue2002-frm3 --simulate --quiet --grid robot.payload.mass=0.05,0.1,0.15,0.2"
         " --grid robot.damping.beta=0,1e-3 --set simulation.output_dt=0.01 --out " + out + elements(1);
}

/// sweep.csv without wall_s (second-to-last field), the one column that differs between runs.
inline std::string withoutWallTime(const std::string& csv) {
  std::istringstream in(csv);
  std::string out, line;
  while (std::getline(in, line)) {
    const auto last = line.rfind(',');
    out += line.substr(0, line.rfind(',', last - 1)) + line.substr(last) + "\n";
  }
  return out;
}

inline int lineCount(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

}  // namespace flexplan::test
