// Parameter sweeps: --grid parsing, case order, and real sweeps of the named problems kept small
// (the seed arm with 1 element per link, simulated; the parking robot with a 3-iteration Ipopt
// budget) so that each test takes about a second.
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

namespace flexplan {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string problem(const char* name) {
  return std::string(FLEXPLAN_TEST_PROBLEMS) + "/" + name + ".yaml";
}

/// The message of the std::invalid_argument that `f` throws ("" if it throws nothing).
template <class F>
std::string invalidArgument(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// ------------------------------------------------------------------------------ --grid parsing

TEST(ParseGridArgument, ListValuesAreVerbatimYaml) {
  SweepAxis a = parseGridArgument("objective.type=peak_tip_deflection,energy");
  EXPECT_EQ(a.key, "objective.type");
  EXPECT_THAT(a.values, ElementsAre("peak_tip_deflection", "energy"));
  EXPECT_EQ(a.spacing, SweepAxis::Spacing::List);
  // Commas inside flow sequences, mappings and quotes do not split; spaces around values go.
  a = parseGridArgument("limits.tau=[1, 1, 1], [2,2,2] ,{a: 1, b: 2},'x,y'");
  EXPECT_THAT(a.values, ElementsAre("[1, 1, 1]", "[2,2,2]", "{a: 1, b: 2}", "'x,y'"));
  EXPECT_THAT(parseGridArgument("robot.links[0].elements=3").values, ElementsAre("3"));
}

TEST(ParseGridArgument, LinearRangeIncludesBothEnds) {
  const SweepAxis a = parseGridArgument("robot.links[0].length=0.1:0.3:3");
  EXPECT_EQ(a.key, "robot.links[0].length");
  EXPECT_THAT(a.values, ElementsAre("0.1", "0.2", "0.3"));
  EXPECT_EQ(a.spacing, SweepAxis::Spacing::Linear);
  EXPECT_THAT(parseGridArgument("k=1:-1:5").values, ElementsAre("1", "0.5", "0", "-0.5", "-1"));
}

TEST(ParseGridArgument, LogRangeIsGeometric) {
  const SweepAxis a = parseGridArgument("robot.damping.beta=1e-4:1e-2:3:log");
  EXPECT_THAT(a.values, ElementsAre("0.0001", "0.001", "0.01"));
  EXPECT_EQ(a.spacing, SweepAxis::Spacing::Log);
  EXPECT_THAT(parseGridArgument("k=1:8:4:log").values, ElementsAre("1", "2", "4", "8"));
}

TEST(ParseGridArgument, BadSyntaxSaysWhatWasExpected) {
  auto message = [](const std::string& arg) {
    return invalidArgument([&] { parseGridArgument(arg); });
  };
  EXPECT_THAT(message("robot.damping.beta"), HasSubstr("no '='"));
  EXPECT_THAT(message("=1,2"), HasSubstr("key path before '=' is empty"));
  EXPECT_THAT(message("k="), HasSubstr("no values"));
  EXPECT_THAT(message("k=1,,2"), HasSubstr("value 2 of 3 is empty"));
  EXPECT_THAT(message("k=1:2"), HasSubstr("got 2 ':'-separated fields"));
  EXPECT_THAT(message("k=a:2:3"), HasSubstr("LO must be a finite number, got 'a'"));
  EXPECT_THAT(message("k=1:2:1"), HasSubstr("N must be an integer in [2,"));
  EXPECT_THAT(message("k=1:2:2.5"), HasSubstr("got '2.5'"));
  EXPECT_THAT(message("k=1:2:3:lin"), HasSubstr("must be 'log', got 'lin'"));
  EXPECT_THAT(message("k=0:1:3:log"), HasSubstr("LO > 0 and HI > 0, got LO = 0"));
  EXPECT_THAT(message("k=1:-1:3:log"), HasSubstr("HI = -1"));
  EXPECT_THAT(message("k=0:1:3:log"), HasSubstr("--grid 'k=0:1:3:log'"));  // quotes the argument
}

// ------------------------------------------------------------------------------ cases, options

SweepAxis axis(const std::string& key, std::vector<std::string> values) {
  SweepAxis a;
  a.key = key;
  a.values = std::move(values);
  return a;
}

TEST(SweepCases, ProductRunsTheLastAxisFastest) {
  const auto cases = sweepCases({axis("a", {"1", "2"}), axis("b", {"x", "y", "z"})}, false);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_THAT(cases[0].values, ElementsAre("1", "x"));
  EXPECT_THAT(cases[1].values, ElementsAre("1", "y"));
  EXPECT_THAT(cases[3].values, ElementsAre("2", "x"));
  EXPECT_THAT(cases[5].overrides, ElementsAre("a=2", "b=z"));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(cases[static_cast<std::size_t>(i)].index, i);
  EXPECT_EQ(cases[5].id, "0005");
}

TEST(SweepCases, ZipPairsValuesAndNeedsEqualLengths) {
  const auto cases = sweepCases({axis("a", {"1", "2", "3"}), axis("b", {"x", "y", "z"})}, true);
  ASSERT_EQ(cases.size(), 3u);
  EXPECT_THAT(cases[1].values, ElementsAre("2", "y"));
  const std::string message = invalidArgument([] {
    sweepCases({axis("a", {"1", "2", "3"}), axis("b", {"x", "y"})}, true);
  });
  EXPECT_THAT(message, HasSubstr("--zip"));
  EXPECT_THAT(message, HasSubstr("3 (a), 2 (b)"));
}

TEST(SweepOptions, ValidateRejectsDuplicateKeysJobsAndMissingAxes) {
  SweepOptions o;
  EXPECT_THAT(invalidArgument([&] { o.validate(); }), HasSubstr("no --grid"));
  o.axes = {axis("a", {"1"}), axis("a", {"2"})};
  EXPECT_THAT(invalidArgument([&] { o.validate(); }), HasSubstr("swept twice"));
  o.axes = {axis("a", {"1"})};
  o.jobs = 0;
  EXPECT_THAT(invalidArgument([&] { o.validate(); }), HasSubstr("got 0"));
  o.jobs = 2;
  EXPECT_NO_THROW(o.validate());
}

TEST(SweepCsv, QuotesFieldsWithCommasAndWritesNan) {
  SweepRow row;
  row.sweep_case = sweepCases({axis("limits.tau", {"[1, 2]"})}, false)[0];
  row.status = "Infeasible";
  row.evaluations = 7;
  row.folder = "cases/0000";
  EXPECT_EQ(sweepCsvText({"limits.tau"}, {row}),
            "case,limits.tau,status,objective,violation,evaluations,wall_s,folder\n"
            "0000,\"[1, 2]\",Infeasible,nan,nan,7,0.000,cases/0000\n");
}

// ------------------------------------------------------------------------------ real sweeps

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
std::string withoutWallTime(const std::string& csv) {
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

int dataRows(const std::string& csv) {
  int lines = 0;
  for (char c : csv) lines += c == '\n';
  return lines - 1;
}

TEST_F(SweepRun, SimulatedArmSweepWritesRowsAndRunFolders) {
  const SweepReport r = runSweep(problem("yue2002-frm3"), smallArm(), armOptions("arm"));
  ASSERT_EQ(r.total, 6);
  ASSERT_TRUE(r.complete());
  EXPECT_EQ(r.ran, 6);
  EXPECT_EQ(r.failures, 0);
  EXPECT_FALSE(r.interrupted);
  const std::string csv = readFile(dir_ / "arm" / "sweep.csv");
  EXPECT_EQ(csv.rfind("case,robot.payload.mass,robot.damping.beta,status,objective,violation,"
                      "evaluations,wall_s,folder\n",
                      0),
            0u);
  EXPECT_EQ(dataRows(csv), 6);
  EXPECT_THAT(csv, HasSubstr("\n0004,0.2,0.0005,simulated,"));
  for (const SweepRow& row : r.rows) {
    EXPECT_EQ(row.status, "simulated");
    EXPECT_GT(row.objective, 0.0);  // peak tip deflection of the start point
    const fs::path folder = dir_ / "arm" / row.folder;
    EXPECT_TRUE(fs::exists(folder / "trajectory.csv")) << folder;
    const auto j = nlohmann::json::parse(readFile(folder / "summary.json"));
    EXPECT_EQ(j["status"], "simulated");
    EXPECT_NE(
        j["options"]["problem_yaml"].get<std::string>().find("mass: " + row.sweep_case.values[0]),
        std::string::npos);
  }
  // A heavier payload deflects the tip more (same motion): the values really reach the model.
  EXPECT_GT(r.rows[3].objective, r.rows[0].objective);
}

TEST_F(SweepRun, ParallelSweepEqualsSerialSweep) {
  SweepOptions serial = parkingOptions("serial"), parallel = parkingOptions("parallel");
  parallel.jobs = 2;
  const SweepReport a = runSweep(problem("diffdrive-parking"), shortParking(), serial);
  const SweepReport b = runSweep(problem("diffdrive-parking"), shortParking(), parallel);
  ASSERT_TRUE(a.complete());
  ASSERT_TRUE(b.complete());
  const std::string csv_a = readFile(dir_ / "serial" / "sweep.csv");
  EXPECT_EQ(withoutWallTime(csv_a), withoutWallTime(readFile(dir_ / "parallel" / "sweep.csv")));
  EXPECT_EQ(dataRows(csv_a), 4);
  for (const SweepRow& row : a.rows) {
    EXPECT_GT(row.evaluations, 3) << row.folder;  // really solved
    const auto ja = nlohmann::json::parse(readFile(dir_ / "serial" / row.folder / "summary.json"));
    const auto jb =
        nlohmann::json::parse(readFile(dir_ / "parallel" / row.folder / "summary.json"));
    EXPECT_EQ(ja["x"], jb["x"]) << row.folder;
    EXPECT_EQ(ja["options"], jb["options"]) << row.folder;  // the single-thread cap is not recorded
    EXPECT_EQ(readFile(dir_ / "serial" / row.folder / "trajectory.csv"),
              readFile(dir_ / "parallel" / row.folder / "trajectory.csv"));
  }

  // And the simulated arm, with -j 2 against -j 1.
  SweepOptions arm1 = armOptions("arm1"), arm2 = armOptions("arm2");
  arm2.jobs = 2;
  runSweep(problem("yue2002-frm3"), smallArm(), arm1);
  runSweep(problem("yue2002-frm3"), smallArm(), arm2);
  EXPECT_EQ(withoutWallTime(readFile(dir_ / "arm1" / "sweep.csv")),
            withoutWallTime(readFile(dir_ / "arm2" / "sweep.csv")));
}

TEST_F(SweepRun, RerunSkipsFinishedCasesAndLeavesTheirFoldersAlone) {
  const SweepOptions o = armOptions("arm");
  runSweep(problem("yue2002-frm3"), smallArm(), o);
  const fs::path csv = dir_ / "arm" / "sweep.csv";
  const std::string complete = readFile(csv);

  // As if killed after four cases: the table has four rows; case 4 left a half-written file.
  std::istringstream in(complete);
  std::string truncated, line;
  for (int i = 0; i < 5 && std::getline(in, line); ++i) truncated += line + "\n";
  std::ofstream(csv) << truncated;
  std::ofstream(dir_ / "arm" / "cases" / "0004" / "summary.json.tmp") << "{\"stat";
  std::ofstream(dir_ / "arm" / "cases" / "0000" / "marker") << "untouched";
  const auto stamp = fs::last_write_time(dir_ / "arm" / "cases" / "0001" / "summary.json");

  int progress_calls = 0;
  const SweepReport r =
      runSweep(problem("yue2002-frm3"), smallArm(), o, [&](const SweepProgress& p) {
        ++progress_calls;
        EXPECT_EQ(p.resumed, 4);
        EXPECT_EQ(p.total, 6);
      });
  EXPECT_EQ(r.resumed, 4);
  EXPECT_EQ(r.ran, 2);
  EXPECT_GT(progress_calls, 0);
  EXPECT_TRUE(fs::exists(dir_ / "arm" / "cases" / "0000" / "marker"));
  EXPECT_EQ(fs::last_write_time(dir_ / "arm" / "cases" / "0001" / "summary.json"), stamp);
  EXPECT_FALSE(fs::exists(dir_ / "arm" / "cases" / "0004" / "summary.json.tmp"));
  EXPECT_EQ(withoutWallTime(readFile(csv)), withoutWallTime(complete));

  // Everything finished: a third run does nothing.
  const SweepReport again = runSweep(problem("yue2002-frm3"), smallArm(), o);
  EXPECT_EQ(again.resumed, 6);
  EXPECT_EQ(again.ran, 0);
}

TEST_F(SweepRun, ChangedSweepIsRefusedUnlessFresh) {
  SweepOptions o = armOptions("arm");
  runSweep(problem("yue2002-frm3"), smallArm(), o);
  o.axes[0] = parseGridArgument("robot.payload.mass=0.05,0.3");
  EXPECT_THAT(invalidArgument([&] { runSweep(problem("yue2002-frm3"), smallArm(), o); }),
              HasSubstr("different sweep (it differs in the --grid axes"));
  // Another base override changes the problem hash.
  std::vector<std::string> other = smallArm();
  other.push_back("robot.damping.alpha=0.1");
  EXPECT_THAT(invalidArgument([&] { runSweep(problem("yue2002-frm3"), other, armOptions("arm")); }),
              HasSubstr("the problem (file, --set or --optimizer"));
  o.fresh = true;
  const SweepReport r = runSweep(problem("yue2002-frm3"), smallArm(), o);
  EXPECT_EQ(r.ran, 6);
  EXPECT_EQ(r.resumed, 0);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_THAT(r.notes[0], HasSubstr("discarded"));
  EXPECT_THAT(readFile(dir_ / "arm" / "sweep.csv"), HasSubstr(",0.3,"));
}

TEST_F(SweepRun, StopEndsTheSweepWithFinishedCasesRecorded) {
  bool stop = false;
  const SweepReport r = runSweep(
      problem("yue2002-frm3"), smallArm(), armOptions("arm"),
      [&](const SweepProgress& p) { stop = p.finished >= 2; }, [&] { return stop; });
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.rows.size(), 2u);  // serial: checked before each case starts
  EXPECT_EQ(dataRows(readFile(dir_ / "arm" / "sweep.csv")), 2);
  EXPECT_FALSE(fs::exists(dir_ / "arm" / "cases" / "0002"));

  // A solve asked to stop mid-way is not recorded.
  int polls = 0;  // 1: before case 0 starts, 2: Ipopt's iteration 0, 3: iteration 1
  const SweepReport t = runSweep(problem("diffdrive-parking"), shortParking(),
                                 parkingOptions("parking"), {}, [&] { return ++polls > 2; });
  EXPECT_TRUE(t.interrupted);
  EXPECT_TRUE(t.rows.empty());
  EXPECT_EQ(dataRows(readFile(dir_ / "parking" / "sweep.csv")), 0);
}

TEST_F(SweepRun, BadKeyIsFoundBeforeAnyCaseRuns) {
  SweepOptions o = armOptions("arm");
  o.axes.push_back(parseGridArgument("robot.colour=red,blue"));
  const std::string message =
      invalidArgument([&] { runSweep(problem("yue2002-frm3"), smallArm(), o); });
  EXPECT_THAT(message, HasSubstr("robot.colour"));
  EXPECT_THAT(message, HasSubstr("sweep case 0000"));
  EXPECT_FALSE(fs::exists(dir_ / "arm"));

  o = armOptions("arm");
  o.axes[0] = parseGridArgument("robot.payload.mass=0.1,heavy");
  EXPECT_THAT(invalidArgument([&] { runSweep(problem("yue2002-frm3"), smallArm(), o); }),
              HasSubstr("robot.payload.mass"));
  EXPECT_FALSE(fs::exists(dir_ / "arm"));
}

bool haveGnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

TEST_F(SweepRun, PlotDrawsLineAndHeatMap) {
  if (!haveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  const SweepReport two = runSweep(problem("yue2002-frm3"), smallArm(), armOptions("heat"));
  const SweepOptions o2 = armOptions("heat");
  const PlotReport heat = writeSweepPlot(two, o2.axes, false);
  EXPECT_TRUE(heat.warnings.empty()) << heat.warnings.front();
  EXPECT_TRUE(fs::exists(dir_ / "heat" / "sweep.png"));
  EXPECT_THAT(readFile(dir_ / "heat" / "sweep.gp"), HasSubstr("boxxyerror"));

  SweepOptions o1 = armOptions("line");
  o1.axes = {parseGridArgument("objective.type=peak_tip_deflection,rms_tip_deflection")};
  const SweepReport one = runSweep(problem("yue2002-frm3"), smallArm(), o1);
  const PlotReport line = writeSweepPlot(one, o1.axes, false);
  EXPECT_TRUE(line.warnings.empty()) << line.warnings.front();
  EXPECT_TRUE(fs::exists(dir_ / "line" / "sweep.png"));
  EXPECT_THAT(readFile(dir_ / "line" / "sweep.gp"),
              HasSubstr("\"rms_tip_deflection\" 1"));  // labelled tics
}

}  // namespace
}  // namespace flexplan
