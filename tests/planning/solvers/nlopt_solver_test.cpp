#include "planning/solvers/nlopt_solver.hpp"

#include <gtest/gtest.h>

#include "support/test_problems.hpp"
#include "planning/solvers/solver_registry.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

namespace flexplan {
namespace {

using testing::Hs71;
using testing::kHs71Optimum;

// Bracken & McCormick: min (x0 - 2)² + (x1 - 1)²  s.t.  x0² - x1 <= 0,  x0 + x1 <= 2 (the default
// g <= 0 form), box [-3, 3]². Both constraints active at the optimum (1, 1), f = 1.
class Bracken : public NlpProblem {
 public:
  bool gradients = true;
  std::string name() const override { return "bracken"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 2; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-3, -3); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(3, 3); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(0, 0); }
  bool providesGradients() const override { return gradients; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    out.objective = std::pow(x[0] - 2, 2) + std::pow(x[1] - 1, 2);
    out.constraints = Eigen::Vector2d(x[0] * x[0] - x[1], x[0] + x[1] - 2);
    if (!want_gradients || !gradients) return;
    out.has_gradients = true;
    out.gradient = Eigen::Vector2d(2 * (x[0] - 2), 2 * (x[1] - 1));
    out.jacobian.resize(2, 2);
    out.jacobian << 2 * x[0], -1, 1, 1;
  }
};

SolverSpec nlopt(const std::string& algorithm, OptionMap options = {}) {
  SolverSpec spec;
  spec.name = "nlopt:" + algorithm;
  spec.options = std::move(options);
  return spec;
}

TEST(Nlopt, SlsqpSolvesHs71) {
  const Hs71 p;
  const SolveResult r = solveWithNlopt(p, nlopt("LD_SLSQP"));
  ASSERT_EQ(r.status, SolveStatus::Solved) << r.message;
  EXPECT_NEAR(r.objective, kHs71Optimum, 1e-5);
  EXPECT_LE(r.max_violation, 1e-6);
  EXPECT_EQ(r.optimizer, "nlopt:LD_SLSQP");
  EXPECT_EQ(long(r.history.size()), r.evaluations);  // one entry per evaluation
  EXPECT_GT(r.gradient_evaluations, 0);
}

TEST(Nlopt, SlsqpWithFiniteDifferences) {
  Hs71 p;
  p.gradients = false;
  const SolveResult r = solveWithNlopt(p, nlopt("LD_SLSQP"));
  ASSERT_EQ(r.status, SolveStatus::Solved) << r.message;
  EXPECT_NEAR(r.objective, kHs71Optimum, 1e-5);
  EXPECT_GT(r.evaluations, 9 * r.gradient_evaluations - 1);
}

TEST(Nlopt, CobylaSolvesHs71IncludingItsEquality) {
  const Hs71 p;
  const SolveResult r = solveWithNlopt(p, nlopt("LN_COBYLA", {{"maxeval", 5000L}}));
  ASSERT_EQ(r.status, SolveStatus::Solved) << r.message;
  EXPECT_NEAR(r.objective, kHs71Optimum, 1e-3);
  EXPECT_EQ(r.gradient_evaluations, 0);
}

TEST(Nlopt, MmaAndCcsaqSolveAnInequalityProblem) {
  const Bracken p;
  for (const char* algorithm : {"LD_MMA", "LD_CCSAQ"}) {
    const SolveResult r = solveWithNlopt(p, nlopt(algorithm));
    EXPECT_TRUE(isSuccess(r.status)) << algorithm << ": " << r.message;
    EXPECT_NEAR(r.objective, 1.0, 1e-4) << algorithm;
  }
}

TEST(Nlopt, IsresFindsHs71Roughly) {
  const Hs71 p;
  SolverSpec spec = nlopt("GN_ISRES", {{"maxeval", 30000L}, {"population", 60L}});
  spec.max_violation = 1e-3;
  const SolveResult r = solveWithNlopt(p, spec);
  ASSERT_TRUE(isSuccess(r.status)) << r.message;
  EXPECT_LE(r.max_violation, 1e-3);
  EXPECT_NEAR(r.objective, kHs71Optimum, 0.02 * kHs71Optimum);
  const SolveResult again = solveWithNlopt(p, spec);
  EXPECT_EQ(again.x, r.x);  // seeded
}

TEST(Nlopt, AuglagWithALocalOptimizerSolvesHs71) {
  const Hs71 p;
  const SolveResult r = solveWithNlopt(p, nlopt("AUGLAG:LD_LBFGS", {{"maxeval", 20000L}}));
  ASSERT_TRUE(isSuccess(r.status)) << r.message;
  EXPECT_NEAR(r.objective, kHs71Optimum, 1e-3);
}

TEST(Nlopt, BoundConstrainedAlgorithmsWorkWithoutConstraints) {
  struct Rosenbrock : NlpProblem {
    std::string name() const override { return "rosenbrock"; }
    int numVariables() const override { return 2; }
    int numConstraints() const override { return 0; }
    Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-2, -2); }
    Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(2, 2); }
    Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(-1.2, 1); }
    void evaluate(const Eigen::VectorXd& x, bool, NlpEvaluation& out) const override {
      out.objective = std::pow(1 - x[0], 2) + 100 * std::pow(x[1] - x[0] * x[0], 2);
      out.constraints.resize(0);
    }
  } p;
  for (const char* algorithm : {"LN_BOBYQA", "LD_LBFGS"}) {
    const SolveResult r = solveWithNlopt(p, nlopt(algorithm, {{"maxeval", 4000L}}));
    EXPECT_TRUE(isSuccess(r.status)) << algorithm << ": " << r.message;
    EXPECT_NEAR(r.objective, 0.0, 1e-6) << algorithm;
  }
}

