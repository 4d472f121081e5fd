// The verbs (apps/commands.hpp) refusing bad input up front and reporting failures where they
// belong: run through the command as a subprocess.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;
namespace fs = std::filesystem;

const std::string kSmall =
    " --set 'robot.links[0].elements=1' --set 'robot.links[1].elements=1' --set "
    "'robot.links[2].elements=1'";

TEST_F(FlexplanCommand, SimulateXOutsideTheBoundsIsBadInput) {
  const CommandRun r = run("simulate yue2002-frm3 --x 100,0,0,0,0,0,0" + kSmall);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("(entry 1) expected within ["), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("got 100"), std::string::npos) << r.err;
}

TEST_F(FlexplanCommand, SimulateDtLongerThanATenthOfTheMotionIsBadInput) {
  const CommandRun r = run("simulate yue2002-frm3 --to 0.1,0.2,0.3 --duration 1 --dt 0.6" + kSmall);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("--dt: expected at most"), std::string::npos) << r.err;
}

TEST_F(FlexplanCommand, NonFiniteCommandLineNumbersAreBadInputAtTheirOption) {
  CommandRun r = run("modes yue2002-frm3 --at nan,0,0");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--at: entry 1: expected a finite number, got nan"), std::string::npos)
      << r.err;
  r = run("simulate yue2002-frm3 --to 0,nan,0 --duration 1");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--to: entry 2: expected a finite number"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--set"), std::string::npos)
      << r.err;  // not blamed on a synthesized override
}

TEST_F(FlexplanCommand, FailedSimulationSaysWhyOnStderrAndQuietKeepsStdoutEmpty) {
  const CommandRun r =
      run("simulate yue2002-frm3 -q --out sim --set simulation.max_steps=3" + kSmall);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("simulation failed:"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(readFile(dir_ / "sim" / "summary.json"));
  EXPECT_EQ(summary["status"], "failed");
}

TEST_F(FlexplanCommand, SolveWhoseEvaluationsAllFailGivesTheReason) {
  const CommandRun r =
      run("solve yue2002-frm3 --optimizer ga --quiet --out run --set simulation.max_steps=3"
          " --set optimizer.options.population=4 --set optimizer.options.generations=1"
          " --set optimizer.options.threads=1" +
          kSmall);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("EvaluationFailed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the first:"), std::string::npos) << r.out;
  const auto summary = nlohmann::json::parse(readFile(dir_ / "run" / "summary.json"));
  EXPECT_NE(summary.dump().find("the first:"), std::string::npos) << summary.dump(2);
}

TEST_F(FlexplanCommand, IpoptAndNloptWhoseEvaluationsFailReportAStatusAndKeepTheRunFolder) {
  // Fault injection: CVODES hits its step limit in every evaluation, so Ipopt and NLopt get
  // failed evaluations from the start and return an error; the command reports it, exit 1.
  for (const std::string optimizer : {"ipopt", "nlopt:LN_COBYLA", "nlopt:LD_SLSQP"}) {
    const CommandRun r = run("solve yue2002-frm3 --optimizer " + optimizer +
                             " --quiet --out run --set simulation.max_steps=3" + kSmall);
    EXPECT_EQ(r.code, 1) << optimizer << ": " << r.err;
    const auto summary = nlohmann::json::parse(readFile(dir_ / "run" / "summary.json"));
    const std::string status = summary["status"].get<std::string>();
    EXPECT_FALSE(status == "Solved" || status == "Feasible") << optimizer << ": " << status;
    EXPECT_NE(summary.dump().find("CV_TOO_MUCH_WORK"), std::string::npos)
        << optimizer << ": " << summary.dump(2);  // the reason, from the first failed evaluation
    fs::remove_all(dir_ / "run");
  }
}

TEST_F(FlexplanCommand, UnreachableOrObstructedTasksAreRefusedByCheckAndSimulate) {
  // Every kind with a task-space start or goal refuses it through its own validate hook; before,
  // check and simulate exited 0 and only a solve found the task infeasible.
  const std::pair<std::string, std::string> cases[] = {
      {"puma-point-to-point --set 'goal={pose: [3, 0, 0.5, 0, 0, 0]}'", "goal.pose: out of reach"},
      {"puma-point-to-point --set 'goal={pose: [0.55, 0.30, 0.78, 0, 0, 0]}'",
       "goal.pose: inside obstacle 1"},
      {"palida-point-to-point --set 'goal.pose=[0, 0, 0.95, 0, 0, 0]'", "goal.pose: out of reach"},
      {"h4-pick-place --set 'start.pose=[0, 0, -2, 0, 0, 0]'", "start.pose: outside the workspace"},
      {"iwr-seam --set 'robot.seam.start=[10, -0.92, 0.1]'", "robot.seam: out of reach"},
      {"yue2002-frm3 --set 'goal.position=[5, 0]'", "goal.position: out of reach"},
  };
  for (const auto& [args, message] : cases) {
    for (const std::string verb : {"check ", "simulate -q --out sim "}) {
      const CommandRun r = run(verb + args);
      EXPECT_EQ(r.code, 2) << verb << args << ": " << r.err;
      EXPECT_NE(r.err.find(message), std::string::npos) << verb << args << ": " << r.err;
    }
  }
}

