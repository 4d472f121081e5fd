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
using flexplan::test::elements;
using flexplan::test::haveGnuplot;
using flexplan::test::readFile;
namespace fs = std::filesystem;


TEST_F(FlexplanCommand, VersionPrintsTheProjectVersion) {
  const CommandRun r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("flexplan "), std::string::npos) << r.out;
}

TEST_F(FlexplanCommand, AMistypedVerbIsNamedWithTheVerbsAndTheNearestOne) {
  // CLI11 took the verb for a stray argument and said only "A subcommand is required".
  const CommandRun r = run("slove yue2002-frm3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown command 'slove'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("list, check, modes, simulate, solve,"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'solve'?"), std::string::npos) << r.err;
  const CommandRun far = run("frobnicate");
  EXPECT_EQ(far.code, 2);
  EXPECT_NE(far.err.find("unknown command 'frobnicate'"), std::string::npos) << far.err;
  EXPECT_EQ(far.err.find("did you mean"), std::string::npos) << far.err;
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
