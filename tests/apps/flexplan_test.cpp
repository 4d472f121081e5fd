// The flexplan command, run as a subprocess (FLEXPLAN_COMMAND) the way a user runs it: exit
// codes, messages and the run folder. Problems are kept small (1-2 elements per link, 10 ms
// output) so that the whole suite takes seconds.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;
namespace fs = std::filesystem;

/// Overrides for a small, fast model of the seed arm.
std::string elements(int per_link) {
  std::string s;
  for (int i = 0; i < 3; ++i) s += " --set 'robot.links[" + std::to_string(i) + "].elements=" + std::to_string(per_link) + "'";
  return s;
}

TEST_F(FlexplanCommand, VersionPrintsTheProjectVersion) {
  const CommandRun r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("flexplan "), std::string::npos) << r.out;
}

TEST_F(FlexplanCommand, ListShowsTheSeedProblem) {
  const CommandRun r = run("list");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("yue2002-frm3"), std::string::npos) << r.out;
}

TEST_F(FlexplanCommand, CheckPrintsResolvedProblemAndVariables) {
  const CommandRun r = run("check yue2002-frm3");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("name: yue2002-frm3"), std::string::npos);
  EXPECT_NE(r.out.find("decision variables:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("via1.q1"), std::string::npos);
  EXPECT_NE(r.out.find("constraints:"), std::string::npos);
}

TEST_F(FlexplanCommand, CheckShowsOverriddenValues) {
  const CommandRun r = run("check yue2002-frm3 --set 'robot.links[1].elements=7'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("elements: 7"), std::string::npos);
}

std::vector<double> frequencies(const std::string& json_text) {
  return nlohmann::json::parse(json_text).at("frequencies_hz").get<std::vector<double>>();
}

TEST_F(FlexplanCommand, ModesLockedAreAscendingPositiveFirstNear2_4Hz) {
  const CommandRun r = run("modes yue2002-frm3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["joints"], "locked");
  EXPECT_EQ(j["q"].size(), 3u);
  const auto hz = frequencies(r.out);
  ASSERT_EQ(hz.size(), 24u);  // 3 links x 4 elements x 2 dofs
  EXPECT_GT(hz[0], 0.0);
  for (std::size_t i = 1; i < hz.size(); ++i) EXPECT_LE(hz[i - 1], hz[i]);
  EXPECT_NEAR(hz[0], 2.4, 0.2);
}

TEST_F(FlexplanCommand, ModesFreeStartWithThreeZeros) {
  const CommandRun r = run("modes yue2002-frm3 --joints free --json --at 0.1,0.5,-0.3");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto hz = frequencies(r.out);
  ASSERT_EQ(hz.size(), 27u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(hz[static_cast<std::size_t>(i)], 0.0, 1e-6);
  EXPECT_GT(hz[3], 1.0);
}

TEST_F(FlexplanCommand, ModesCountLimitsTheList) {
  const CommandRun r = run("modes yue2002-frm3 --json --count 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(frequencies(r.out).size(), 2u);
}

TEST_F(FlexplanCommand, ModesAtWrongLengthIsBadInput) {
  const CommandRun r = run("modes yue2002-frm3 --at 1,2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("flexplan: error: --at"), std::string::npos) << r.err;
}

/// ":<line>:", built by appending (GCC 12 -O3 warns falsely on ":" + std::to_string(...)).
std::string linePosition(int line) {
  std::string s(1, ':');
  s.append(std::to_string(line)).push_back(':');
  return s;
}

TEST_F(FlexplanCommand, MalformedProblemFileNamesKeyAndLine) {
  // The seed file with an unknown key right after robot.gravity.
  std::istringstream seed(readFile(fs::path(FLEXPLAN_TEST_PROBLEMS) / "yue2002-frm3.yaml"));
  std::string text, line;
  int bad_line = 0, number = 0;
  while (std::getline(seed, line)) {
    text += line + "\n";
    ++number;
    if (line.rfind("  gravity:", 0) == 0) {
      text += "  colour: red\n";
      bad_line = ++number;
    }
  }
  ASSERT_GT(bad_line, 0);
  std::ofstream(dir_ / "bad.yaml") << text;
  const CommandRun r = run("check bad.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("flexplan: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("robot.colour"), std::string::npos) << r.err;
  const std::string position = linePosition(bad_line);
  EXPECT_NE(r.err.find(position), std::string::npos) << position << " in " << r.err;
}

TEST_F(FlexplanCommand, BadOverridePathIsBadInput) {
  const CommandRun r = run("check yue2002-frm3 --set 'robot.links[9].length=1'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("robot.links[9]"), std::string::npos) << r.err;
}

TEST_F(FlexplanCommand, UnknownOptimizerIsBadInput) {
  CommandRun r = run("solve yue2002-frm3 --optimizer simulated_annealing --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("optimizer.name"), std::string::npos) << r.err;
  r = run("solve yue2002-frm3 --optimizer nlopt:NO_SUCH_ALGORITHM --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("NO_SUCH_ALGORITHM"), std::string::npos) << r.err;
}

TEST_F(FlexplanCommand, UnknownProblemAndBadArgumentsAreBadInput) {
  EXPECT_EQ(run("check no-such-problem").code, 2);
  EXPECT_EQ(run("check").code, 2);                      // PROBLEM missing
  EXPECT_EQ(run("frobnicate").code, 2);                 // no such command
  EXPECT_EQ(run("modes yue2002-frm3 --joints wobbly").code, 2);
  const CommandRun r = run("simulate yue2002-frm3 --to 1,2,3");  // --duration missing
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--duration"), std::string::npos) << r.err;
}

TEST_F(FlexplanCommand, SimulateWithWrongXLengthNamesExpectedCount) {
  const CommandRun r = run("simulate yue2002-frm3 --x 1,2" + elements(1));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("expected 7"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("got 2"), std::string::npos) << r.err;
}

TEST_F(FlexplanCommand, SimulateToJointGoalWritesTrajectoryAndSummary) {
  // Default run folder: results/<name>/simulate under the working directory.
  const CommandRun r = run("simulate yue2002-frm3 --to 2.0,0.9,0.1 --duration 2 --dt 0.01" + elements(2));
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path folder = dir_ / "results" / "yue2002-frm3" / "simulate";
  std::istringstream csv(readFile(folder / "trajectory.csv"));
  std::string header, first, row;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3,tau1,tau2,tau3,tip_dx,tip_dy,tip_deflection");
  std::getline(csv, first);
  EXPECT_EQ(first.rfind("0,0.2,0.8,0.6,", 0), 0u) << first;  // starts at start.q, at rest
  int rows = 1;
  std::string last = first;
  while (std::getline(csv, row)) {
    ++rows;
    last = row;
  }
  EXPECT_EQ(rows, 301);  // 0..2 s every 10 ms, then the 1 s residual-vibration window
  EXPECT_EQ(last.rfind("3,2,0.9,0.1,", 0), 0u) << last;  // at rest at the goal after arrival

  const auto j = nlohmann::json::parse(readFile(folder / "summary.json"));
  EXPECT_EQ(j["status"], "simulated");
  EXPECT_TRUE(j["x"].empty());  // a fixed quintic has no decision variables
  EXPECT_GT(j["metrics"]["peak_abs_tau1"].get<double>(), 0.0);
  EXPECT_GT(j["metrics"]["peak_tip_deflection"].get<double>(), 0.0);
  EXPECT_GT(j["simulation"]["steps"].get<long>(), 0);
  EXPECT_GT(j["simulation"]["rhs_evaluations"].get<long>(), 0);
  EXPECT_NE(j["options"]["problem_yaml"].get<std::string>().find("via_points: 0"), std::string::npos);
}

bool haveGnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

TEST_F(FlexplanCommand, SolveWithTinyGaBudgetWritesTheRunFolder) {
  const CommandRun r = run("solve yue2002-frm3 --optimizer ga --seed 3 --quiet --out run"
                    " --set optimizer.options.population=4 --set optimizer.options.generations=1"
                    " --set optimizer.options.threads=1 --set simulation.output_dt=0.01" +
                    elements(1));
  ASSERT_NE(r.code, 2) << r.err;
  EXPECT_NE(r.out.find("status"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("via1.q1"), std::string::npos) << r.out;
  const fs::path folder = dir_ / "run";
  for (const char* name : {"summary.json", "trajectory.csv", "history.csv"})
    EXPECT_TRUE(fs::exists(folder / name)) << name;
  if (haveGnuplot()) {
    for (const char* name : {"joint1.png", "joint2.png", "joint3.png", "tip_deflection.png", "frames.png", "convergence.png"})
      EXPECT_TRUE(fs::exists(folder / name)) << name;
  }
  for (const auto& entry : fs::directory_iterator(folder)) EXPECT_NE(entry.path().extension(), ".tmp");

  const auto j = nlohmann::json::parse(readFile(folder / "summary.json"));
  EXPECT_EQ(j["optimizer"], "ga");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["success"].get<bool>(), r.code == 0);
  EXPECT_EQ(j["x"].size(), 7u);
  EXPECT_GE(j["evaluations"].get<long>(), 4);  // at least the initial population
  EXPECT_EQ(j["problem"]["name"], "yue2002-frm3");
  EXPECT_EQ(j["problem"]["hash"].get<std::string>().size(), 16u);
  EXPECT_EQ(readFile(folder / "history.csv").rfind("iteration,objective,violation,evaluations,elapsed_s\n", 0), 0u);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// flexplan sweep

namespace {

/// The seed arm simulated at its start point over 8 cases, 1 element per link (milliseconds
/// per case), written to `out`.
std::string armSweep(const std::string& out) {
  return "sweep yue2002-frm3 --simulate --quiet --grid robot.payload.mass=0.05,0.1,0.15,0.2"
         " --grid robot.damping.beta=0,1e-3 --set simulation.output_dt=0.01 --out " + out + elements(1);
}

/// sweep.csv without wall_s (second-to-last field), the one column that differs between runs.
std::string withoutWallTime(const std::string& csv) {
  std::istringstream in(csv);
  std::string out, line;
  while (std::getline(in, line)) {
    const auto last = line.rfind(',');
    out += line.substr(0, line.rfind(',', last - 1)) + line.substr(last) + "\n";
  }
  return out;
}

int lineCount(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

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

TEST_F(FlexplanCommand, CompareWritesTablesAndPlotsForTwoOptimizers) {
  const CommandRun r = run("compare diffdrive-parking --optimizers ipopt,ga --runs 2 --budget evaluations=40"
                           " --option ga:population=10 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("## Summary"), std::string::npos) << r.out;
  const fs::path folder = dir_ / "results" / "diffdrive-parking" / "compare";
  std::istringstream csv(readFile(folder / "compare.csv"));
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("optimizer,run,seed,kind,start,status,success,feasible,objective,violation,evaluations,", 0), 0u)
      << header;
  std::vector<std::string> rows;
  while (std::getline(csv, row)) rows.push_back(row);
  ASSERT_EQ(rows.size(), 4u);  // 2 optimizers x 2 runs, round by round
  EXPECT_EQ(rows[0].rfind("ipopt,0,1,local,problem,", 0), 0u) << rows[0];
  EXPECT_EQ(rows[3].rfind("ga,1,2,stochastic,seeded,", 0), 0u) << rows[3];
  const std::string md = readFile(folder / "compare.md");
  EXPECT_NE(md.find("budget: evaluations=40 per run"), std::string::npos) << md;
  EXPECT_NE(md.find("| ipopt | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| ga | 2 |"), std::string::npos) << md;
  EXPECT_EQ(readFile(folder / "compare_history.csv").rfind("optimizer,run,event,evaluations,elapsed_s,best_objective\n", 0), 0u);
  if (haveGnuplot()) {
    for (const char* name : {"compare_convergence_evaluations.png", "compare_convergence_time.png", "compare_profile.png"})
      EXPECT_TRUE(fs::exists(folder / name)) << name;
  }
}

TEST_F(FlexplanCommand, CompareBadBudgetOrOptimizerIsBadInput) {
  CommandRun r = run("compare diffdrive-parking --optimizers ipopt,ga --budget minutes=3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--budget: expected evaluations=N (an integer >= 1) or seconds=S"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("got 'minutes=3'"), std::string::npos) << r.err;
  r = run("compare diffdrive-parking --optimizers ipopt --budget evaluations=0");
  EXPECT_EQ(r.code, 2);
  r = run("compare diffdrive-parking --optimizers ipopt,simulated_annealing");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown optimizer 'simulated_annealing'"), std::string::npos) << r.err;
  r = run("compare diffdrive-parking --optimizers ipopt --option population=3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("OPTIMIZER:KEY=VALUE"), std::string::npos) << r.err;
  EXPECT_EQ(run("compare diffdrive-parking").code, 2);  // --optimizers missing
  EXPECT_FALSE(fs::exists(dir_ / "results"));            // nothing ran
}

}  // namespace

// ---------------------------------------------------------------------------- check --gradients

TEST_F(FlexplanCommand, CheckGradientsOfAProblemWithoutGradientsIsBadInput) {
  const CommandRun r = run("check diffdrive-parking --gradients");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("provides no gradients"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("simulation.gradient = finite_difference"), std::string::npos) << r.err;
}

TEST_F(FlexplanCommand, CheckGradientOptionsNeedGradientsAndAValidPoint) {
  EXPECT_EQ(run("check yue2002-frm3 --x 1,2").code, 2);             // --x without --gradients
  EXPECT_EQ(run("check yue2002-frm3 --gradients --seed 3").code, 2);  // --seed without --random
  EXPECT_EQ(run("check yue2002-frm3 --gradients --random 2 --x 1").code, 2);
  EXPECT_EQ(run("check yue2002-frm3 --gradients --tolerance -1").code, 2);
  const CommandRun r = run("check yue2002-frm3 --gradients --x 1,2 --set simulation.gradient=sensitivity" + elements(1));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("got 2"), std::string::npos) << r.err;
}

TEST_F(FlexplanCommand, CheckGradientsExitCodeFollowsTheTolerance) {
  // The seed arm's sensitivities against finite differences at the seed's (loose) integrator
  // tolerances: every relative error is <= 2 by construction, none is <= 1e-300.
  const std::string arm = "check yue2002-frm3 --gradients --set simulation.gradient=sensitivity"
                          " --set simulation.output_dt=0.02 --set simulation.constraint_dt=0.02" + elements(1);
  const CommandRun pass = run(arm + " --tolerance 2.5");
  EXPECT_EQ(pass.code, 0) << pass.err;
  for (const char* block : {"objective", "q_max", "tau", "tip_bound", "PASSED"})
    EXPECT_NE(pass.out.find(block), std::string::npos) << block << " in " << pass.out;
  const CommandRun fail = run(arm + " --tolerance 1e-300");
  EXPECT_EQ(fail.code, 1) << fail.err;
  EXPECT_NE(fail.out.find("FAILED"), std::string::npos) << fail.out;
}
