// The statistics of a comparison (compare_report.cpp) on hand-made reports: best known, success,
// medians and the Dolan–Moré performance profile.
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

TEST(CompareAnalysis, BestKnownSuccessAndMediansOfAHandMadeReport) {
  const CompareReport report = madeReport();
  EXPECT_EQ(bestKnownObjective(report), 1.0);
  EXPECT_TRUE(withinTolerance(1.0099, 1.0, 0.01));
  EXPECT_FALSE(withinTolerance(1.0101, 1.0, 0.01));
  EXPECT_TRUE(withinTolerance(-1.01, -1.0, 0.01));   // below the best is always within
  EXPECT_FALSE(withinTolerance(-0.98, -1.0, 0.01));  // relative to |f*|
  EXPECT_FALSE(withinTolerance(std::nan(""), 1.0, 0.01));
  EXPECT_TRUE(runSucceeded(report.runs[0], report));
  EXPECT_FALSE(runSucceeded(report.runs[2], report));  // 1.5
  EXPECT_FALSE(runSucceeded(report.runs[4], report));  // infeasible

  const auto s = summarizeComparison(report);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].optimizer, "a");
  EXPECT_EQ(s[0].runs, 3);
  EXPECT_EQ(s[0].feasible_runs, 2);
  EXPECT_EQ(s[0].successes, 1);
  EXPECT_DOUBLE_EQ(s[0].success_rate, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s[0].median_objective, 1.25);  // feasible runs only: 1.0 and 1.5
  EXPECT_EQ(s[0].best_objective, 1.0);
  EXPECT_EQ(s[0].worst_objective, 1.5);
  EXPECT_EQ(s[0].median_evaluations, 80);  // all runs: 60, 80, 100
  EXPECT_EQ(s[0].median_wall_s, 1.0);
  EXPECT_EQ(s[1].successes, 2);
  EXPECT_DOUBLE_EQ(s[1].success_rate, 2.0 / 3.0);
  EXPECT_EQ(s[1].median_objective, 1.009);
  EXPECT_EQ(s[1].worst_objective, 1.2);
  EXPECT_EQ(s[1].median_evaluations, 400);
}

TEST(CompareAnalysis, PerformanceProfileOfAHandMadeReport) {
  const CompareReport report = madeReport();
  EXPECT_EQ(evaluationsToTarget(report.runs[0], report), 40);  // 1.005 first within 1 %
  EXPECT_EQ(evaluationsToTarget(report.runs[1], report), 200);
  EXPECT_TRUE(std::isinf(evaluationsToTarget(report.runs[2], report)));

  const PerformanceProfile p = performanceProfile(report);
  ASSERT_EQ(p.instances, (std::vector<int>{0, 1, 2}));
  // Instance 0: a 40, ga 200 → ratios 1, 5. Instance 1: a never, ga 20 → inf, 1.
  // Instance 2: nobody reaches the target → inf for both.
  EXPECT_EQ(p.cost(0, 0), 40);
  EXPECT_EQ(p.ratio(0, 0), 1.0);
  EXPECT_EQ(p.ratio(1, 0), 5.0);
  EXPECT_TRUE(std::isinf(p.ratio(0, 1)));
  EXPECT_EQ(p.ratio(1, 1), 1.0);
  EXPECT_TRUE(std::isinf(p.ratio(0, 2)));
  EXPECT_TRUE(std::isinf(p.ratio(1, 2)));
  EXPECT_DOUBLE_EQ(p.fraction(0, 1.0), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.fraction(0, 1e9), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.fraction(1, 1.0), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.fraction(1, 4.9), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.fraction(1, 5.0), 2.0 / 3.0);

  CompareReport partial = report;
  partial.runs.pop_back();  // ga's run 2 missing: instance 2 is left out
  EXPECT_EQ(performanceProfile(partial).instances, (std::vector<int>{0, 1}));
}

}  // namespace
}  // namespace flexplan
