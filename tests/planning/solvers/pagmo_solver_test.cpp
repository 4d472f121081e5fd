#include "planning/solvers/pagmo_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "planning/solvers/solver_registry.hpp"
#include "support/test_problems.hpp"

namespace flexplan {
namespace {

// min (x0 - 2)² + (x1 - 1)²  s.t.  x0² - x1 <= 0,  x0 + x1 <= 2  on [-3, 3]²; optimum (1, 1), f
// = 1. Fails (ok = false) for x0 < -2.5 and throws from the throw_at-th call on, when set.
class Bracken : public NlpProblem {
 public:
  int throw_at = -1;
  mutable int calls = 0;
  std::string name() const override { return "bracken"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 2; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-3, -3); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(3, 3); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(0, 0); }
  void evaluate(const Eigen::VectorXd& x, bool, NlpEvaluation& out) const override {
    if (++calls == throw_at) throw std::domain_error("bracken exploded");
    if (x[0] < -2.5) {
      out.ok = false;
      out.error = "x0 too small";
      return;
    }
    out.objective = std::pow(x[0] - 2, 2) + std::pow(x[1] - 1, 2);
    out.constraints = Eigen::Vector2d(x[0] * x[0] - x[1], x[0] + x[1] - 2);
  }
};

SolverSpec pagmoSpec(const std::string& algorithm, OptionMap options, unsigned long seed = 3) {
  SolverSpec spec;
  spec.name = "pagmo:" + algorithm;
  spec.options = std::move(options);
  spec.seed = seed;
  return spec;
}

class Pagmo : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!pagmoAvailable())
      GTEST_SKIP() << "flexplan was built without pagmo2 (libpagmo-dev not found)";
  }
};

TEST_F(Pagmo, EveryAlgorithmIsRegisteredAndSolvesTheInequalityProblem) {
  for (const std::string& alg : pagmoAlgorithmNames()) {
    SCOPED_TRACE(alg);
    const SolverSpec spec = pagmoSpec(alg, {{"population", 30L}, {"generations", 150L}});
    EXPECT_NO_THROW(validateSolverSpec(spec));
    EXPECT_TRUE(solverAbilities(spec.name).stochastic);
    Bracken problem;
    const SolveResult r = solve(problem, spec);
    ASSERT_EQ(r.status, SolveStatus::Feasible) << r.message;
    EXPECT_LE(r.max_violation, spec.max_violation);
    EXPECT_NEAR(r.objective, 1.0, 0.15);  // the optimum is at a constraint corner
    EXPECT_EQ(r.evaluations, problem.calls);
    ASSERT_EQ(r.history.size(), 151u);
    EXPECT_EQ(r.history.back().evaluations, r.evaluations);
    EXPECT_EQ(r.history.back().objective, r.objective);
  }
}

TEST_F(Pagmo, ConstraintTechniquesAreSelectableAndFindHs71sEqualityFeasibleRegion) {
  for (const char* technique : {"self_adaptive", "death_penalty", "kuri"}) {
    SCOPED_TRACE(technique);
    testing::Hs71 problem;
    SolverSpec spec = pagmoSpec(
        "de",
        {{"population", 30L}, {"generations", 300L}, {"constraints", std::string(technique)}});
    spec.max_violation = 0.05;  // a derivative-free search meets Σx² = 40 only loosely
    const SolveResult r = solve(problem, spec);
    EXPECT_EQ(r.status, SolveStatus::Feasible) << r.message;
    // Only the self-adaptive penalty gets close here; the death penalties merely reach feasibility.
    if (std::string(technique) == "self_adaptive") {
      EXPECT_LT(r.objective, 17.014 * 1.2);
    }
  }
  testing::Hs71 problem;
  SolverSpec spec = pagmoSpec("gaco", {{"population", 40L}, {"generations", 300L}});
  spec.max_violation = 0.05;
  const SolveResult r = solve(problem, spec);
  EXPECT_EQ(r.status, SolveStatus::Feasible) << r.message;
  EXPECT_LT(r.objective, 17.014 * 1.2);
}

