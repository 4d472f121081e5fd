// The files a comparison writes (compare_plot.cpp and the tables): CSV, Markdown, history and plots.
#include "planning/studies/compare.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planning/io/problem_file.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "support/compare_fixtures.hpp"

namespace flexplan {
namespace {

using namespace compare_fixtures;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(CompareOutputs, WritesTablesHistoryAndPlots) {
  const fs::path dir =
      fs::temp_directory_path() / ("flexplan_compare_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CompareReport report = madeReport();
  const PlotReport plots = writeCompareOutputs(dir, report);

  const auto csv = lines(readFile(dir / "compare.csv"));
  ASSERT_EQ(csv.size(), 7u);  // header + 6 runs
  EXPECT_EQ(csv[0],
            "optimizer,run,seed,kind,start,status,success,feasible,objective,violation,kkt_residual,evaluations,"
            "gradient_evaluations,iterations,wall_s,evaluations_to_target,message");
  EXPECT_EQ(csv[1].rfind("a,0,1,local,problem,Solved,true,true,1,0,,100,0,3,1,40,", 0), 0u)
      << csv[1];
  EXPECT_EQ(csv[3].rfind("a,1,2,local,perturbed,Solved,false,true,1.5,", 0), 0u) << csv[3];
  EXPECT_THAT(csv[5], HasSubstr(",Infeasible,false,false,0.5,0.1,"));
  EXPECT_THAT(csv[5], HasSubstr(",inf,\"made, by hand\""));

  const auto history = lines(readFile(dir / "compare_history.csv"));
  ASSERT_EQ(history.size(), 1u + 8u + 6u);  // header, 8 trace points, one end row per run
  EXPECT_EQ(history[0], "optimizer,run,event,evaluations,elapsed_s,best_objective");
  EXPECT_EQ(history[1], "a,0,improvement,10,0.1,3");
  EXPECT_EQ(history[4], "a,0,end,100,1,1");
  EXPECT_THAT(readFile(dir / "compare_history.csv"), HasSubstr("a,2,end,80,2,nan"));

  const std::string md = readFile(dir / "compare.md");
  EXPECT_THAT(md, HasSubstr("# flexplan compare: made"));
  EXPECT_THAT(md, HasSubstr("budget: none"));
  EXPECT_THAT(md, HasSubstr("3 run(s) each"));
  EXPECT_THAT(md, HasSubstr("best known objective 1 (a run 0)"));
  EXPECT_THAT(md, HasSubstr("| a | 3 | 2 | 33 % | 1.25 | 1 | 1.5 | 80 | 1 |"));
  EXPECT_THAT(md, HasSubstr("| ga | 3 | 3 | 67 % | 1.009 | 1.008 | 1.2 | 400 | 4 |"));
  EXPECT_THAT(md,
              HasSubstr("| 2 | 3 | perturbed | Infeasible | 0.5 | 0.1 | 80 | ∞ | 3 | 2 | no |"));

  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_TRUE(plots.warnings.empty()) << plots.warnings.front();
    for (const char* png : {"compare_convergence_evaluations.png", "compare_convergence_time.png",
                            "compare_profile.png"})
      EXPECT_TRUE(fs::exists(dir / png)) << png;
  }
  for (const auto& entry : fs::directory_iterator(dir)) EXPECT_NE(entry.path().extension(), ".tmp");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace flexplan