TEST(Nlopt, AlgorithmWithoutConstraintSupportIsInvalidProblem) {
  const Hs71 p;
  const SolveResult r = solveWithNlopt(p, nlopt("LN_BOBYQA"));
  EXPECT_EQ(r.status, SolveStatus::InvalidProblem);
  EXPECT_NE(r.message.find("LN_BOBYQA"), std::string::npos);
  EXPECT_NE(r.message.find("AUGLAG"), std::string::npos);
  const SolveResult mma = solveWithNlopt(p, nlopt("LD_MMA"));  // inequalities only; HS71 has an equality
  EXPECT_EQ(mma.status, SolveStatus::InvalidProblem);
  EXPECT_NE(mma.message.find("equality"), std::string::npos);
  const SolveResult no_local = solveWithNlopt(p, nlopt("AUGLAG"));
  EXPECT_EQ(no_local.status, SolveStatus::InvalidProblem);
  EXPECT_NE(no_local.message.find("local"), std::string::npos);
}

TEST(Nlopt, GlobalAlgorithmNeedsFiniteBounds) {
  struct Open : Bracken {
    Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(3, kInfinity); }
  } p;
  const SolveResult r = solveWithNlopt(p, nlopt("GN_ISRES"));
  EXPECT_EQ(r.status, SolveStatus::InvalidProblem);
  EXPECT_NE(r.message.find("finite bounds"), std::string::npos);
  EXPECT_TRUE(isSuccess(solveWithNlopt(p, nlopt("LD_SLSQP")).status));  // local ones don't care
}