TEST_F(Pagmo, SameSeedSameRunOtherSeedDiffers) {
  Bracken problem;
  const SolveResult a =
      solve(problem, pagmoSpec("sga", {{"population", 10L}, {"generations", 20L}}, 5));
  const SolveResult b =
      solve(problem, pagmoSpec("sga", {{"population", 10L}, {"generations", 20L}}, 5));
  const SolveResult c =
      solve(problem, pagmoSpec("sga", {{"population", 10L}, {"generations", 20L}}, 6));
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_NE(a.x, c.x);
}

TEST_F(Pagmo, AlgorithmParametersGoByPagmoNamesAndBadOnesAreClearErrors) {
  EXPECT_NO_THROW(validateSolverSpec(pagmoSpec("de", {{"F", 0.5}, {"CR", 0.3}, {"variant", 7L}})));
  EXPECT_NO_THROW(validateSolverSpec(pagmoSpec("sga", {{"crossover", std::string("sbx")}, {"m", 0.1}})));
  auto message = [](const SolverSpec& spec) {
    try {
      validateSolverSpec(spec);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(pagmoSpec("de", {{"cr", 0.5}})).find("unknown option 'cr'"), std::string::npos);
  EXPECT_NE(
      message(pagmoSpec("de", {{"F", std::string("big")}})).find("expected a number, got \"big\""),
      std::string::npos);
  EXPECT_NE(message(pagmoSpec("pso", {{"constraints", std::string("hope")}}))
                .find("self_adaptive | death_penalty"),
            std::string::npos);
  EXPECT_FALSE(message(pagmoSpec("sga", {{"cr", 1.5}})).empty());  // pagmo's own range check
  EXPECT_THROW(solverAbilities("pagmo:nope"), std::invalid_argument);
  // pagmo's NLopt wrapper is not in Debian's pagmo: refused, pointing to nlopt:<ALGORITHM>.
  const std::string nlopt = message(pagmoSpec("nlopt_slsqp", {}));
  EXPECT_NE(nlopt.find("built without NLopt"), std::string::npos) << nlopt;
  EXPECT_NE(nlopt.find("nlopt:LD_SLSQP"), std::string::npos) << nlopt;
  EXPECT_EQ(solve(Bracken(), pagmoSpec("nlopt_cobyla", {})).status, SolveStatus::InvalidProblem);
  // At solve time a bad option is a status, never an exception.
  Bracken problem;
  EXPECT_EQ(solve(problem, pagmoSpec("de", {{"population", 3L}})).status,
            SolveStatus::InvalidProblem);
}

TEST_F(Pagmo, ProgressStopsAndLiftedLimitsLetABudgetDecide) {
  Bracken problem;
  SolverSpec spec = pagmoSpec("pso", {{"population", 8L}});
  liftSolverLimits(spec);
  const SolveResult r =
      solve(problem, spec, [](const HistoryEntry& h) { return h.evaluations < 40; });
  EXPECT_EQ(r.iterations, 4);
  EXPECT_EQ(r.evaluations, 40);
  EXPECT_NE(r.message.find("progress"), std::string::npos);
}

TEST_F(Pagmo, FailedEvaluationsRankLastAndExceptionsPropagate) {
  Bracken problem;
  const SolveResult r =
      solve(problem, pagmoSpec("sade", {{"population", 20L}, {"generations", 30L}}));
  EXPECT_EQ(r.status, SolveStatus::Feasible);
  EXPECT_GE(r.x[0], -2.5);
  Bracken throwing;
  throwing.throw_at = 25;
  EXPECT_THROW(solve(throwing, pagmoSpec("sga", {{"population", 10L}})), std::domain_error);
}

TEST_F(Pagmo, InfiniteBoundsAreAnInvalidProblem) {
  class Unbounded : public Bracken {
    Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(3, kInfinity); }
  } problem;
  const SolveResult r = solve(problem, pagmoSpec("cmaes", {}));
  EXPECT_EQ(r.status, SolveStatus::InvalidProblem);
  EXPECT_NE(r.message.find("finite bounds"), std::string::npos);
}

}  // namespace
}  // namespace flexplan