// The trapezoidal rule of a fast file is not the reference's: the check says it switches to BDF
// (Adams orders 3 and up would crawl on the undamped modes at its tight tolerances).
TEST_F(FlexplanCommand, GradientCheckOfAnAdamsFileSaysItUsesBdf) {
  const CommandRun r = run("check yue2002-frm3 --gradients --set simulation.method=adams" + kSmall);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("the robot kind's settings simulation.method=bdf"), std::string::npos) << r.out;
}

TEST_F(FlexplanCommand, GradientCheckTightensTheIntegratorForItsReferenceAndSaysSo) {
  // At the file's tolerances the finite-difference reference is integrator noise and the check
  // failed right gradients (exit 1); it tightens rtol/atol itself and says so (small model here).
  const CommandRun r = run("check yue2002-frm3 --gradients" + kSmall);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("# integrator tightened for an accurate finite-difference reference"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("simulation.max_order=5"), std::string::npos) << r.out;  // the kind's settings
  EXPECT_NE(r.out.find("# tolerance 0.001 for simulated gradients"), std::string::npos) << r.out;
}

TEST_F(FlexplanCommand, CheckGroupsGridConstraintsByQuantityAndIndex) {
  const CommandRun r = run("check yue2002-frm3");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string line = r.out.substr(r.out.find("constraints:"));
  EXPECT_TRUE(std::regex_search(line, std::regex(R"(tau1\.\.3 @ \d+ grid times)")))
      << line.substr(0, 400);
  EXPECT_LT(line.find('\n'), 400u) << line.substr(0, 400);
}

TEST_F(FlexplanCommand, ASetValueHoldingASecondDocumentIsRefused) {
  // YAML::Load keeps the first document: the check passed with name x and dropped the rest.
  const CommandRun r = run("check yue2002-frm3 --set 'name=x\n---\nfoo'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("expected one YAML document, got a second one"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(in --set name=x\n---\nfoo)"), std::string::npos) << r.err;
}

// simulate --to and --duration, and solve --optimizer and --seed, are applied as overrides of
// the document: their errors name the option as the user typed it, never a --set they did not
// type with the numbers reformatted.
TEST_F(FlexplanCommand, ErrorsAtKeysAnOptionWroteNameThatOptionAsTyped) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"simulate yue2002-frm3 --to 2.0,0.9 --duration 2",
       "--to: goal.q: expected 3 entries (one per joint), got 2 (in --to 2.0,0.9)"},
      {"simulate yue2002-frm3 --to 0.1,0.2,0.3 --duration 1e9", "(in --duration 1e9)"},
      {"solve yue2002-frm3 --quiet --optimizer nlopt:LD_NOPE", "(in --optimizer nlopt:LD_NOPE)"},
      {"solve yue2002-frm3 --quiet --optimizer nope", "--optimizer: optimizer.name: expected"},
      {"sweep yue2002-frm3 --optimizer nope --grid 'robot.links[0].elements=1,2'",
       "(in --optimizer nope)"},
  };
  for (const auto& [args, message] : cases) {
    const CommandRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(r.err.find("--set"), std::string::npos) << args << ": " << r.err;
  }
}

TEST_F(FlexplanCommand, ADirectoryIsNotAProblemFile) {
  fs::create_directories(dir_ / "folder");
  const CommandRun r = run("check folder");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
}

/// Runs with a file-size limit, inherited by the command, that acts as a full disk: small files
/// get through, a large trajectory.csv does not.
class FullDisk : public FlexplanCommand {
 protected:
  CommandRun runLimited(const std::string& args) const {
    rlimit saved{};
    if (::getrlimit(RLIMIT_FSIZE, &saved) != 0) return {};
    rlimit limited = saved;
    limited.rlim_cur = 48 * 1024;
    ::setrlimit(RLIMIT_FSIZE, &limited);
    const CommandRun r = run(args);
    ::setrlimit(RLIMIT_FSIZE, &saved);
    return r;
  }
};

TEST_F(FullDisk, SimulateKeepsTheSummaryAndSaysWhatIsMissing) {
  const CommandRun r =
      runLimited("simulate yue2002-frm3 -q --out sim --set simulation.output_dt=0.0005" + kSmall);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("trajectory.csv"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(readFile(dir_ / "sim" / "summary.json"));
  EXPECT_EQ(summary["status"], "simulated");
  EXPECT_FALSE(fs::exists(dir_ / "sim" / "trajectory.csv"));
}

TEST_F(FullDisk, SolveReportsItsResultAndKeepsSummaryAndHistory) {
  const CommandRun r = runLimited(
      "solve yue2002-frm3 --optimizer ga --quiet --out run --set simulation.output_dt=0.0005"
      " --set optimizer.options.population=4 --set optimizer.options.generations=1"
      " --set optimizer.options.threads=1" +
      kSmall);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("objective"), std::string::npos) << r.out;  // the result is on stdout anyway
  EXPECT_NE(r.err.find("run folder incomplete"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("trajectory.csv"), std::string::npos) << r.err;
  EXPECT_EQ(nlohmann::json::parse(readFile(dir_ / "run" / "summary.json"))["optimizer"], "ga");
  EXPECT_TRUE(fs::exists(dir_ / "run" / "history.csv"));
}

}  // namespace
