// The NLP contract's defaults (constraint bounds, names), maxViolation and the solve statuses.
#include "planning/nlp/nlp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "support/test_problems.hpp"

namespace flexplan {
namespace {

using testing::Simple;

TEST(NlpProblem, DefaultsAreUpperBoundedConstraintsAndNumberedNames) {
  const Simple p;
  EXPECT_EQ(p.constraintLower().size(), 1);
  EXPECT_EQ(p.constraintLower()[0], -kInfinity);
  EXPECT_EQ(p.constraintUpper()[0], 0.0);
  EXPECT_EQ(p.variableNames(), (std::vector<std::string>{"x0", "x1"}));
  EXPECT_EQ(p.constraintNames(), (std::vector<std::string>{"g0"}));
}

TEST(MaxViolation, TakesTheWorstOfBoundsAndConstraints) {
  const Simple p;
  NlpEvaluation e;
  e.constraints = Eigen::VectorXd::Constant(1, 0.25);
  EXPECT_DOUBLE_EQ(maxViolation(p, Eigen::Vector2d(0, 0), e), 0.25);
  EXPECT_DOUBLE_EQ(maxViolation(p, Eigen::Vector2d(-6, 0), e), 1.0);   // x0 below -5 by 1
  e.constraints[0] = -3.0;
  EXPECT_DOUBLE_EQ(maxViolation(p, Eigen::Vector2d(0, 5.5), e), 0.5);
  EXPECT_DOUBLE_EQ(maxViolation(p, Eigen::Vector2d(0, 0), e), 0.0);
}

TEST(MaxViolation, IsInfiniteForFailedNanOrMissizedEvaluations) {
  const Simple p;
  NlpEvaluation e;
  e.constraints = Eigen::VectorXd::Zero(1);
  e.ok = false;
  EXPECT_EQ(maxViolation(p, Eigen::Vector2d(0, 0), e), kInfinity);
  e.ok = true;
  e.constraints[0] = std::nan("");
  EXPECT_EQ(maxViolation(p, Eigen::Vector2d(0, 0), e), kInfinity);
  e.constraints = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(maxViolation(p, Eigen::Vector2d(0, 0), e), kInfinity);
}

TEST(SolveStatus, NamesAndSuccess) {
  EXPECT_STREQ(toString(SolveStatus::Solved), "Solved");
  EXPECT_STREQ(toString(SolveStatus::Feasible), "Feasible");
  EXPECT_STREQ(toString(SolveStatus::MaxIterations), "MaxIterations");
  EXPECT_STREQ(toString(SolveStatus::Infeasible), "Infeasible");
  EXPECT_STREQ(toString(SolveStatus::EvaluationFailed), "EvaluationFailed");
  EXPECT_STREQ(toString(SolveStatus::InvalidProblem), "InvalidProblem");
  EXPECT_STREQ(toString(SolveStatus::SolverError), "SolverError");
  EXPECT_TRUE(isSuccess(SolveStatus::Solved));
  EXPECT_TRUE(isSuccess(SolveStatus::Feasible));
  EXPECT_FALSE(isSuccess(SolveStatus::MaxIterations));
  EXPECT_FALSE(isSuccess(SolveStatus::SolverError));
}

}  // namespace
}  // namespace flexplan
