// A run as JSON (compare_json.cpp), the form ranks send their runs to rank 0 in.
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

TEST(CompareRunJson, RoundTripsEveryFieldExactly) {
  CompareRun run;
  run.optimizer = "nlopt:LN_COBYLA";
  run.run = 3;
  run.seed = 18446744073709551615ul;
  run.stochastic = true;
  run.perturbed_start = true;
  run.variable_names = {"a", "b, \"quoted\""};
  run.start = Eigen::Vector2d(0.1, -1.0 / 3.0);
  run.result.status = SolveStatus::Infeasible;
  run.result.message = "line 1\nline 2";
  run.result.optimizer = "nlopt:LN_COBYLA";
  run.result.x = Eigen::Vector2d(std::nextafter(1.0, 2.0), 5e-324);
  run.result.objective = kInfinity;
  run.result.max_violation = std::nan("");
  run.result.iterations = 7;
  run.result.evaluations = 123456789012;
  run.result.gradient_evaluations = 4;
  run.result.wall_time_s = 0.25;
  run.result.history = {{0, -kInfinity, 1e300, 1, 0.5}, {1, 2.0 / 3.0, 0.0, 9, 0.75}};
  run.trace = {{5, 0.125, 3.0}, {9, 0.3, 1.0 / 7.0}};
  run.evaluations = 9;
  run.elapsed_s = 0.7;
  run.metrics = {{"peak", std::nan("")}, {"energy", 1e-17}};
  run.rank = 2;
  const CompareRun back = compareRunFromJson(compareRunJson(run));
  EXPECT_EQ(compareRunJson(back), compareRunJson(run));
  EXPECT_EQ(back.seed, run.seed);
  EXPECT_EQ(back.variable_names, run.variable_names);
  EXPECT_EQ(back.result.x, run.result.x);
  EXPECT_EQ(back.result.objective, kInfinity);
  EXPECT_TRUE(std::isnan(back.result.max_violation));
  EXPECT_EQ(back.result.status, SolveStatus::Infeasible);
  EXPECT_EQ(back.result.history[0].objective, -kInfinity);
  EXPECT_EQ(back.result.history[1].objective, 2.0 / 3.0);
  EXPECT_EQ(back.trace[1].objective, 1.0 / 7.0);
  EXPECT_EQ(back.metrics[1].second, 1e-17);
  EXPECT_EQ(back.result.evaluations, 123456789012);
  EXPECT_EQ(back.rank, 2);
  EXPECT_THROW(compareRunFromJson("{\"optimizer\": 1}"), std::invalid_argument);
  EXPECT_THROW(compareRunFromJson("not json"), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
