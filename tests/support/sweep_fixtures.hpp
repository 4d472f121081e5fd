#pragma once
// Helpers and the real-sweep fixture shared by the sweep tests (tests/planning/studies/sweep*_test.cpp).
#include "planning/studies/sweep.hpp"
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace flexplan::sweep_fixtures {

namespace fs = std::filesystem;

inline std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string problem(const char* name) {
  return std::string(FLEXPLAN_TEST_PROBLEMS) + "/" + name + ".yaml";
}

/// The message of the std::invalid_argument that `f` throws ("" if it throws nothing).
template <class F>
inline std::string invalidArgument(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}







inline SweepAxis axis(const std::string& key, std::vector<std::string> values) {
  SweepAxis a;
  a.key = key;
  a.values = std::move(values);
  return a;
}






class SweepRun : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("flexplan_sweep_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// The seed arm, 1 element per link and a 10 ms grid: a simulation takes milliseconds.
  static std::vector<std::string> smallArm() {
    return {"robot.links[0].elements=1", "robot.links[1].elements=1", "robot.links[2].elements=1",
            "simulation.output_dt=0.01"};
  }
  SweepOptions armOptions(const std::string& out) const {
    SweepOptions o;
    o.axes = {parseGridArgument("robot.payload.mass=0.05,0.2"),
              parseGridArgument("robot.damping.beta=0:1e-3:3")};
    o.simulate = true;
    o.out_dir = (dir_ / out).string();
    return o;
  }
  /// The parking robot with a 3-iteration Ipopt budget: a real solve in a fraction of a second.
  static std::vector<std::string> shortParking() { return {"optimizer.options.max_iter=3"}; }
  SweepOptions parkingOptions(const std::string& out) const {
    SweepOptions o;
    o.axes = {parseGridArgument("environment.obstacles[0].radius=0.12,0.18"),
              parseGridArgument("robot.body_mass=0.8,1.1")};
    o.out_dir = (dir_ / out).string();
    return o;
  }

  fs::path dir_;
};

/// sweep.csv without its wall_s column (the only one that may differ between runs).
inline std::string withoutWallTime(const std::string& csv) {
  std::istringstream in(csv);
  std::string out, line;
  while (std::getline(in, line)) {
    // wall_s is the second-to-last field; folders and statuses hold no commas here.
    const auto last = line.rfind(',');
    const auto before = line.rfind(',', last - 1);
    out += line.substr(0, before) + line.substr(last) + "\n";
  }
  return out;
}

inline int dataRows(const std::string& csv) {
  int lines = 0;
  for (char c : csv) lines += c == '\n';
  return lines - 1;
}







inline bool haveGnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

}  // namespace flexplan::sweep_fixtures
