#include "planning/solvers/hybrid_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "planning/solvers/solver_registry.hpp"
#include "support/test_problems.hpp"

namespace flexplan {
namespace {

// Rastrigin-like multimodal 2-D problem with one inequality: min Σ x_i² + 3 Σ (1 - cos 2π x_i)
// s.t. x0 + x1 >= 1 on [-4, 4]². Local minima near the integer points; the constrained optimum
// is (1, 0) or (0, 1) with f = 1 (the midpoint (0.5, 0.5) has f = 12.5).
class Bumpy : public NlpProblem {
 public:
  std::string name() const override { return "bumpy"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 1; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-4, -4); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(4, 4); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(3.2, 3.1); }
  Eigen::VectorXd constraintLower() const override { return Eigen::VectorXd::Constant(1, 1.0); }
  Eigen::VectorXd constraintUpper() const override {
    return Eigen::VectorXd::Constant(1, kInfinity);
  }
  void evaluate(const Eigen::VectorXd& x, bool, NlpEvaluation& out) const override {
    out.objective = x.squaredNorm();
    for (int i = 0; i < 2; ++i) out.objective += 3 * (1 - std::cos(2 * std::numbers::pi * x[i]));
    out.constraints = Eigen::VectorXd::Constant(1, x.sum());
  }
};

SolverSpec hybrid(OptionMap options) {
  SolverSpec spec;
  spec.name = "hybrid:ga+nlopt:LD_SLSQP";
  spec.options = std::move(options);
  spec.seed = 4;
  return spec;
}

TEST(Hybrid, NamesAndOptionsSplitIntoTwoStages) {
  EXPECT_EQ(hybridParts("hybrid:ga+nlopt:LD_SLSQP"),
            std::make_pair(std::string("ga"), std::string("nlopt:LD_SLSQP")));
  EXPECT_THROW(hybridParts("hybrid:ga"), std::invalid_argument);
  EXPECT_THROW(solverAbilities("hybrid:ga+nope"), std::invalid_argument);
  const SolverSpec spec =
      hybrid({{"global.generations", 5L}, {"local.maxeval", 30L}, {"starts", 2L}});
  EXPECT_NO_THROW(validateSolverSpec(spec));
  EXPECT_EQ(hybridStageSpec(spec, true).options, (OptionMap{{"generations", 5L}}));
  EXPECT_EQ(hybridStageSpec(spec, false).options, (OptionMap{{"maxeval", 30L}}));
  EXPECT_THROW(validateSolverSpec(hybrid({{"global.bogus", 1L}})), std::invalid_argument);
  EXPECT_THROW(validateSolverSpec(hybrid({{"starts", 0L}})), std::invalid_argument);
  EXPECT_THROW(validateSolverSpec(hybrid({{"seeds", 2L}})), std::invalid_argument);
  const SolverAbilities a = solverAbilities("hybrid:ga+nlopt:LD_SLSQP");
  EXPECT_TRUE(a.uses_gradients);
  EXPECT_TRUE(a.stochastic);
  SolverSpec threaded = spec;
  setSolverThreads(threaded, 1);
  EXPECT_EQ(threaded.options.at("global.threads"), OptionValue(1L));
  EXPECT_EQ(threaded.options.at("local.fd_threads"), OptionValue(1L));
}

TEST(Hybrid, LocalStagePolishesTheGlobalStagesBestPointsIntoOneHistory) {
  Bumpy problem;
  const SolverSpec spec = hybrid({{"global.population", 20L},
                                  {"global.generations", 10L},
                                  {"global.threads", 1L},
                                  {"local.maxeval", 200L},
                                  {"starts", 3L}});
  SolverSpec ga_only = hybridStageSpec(spec, true);
  const SolveResult global = solve(problem, ga_only);
  const SolveResult r = solve(problem, spec);
  ASSERT_TRUE(isSuccess(r.status)) << r.message;
  EXPECT_LE(r.max_violation, spec.max_violation);
  EXPECT_LT(r.objective, global.objective);  // the local stage improved on the GA's best
  // The constrained minimum by (1, 0) or (0, 1): on x0 + x1 = 1, slightly inside, f ≈ 0.9917.
  EXPECT_LT(r.objective, 1.0);
  EXPECT_GT(r.objective, 0.98);
  EXPECT_GT(r.evaluations, global.evaluations);
  // The GA's history comes first, then the local runs', counted on.
  ASSERT_GT(r.history.size(), global.history.size());
  for (std::size_t i = 0; i < global.history.size(); ++i)
    EXPECT_EQ(r.history[i].evaluations, global.history[i].evaluations);
  for (std::size_t i = 1; i < r.history.size(); ++i) {
    EXPECT_GE(r.history[i].evaluations, r.history[i - 1].evaluations);
    EXPECT_GT(r.history[i].iteration, r.history[i - 1].iteration);
  }
  EXPECT_EQ(r.history.back().evaluations, r.evaluations);
  EXPECT_NE(r.message.find("from start 3"), std::string::npos) << r.message;
}

TEST(Hybrid, ProgressStopEndsTheRunBeforeTheNextStage) {
  Bumpy problem;
  const SolverSpec spec =
      hybrid({{"global.population", 10L}, {"global.generations", 3L}, {"global.threads", 1L}});
  const SolveResult r =
      solve(problem, spec, [](const HistoryEntry& e) { return e.evaluations < 20; });
  EXPECT_EQ(r.evaluations, 26);  // 10 initial, then 8 children per generation (2 elite)
  EXPECT_EQ(r.message.find("local"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("stopped"), std::string::npos);
}

}  // namespace
}  // namespace flexplan
