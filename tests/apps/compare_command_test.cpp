// flexplan compare (apps/compare_command.cpp), run as a subprocess: tables and plots for two
// optimizers, and bad budgets or optimizers are bad input.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;
using namespace flexplan::test;
namespace fs = std::filesystem;

TEST_F(FlexplanCommand, CompareWritesTablesAndPlotsForTwoOptimizers) {
  const CommandRun r = run("compare diffdrive-parking --optimizers ipopt,ga --runs 2 --budget evaluations=40"
                           " --option ga:population=10 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("## Summary"), std::string::npos) << r.out;
  const fs::path folder = dir_ / "results" / "diffdrive-parking" / "compare";
  std::istringstream csv(readFile(folder / "compare.csv"));
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("optimizer,run,seed,kind,start,status,success,feasible,objective,violation,kkt_residual,evaluations,", 0), 0u)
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

