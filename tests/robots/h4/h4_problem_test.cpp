// The H4 pick-and-place problem: variables, constraints, the record and the drawing.
#include "planning/robots/h4/h4_problem.hpp"

#include <gtest/gtest.h>

#include <string>

#include "planning/io/problem_file.hpp"

namespace flexplan {
namespace {

const std::string kPickPlace = std::string(FLEXPLAN_TEST_PROBLEMS) + "/h4-pick-place.yaml";

TEST(H4Problem, StartPointIsTheStraightMoveWithinTheTorqueLimits) {
  const H4Problem problem(loadProblemFile(kPickPlace), Formulation{});
  ASSERT_EQ(problem.numVariables(), 10);  // 4 via coordinates, 4 rates, 2 durations
  NlpEvaluation eval;
  problem.evaluate(problem.startPoint(), false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_NEAR(eval.objective, 0.2, 1e-12);
  EXPECT_EQ(eval.constraints.size(), 8);
  EXPECT_LE(maxViolation(problem, problem.startPoint(), eval), 0.0);
  // The motion ends at the goal pose, at rest.
  const H4Motion m = problem.sample(problem.startPoint());
  const auto K = static_cast<Eigen::Index>(m.times.size()) - 1;
  EXPECT_LT((m.X.col(K) - H4Vector(0.1, -0.1, -0.4, 0.2)).norm(), 1e-12);
  EXPECT_LT(m.qd.col(K).norm(), 1e-9);
}

TEST(H4Problem, ShorterMovesNeedMoreTorque) {
  const H4Problem problem(loadProblemFile(kPickPlace), Formulation{});
  Eigen::VectorXd x = problem.startPoint();
  NlpEvaluation slow, fast;
  problem.evaluate(x, false, slow);
  x.tail(2) *= 0.5;
  x.segment(4, 4) *= 2.0;  // the same path at twice the speed
  problem.evaluate(x, false, fast);
  ASSERT_TRUE(slow.ok && fast.ok);
  EXPECT_GT(fast.constraints.head(4).maxCoeff(), 2.5 * slow.constraints.head(4).maxCoeff());
}

TEST(H4Problem, LeavingTheWorkspaceIsAViolationNotACrash) {
  const H4Problem problem(loadProblemFile(kPickPlace), Formulation{});
  Eigen::VectorXd x = problem.startPoint();
  x[2] = -0.8;  // via z far below the reach
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_LT(eval.constraints[7], 0.0);  // workspace_margin
}

TEST(H4Problem, RecordHasTheColumnsAndA3dDrawing) {
  const H4Problem problem(loadProblemFile(kPickPlace), Formulation{});
  const RunRecord rec = problem.record(problem.startPoint());
  EXPECT_EQ(rec.columns, h4RecordColumns());
  EXPECT_EQ(rec.table.cols(), static_cast<Eigen::Index>(rec.columns.size()));
  EXPECT_FALSE(rec.planar);
  ASSERT_EQ(rec.frames.size(), 5u);
  EXPECT_EQ(rec.frames.front().polylines.size(), 7u);  // base, 4 arms, nacelle, one lateral bar
  // Every forearm keeps its length in the drawing.
  for (std::size_t i = 1; i <= 4; ++i) {
    const Eigen::Matrix3Xd& arm = rec.frames[2].polylines[i];
    EXPECT_NEAR((arm.col(2) - arm.col(1)).norm(), 0.35, 1e-12);
  }
}

}  // namespace
}  // namespace flexplan