TEST(Nlopt, NamesAndOptionsAreChecked) {
  const Bracken p;
  EXPECT_THROW(solveWithNlopt(p, nlopt("LD_NOTHING")), std::invalid_argument);
  EXPECT_THROW(solveWithNlopt(p, nlopt("AUGLAG:LD_NOTHING")), std::invalid_argument);
  const SolveResult unknown = solveWithNlopt(p, nlopt("LD_SLSQP", {{"max_eval", 10L}}));
  EXPECT_EQ(unknown.status, SolveStatus::InvalidProblem);
  EXPECT_NE(unknown.message.find("max_eval"), std::string::npos);
  const SolveResult wrong_type = solveWithNlopt(p, nlopt("LD_SLSQP", {{"maxeval", std::string("lots")}}));
  EXPECT_EQ(wrong_type.status, SolveStatus::InvalidProblem);
  EXPECT_NE(wrong_type.message.find("maxeval"), std::string::npos);
  EXPECT_NO_THROW(validateNloptSpec(nlopt("LD_MMA", {{"inner_maxeval", 5L}, {"xtol_rel", 1e-4}})));
  EXPECT_TRUE(isSuccess(solveWithNlopt(p, nlopt("LD_MMA", {{"inner_maxeval", 20L}})).status));
  const std::vector<std::string> names = nloptAlgorithmNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "LN_COBYLA"), names.end());
}

TEST(Nlopt, EvaluationBudgetGivesFeasibleOrMaxIterations) {
  const Hs71 p;
  const SolveResult r = solveWithNlopt(p, nlopt("LN_COBYLA", {{"maxeval", 15L}}));
  EXPECT_TRUE(r.status == SolveStatus::Feasible || r.status == SolveStatus::MaxIterations) << r.message;
  EXPECT_EQ(r.status == SolveStatus::Feasible, r.max_violation <= 1e-6);
  EXPECT_NE(r.message.find("MAXEVAL"), std::string::npos);
  EXPECT_LE(r.evaluations, 16);
}

TEST(Nlopt, ProgressCallbackCanStop) {
  const Hs71 p;
  int calls = 0;
  const SolveResult r = solveWithNlopt(p, nlopt("LD_SLSQP"), [&](const HistoryEntry&) { return ++calls < 3; });
  EXPECT_EQ(calls, 3);
  EXPECT_TRUE(r.status == SolveStatus::Feasible || r.status == SolveStatus::MaxIterations) << r.message;
  EXPECT_NE(r.message.find("progress"), std::string::npos);
}

TEST(Nlopt, FailedEvaluationsDoNotCrash) {
  Hs71 p;
  p.fail_above = 2.5;
  for (const char* algorithm : {"LD_SLSQP", "LN_COBYLA", "GN_ISRES"}) {
    const SolveResult r = solveWithNlopt(p, nlopt(algorithm, {{"maxeval", 3000L}}));
    EXPECT_FALSE(r.message.empty()) << algorithm;
    if (isSuccess(r.status)) {
      EXPECT_LE(r.x[0], 2.5) << algorithm;
    }
  }
  Hs71 everywhere;
  everywhere.fail_above = 0.0;
  for (const char* algorithm : {"LD_SLSQP", "LN_COBYLA", "GN_ISRES"}) {
    const SolveResult r = solveWithNlopt(everywhere, nlopt(algorithm, {{"maxeval", 200L}}));
    EXPECT_EQ(r.status, SolveStatus::EvaluationFailed) << algorithm << ": " << r.message;
    EXPECT_NE(r.message.find("the first: x0 too large"), std::string::npos) << algorithm << ": " << r.message;
    EXPECT_TRUE(r.x.allFinite()) << algorithm;  // SLSQP turns +inf values into NaN steps
  }
}

TEST(Nlopt, ExceptionFromEvaluatePropagatesAfterNloptReturns) {
  for (const char* algorithm : {"LD_SLSQP", "LN_COBYLA", "AUGLAG:LD_LBFGS"}) {
    Hs71 p;
    p.throw_at = 6;
    EXPECT_THROW(solveWithNlopt(p, nlopt(algorithm)), std::domain_error) << algorithm;
  }
  Hs71 in_fd;
  in_fd.gradients = false;
  in_fd.throw_at = 4;
  EXPECT_THROW(solveWithNlopt(in_fd, nlopt("LD_SLSQP")), std::domain_error);
}

}  // namespace
}  // namespace flexplan
