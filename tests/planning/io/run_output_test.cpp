#include "planning/io/run_output.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "support/scoped_env.hpp"
#include <nlohmann/json.hpp>

#include "flexplan/version.hpp"

namespace flexplan {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A fresh, empty directory per test, removed afterwards.
class RunOutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("flexplan_run_output_" + std::string(info->name()) + "_" +
                                        std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string read(const std::string& name) const {
    std::ifstream in(dir_ / name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  bool anyTmpLeft() const {
    for (const auto& entry : fs::directory_iterator(dir_))
      if (entry.path().extension() == ".tmp") return true;
    return false;
  }

  fs::path dir_;
};

/// Two joints, three samples, limits, a frame, an obstacle and a target: all a run folder needs.
RunRecord sampleRecord() {
  RunRecord r;
  r.columns = {"t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau1", "tau2", "tip_dx", "tip_dy", "tip_deflection"};
  r.table.resize(3, static_cast<Eigen::Index>(r.columns.size()));
  for (Eigen::Index k = 0; k < 3; ++k)
    for (Eigen::Index c = 0; c < r.table.cols(); ++c) r.table(k, c) = 0.5 * static_cast<double>(k) + 0.01 * static_cast<double>(c);
  r.table(1, 1) = 0.12345678901234;  // %.10g keeps ten significant digits
  r.column_limits["qd1"] = {-8.0, 8.0};
  r.column_limits["q1"] = {-kInfinity, 3.0};
  r.metrics["peak_abs_tau1"] = 1.5;
  r.metrics["not_finite"] = kInfinity;
  r.stats.steps = 42;
  r.stats.rhs_evaluations = 99;
  r.stats.wall_time_s = 0.25;
  RobotFrame frame;
  frame.t = 0.5;
  Eigen::Matrix2Xd line(2, 3);
  line << 0, 0.25, 0.5, 0, 0.1, 0.1;
  frame.polylines.push_back(planarPolyline(line));
  r.frames = {frame, frame};
  r.frames[1].t = 1.0;
  ObstacleSpec disc;
  disc.center = Eigen::Vector3d(0.3, 0.3, 0.0);
  disc.radius = 0.05;
  r.obstacles.push_back(disc);
  r.targets.push_back(Eigen::Vector3d(0.5, 0.1, 0.0));
  return r;
}

SolveResult sampleResult() {
  SolveResult s;
  s.status = SolveStatus::Feasible;
  s.message = "GA: 2 generation(s)";
  s.optimizer = "ga";
  s.x = Eigen::Vector2d(0.25, -1.5);
  s.objective = 0.0125;
  s.max_violation = kNaN;
  s.iterations = 2;
  s.evaluations = 12;
  s.gradient_evaluations = 0;
  s.wall_time_s = 0.5;
  s.history = {{0, 0.02, 0.1, 4, 0.1}, {1, 0.015, 0.0, 8, 0.2}, {2, 0.0125, 0.0, 12, 0.3}};
  return s;
}

RunContext sampleContext() {
  RunContext c;
  c.command = "solve";
  c.problem_name = "two-link";
  c.problem_source = "problems/two-link.yaml";
  c.problem_hash = "0123456789abcdef";
  c.resolved_yaml = "name: two-link\n";
  c.optimizer.name = "ga";
  c.optimizer.seed = 7;
  c.optimizer.options["population"] = 4L;
  c.optimizer.options["sbx_eta"] = kNaN;
  c.variable_names = {"via1.q1", "via1.q2"};
  return c;
}

TEST_F(RunOutputTest, TrajectoryCsvHasHeaderAndFullPrecisionRows) {
  writeTrajectoryCsv(dir_, sampleRecord());
  std::istringstream csv(read("trajectory.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t,q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2,tip_dx,tip_dy,tip_deflection");
  std::getline(csv, line);
  EXPECT_EQ(line.substr(0, 7), "0,0.01,");
  std::getline(csv, line);
  EXPECT_EQ(line.substr(0, 16), "0.5,0.123456789,") << line;  // ten significant digits
}

TEST_F(RunOutputTest, TrajectoryCsvRejectsColumnMismatch) {
  RunRecord r = sampleRecord();
  r.columns.pop_back();
  EXPECT_THROW(writeTrajectoryCsv(dir_, r), std::invalid_argument);
}

TEST_F(RunOutputTest, HistoryCsvListsEveryEntry) {
  writeHistoryCsv(dir_, sampleResult());
  EXPECT_EQ(read("history.csv"),
            "iteration,objective,violation,evaluations,elapsed_s\n"
            "0,0.02,0.1,4,0.1\n1,0.015,0,8,0.2\n2,0.0125,0,12,0.3\n");
}

TEST_F(RunOutputTest, SummaryJsonHasResultContextAndSimulation) {
  writeSummaryJson(dir_, sampleContext(), sampleResult(), sampleRecord());
  const auto j = nlohmann::json::parse(read("summary.json"));
  EXPECT_EQ(j["status"], "Feasible");
  EXPECT_EQ(j["success"], true);
  EXPECT_EQ(j["optimizer"], "ga");
  EXPECT_DOUBLE_EQ(j["objective"].get<double>(), 0.0125);
  EXPECT_TRUE(j["max_violation"].is_null());  // NaN
  EXPECT_DOUBLE_EQ(j["x"]["via1.q1"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(j["x"]["via1.q2"].get<double>(), -1.5);
  EXPECT_EQ(j["iterations"], 2);
  EXPECT_EQ(j["evaluations"], 12);
  EXPECT_EQ(j["gradient_evaluations"], 0);
  EXPECT_DOUBLE_EQ(j["wall_time_s"].get<double>(), 0.5);
  EXPECT_EQ(j["seed"], 7);
  EXPECT_EQ(j["options"]["optimizer"]["options"]["population"], 4);
  EXPECT_TRUE(j["options"]["optimizer"]["options"]["sbx_eta"].is_null());
  EXPECT_EQ(j["options"]["problem_yaml"], "name: two-link\n");
  EXPECT_EQ(j["problem"]["name"], "two-link");
  EXPECT_EQ(j["problem"]["source"], "problems/two-link.yaml");
  EXPECT_EQ(j["problem"]["hash"], "0123456789abcdef");
  EXPECT_EQ(j["version"], kVersion);
  EXPECT_DOUBLE_EQ(j["metrics"]["peak_abs_tau1"].get<double>(), 1.5);
  EXPECT_TRUE(j["metrics"]["not_finite"].is_null());  // inf
  EXPECT_EQ(j["simulation"]["steps"], 42);
  EXPECT_EQ(j["simulation"]["rhs_evaluations"], 99);
  EXPECT_DOUBLE_EQ(j["simulation"]["wall_time_s"].get<double>(), 0.25);
  EXPECT_EQ(j["simulation"]["samples"], 3);
}

TEST_F(RunOutputTest, SummaryJsonNamesVariablesByIndexWhenNamesDoNotMatch) {
  RunContext c = sampleContext();
  c.variable_names = {"only_one"};
  const auto j = nlohmann::json::parse(summaryJsonText(c, nullptr, Eigen::Vector2d(1, 2), sampleRecord()));
  EXPECT_DOUBLE_EQ(j["x"]["x0"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["x"]["x1"].get<double>(), 2.0);
}

TEST_F(RunOutputTest, SimulationSummaryHasNoSolverFields) {
  RunRecord r = sampleRecord();
  writeSimulationSummaryJson(dir_, sampleContext(), Eigen::Vector2d(0.1, 0.2), r);
  auto j = nlohmann::json::parse(read("summary.json"));
  EXPECT_EQ(j["status"], "simulated");
  EXPECT_TRUE(j["optimizer"].is_null());
  EXPECT_FALSE(j.contains("iterations"));
  EXPECT_DOUBLE_EQ(j["x"]["via1.q2"].get<double>(), 0.2);

  r.ok = false;
  r.message = "CV_TOO_MUCH_WORK";
  writeSimulationSummaryJson(dir_, sampleContext(), Eigen::Vector2d(0.1, 0.2), r);
  j = nlohmann::json::parse(read("summary.json"));
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["success"], false);
  EXPECT_EQ(j["simulation"]["message"], "CV_TOO_MUCH_WORK");
}

// writeFileAtomic itself: tests/planning/output/atomic_file_test.cpp.
TEST_F(RunOutputTest, WritersLeaveNoTmpFiles) {
  writeTrajectoryCsv(dir_, sampleRecord());
  writeHistoryCsv(dir_, sampleResult());
  writeSummaryJson(dir_, sampleContext(), sampleResult(), sampleRecord());
  EXPECT_TRUE(fs::exists(dir_ / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "history.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "summary.json"));
  EXPECT_FALSE(anyTmpLeft());
}

TEST_F(RunOutputTest, SummaryOfAFileNamedInAnotherEncodingIsStillWritten) {
  RunContext c = sampleContext();
  c.problem_source = "problems/caf\xe9.yaml";  // a Latin-1 file name: not UTF-8
  writeSummaryJson(dir_, c, sampleResult(), sampleRecord());
  const std::string text = read("summary.json");
  EXPECT_NE(text.find("problems/caf\xef\xbf\xbd.yaml"), std::string::npos);  // U+FFFD in its place
}

using testing::ScopedEnv;

bool haveGnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

bool isPng(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  return in && magic[1] == 'P' && magic[2] == 'N' && magic[3] == 'G';
}

TEST_F(RunOutputTest, PlotsAreWrittenWhenGnuplotExists) {
  if (!haveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  const RunRecord record = sampleRecord();
  const SolveResult result = sampleResult();
  writeTrajectoryCsv(dir_, record);
  writeHistoryCsv(dir_, result);
  const PlotReport report = writePlots(dir_, record, &result);
  EXPECT_TRUE(report.warnings.empty()) << report.warnings.front();
  for (const char* name : {"joint1.png", "joint2.png", "tip_deflection.png", "frames.png", "convergence.png"}) {
    EXPECT_TRUE(isPng(dir_ / name)) << name;
  }
  EXPECT_EQ(report.files.size(), 5u);
  EXPECT_TRUE(fs::exists(dir_ / "plots.gp"));
  EXPECT_TRUE(fs::exists(dir_ / "frames.dat"));
  EXPECT_FALSE(anyTmpLeft());
}

TEST_F(RunOutputTest, PlotsWithoutResultHaveNoConvergence) {
  if (!haveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  const RunRecord record = sampleRecord();
  writeTrajectoryCsv(dir_, record);
  const PlotReport report = writePlots(dir_, record, nullptr);
  EXPECT_TRUE(report.warnings.empty());
  EXPECT_FALSE(fs::exists(dir_ / "convergence.png"));
  EXPECT_TRUE(isPng(dir_ / "joint1.png"));
}

TEST_F(RunOutputTest, MissingGnuplotIsAWarningNotAnError) {
  const ScopedEnv env("FLEXPLAN_GNUPLOT", "/nonexistent/gnuplot");
  const RunRecord record = sampleRecord();
  writeTrajectoryCsv(dir_, record);
  PlotReport report;
  EXPECT_NO_THROW(report = writePlots(dir_, record, nullptr));
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("not found"), std::string::npos);
  EXPECT_TRUE(report.files.empty());
  EXPECT_FALSE(fs::exists(dir_ / "joint1.png"));
}

TEST_F(RunOutputTest, FailingGnuplotIsAWarningPerFigure) {
  const ScopedEnv env("FLEXPLAN_GNUPLOT", "false");  // exists, always fails
  const RunRecord record = sampleRecord();
  writeTrajectoryCsv(dir_, record);
  const PlotReport report = writePlots(dir_, record, nullptr);
  EXPECT_EQ(report.warnings.size(), 4u);  // joint1, joint2, tip_deflection, frames
  EXPECT_TRUE(report.files.empty());
  EXPECT_FALSE(anyTmpLeft());
}

}  // namespace
}  // namespace flexplan
