#include "planning/nlp/solver_spec.hpp"
#include "planning/solvers/solver_registry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

// min (x0 - 1)^2 + (x1 - 2)^2  s.t.  x0 + x1 <= 2 (default bounds: g <= 0 form), box [-5, 5]^2.
// Optimum (0.5, 1.5), f = 0.5.
class Simple : public NlpProblem {
 public:
  std::string name() const override { return "simple"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 1; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-5, -5); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(5, 5); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(0, 0); }
  bool providesGradients() const override { return true; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    out.objective = std::pow(x[0] - 1, 2) + std::pow(x[1] - 2, 2);
    out.constraints = Eigen::VectorXd::Constant(1, x[0] + x[1] - 2);
    if (!want_gradients) return;
    out.has_gradients = true;
    out.gradient = Eigen::Vector2d(2 * (x[0] - 1), 2 * (x[1] - 2));
    out.jacobian = Eigen::MatrixXd::Ones(1, 2);
  }
};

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

std::string validationError(const SolverSpec& spec) {
  try {
    validateSolverSpec(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(SolverSpec, ValidateAcceptsGoodSpecs) {
  EXPECT_EQ(validationError({"ipopt", {{"max_iter", 10L}, {"tol", 1e-7}}}), "");
  EXPECT_EQ(validationError({"nlopt:LD_SLSQP", {{"maxeval", 100L}}}), "");
  EXPECT_EQ(validationError({"nlopt:AUGLAG:LD_LBFGS", {}}), "");
  EXPECT_EQ(validationError({"ga", {{"population", 10L}, {"crossover", std::string("single_point")}}}), "");
}

TEST(SolverSpec, ValidateNamesWhatIsWrong) {
  EXPECT_NE(validationError({"simplex", {}}).find("ipopt"), std::string::npos);
  EXPECT_NE(validationError({"nlopt:LD_NOPE", {}}).find("LD_NOPE"), std::string::npos);
  EXPECT_NE(validationError({"ipopt", {{"no_such_option", 1L}}}).find("no_such_option"), std::string::npos);
  EXPECT_NE(validationError({"nlopt:LN_COBYLA", {{"maxevals", 1L}}}).find("maxevals"), std::string::npos);
  EXPECT_NE(validationError({"ga", {{"population", 1L}}}).find("population"), std::string::npos);
  SolverSpec negative{"ipopt", {}};
  negative.max_violation = -1.0;
  EXPECT_NE(validationError(negative).find("max_violation"), std::string::npos);
}

TEST(Solve, UnknownNameThrowsListingValidNames) {
  const Simple p;
  try {
    solve(p, {"simplex", {}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("simplex"), std::string::npos);
    EXPECT_NE(what.find("ipopt"), std::string::npos);
    EXPECT_NE(what.find("ga"), std::string::npos);
    EXPECT_NE(what.find("LD_SLSQP"), std::string::npos);
  }
  EXPECT_THROW(solve(p, {"nlopt:XX_NONE", {}}), std::invalid_argument);
}

TEST(Solve, DispatchesToEveryBackEnd) {
  const Simple p;
  for (const char* name : {"ipopt", "nlopt:LD_SLSQP", "nlopt:LN_COBYLA", "ga"}) {
    SolverSpec spec{name, {}};
    if (spec.name == "ga") spec.options = {{"generations", 60L}, {"threads", 1L}};
    const SolveResult r = solve(p, spec);
    EXPECT_EQ(r.optimizer, name);
    EXPECT_TRUE(isSuccess(r.status)) << name << ": " << r.message;
    EXPECT_NEAR(r.objective, 0.5, spec.name == "ga" ? 0.05 : 1e-5) << name;
    EXPECT_GT(r.evaluations, 0) << name;
  }
}

}  // namespace
}  // namespace flexplan
