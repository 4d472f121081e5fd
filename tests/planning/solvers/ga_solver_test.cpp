#include "planning/solvers/ga_solver.hpp"

#include <gtest/gtest.h>

#include "support/test_problems.hpp"

#include <atomic>
#include <cmath>
#include <stdexcept>

namespace flexplan {
namespace {

// Bracken & McCormick: min (x0 - 2)² + (x1 - 1)²  s.t.  x0² - x1 <= 0,  x0 + x1 <= 2, box [-3, 3]².
// Inequalities only, both active at the optimum (1, 1), f = 1. Can fail for x0 < fail_below.
class Bracken : public NlpProblem {
 public:
  double fail_below = -kInfinity;
  mutable std::atomic<long> calls{0};
  std::string name() const override { return "bracken"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 2; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-3, -3); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(3, 3); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(0, 0); }
  void evaluate(const Eigen::VectorXd& x, bool, NlpEvaluation& out) const override {
    ++calls;
    if (x[0] < fail_below) {
      out.ok = false;
      out.error = "x0 too small";
      return;
    }
    out.objective = std::pow(x[0] - 2, 2) + std::pow(x[1] - 1, 2);
    out.constraints = Eigen::Vector2d(x[0] * x[0] - x[1], x[0] + x[1] - 2);
  }
};

using testing::Hs71;

SolverSpec ga(OptionMap options, unsigned long seed = 1) {
  SolverSpec spec;
  spec.name = "ga";
  spec.options = std::move(options);
  spec.seed = seed;
  return spec;
}

// ------------------------------------------------------------------------------------ options

std::string optionError(const OptionMap& options) {
  try {
    GaOptions::fromOptions(options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(GaOptions, DefaultsAndParsing) {
  const GaOptions d = GaOptions::fromOptions({});
  EXPECT_EQ(d.population, 50);
  EXPECT_EQ(d.generations, 200);
  EXPECT_EQ(d.elite, 2);
  EXPECT_EQ(d.crossover, GaOptions::Crossover::Sbx);
  EXPECT_EQ(d.mutation, GaOptions::Mutation::Polynomial);
  EXPECT_DOUBLE_EQ(d.mutationRate(4), 0.25);
  EXPECT_EQ(d.tournament_size, 2);
  EXPECT_TRUE(d.initial_point);
  EXPECT_GE(d.threadCount(), 1);
  const GaOptions o = GaOptions::fromOptions({{"population", 30.0}, {"crossover", std::string("single_point")},
                                              {"mutation", std::string("gaussian")}, {"mutation_rate", 0.5},
                                              {"target_objective", 3L}, {"initial_point", false}});
  EXPECT_EQ(o.population, 30);
  EXPECT_EQ(o.crossover, GaOptions::Crossover::SinglePoint);
  EXPECT_EQ(o.mutation, GaOptions::Mutation::Gaussian);
  EXPECT_DOUBLE_EQ(o.mutationRate(4), 0.5);
  EXPECT_DOUBLE_EQ(o.target_objective, 3.0);
  EXPECT_FALSE(o.initial_point);
}

TEST(GaOptions, ErrorsNameOptionExpectedAndActual) {
  const std::string range = optionError({{"population", 1L}});
  EXPECT_NE(range.find("'population'"), std::string::npos) << range;
  EXPECT_NE(range.find(">= 2"), std::string::npos) << range;
  EXPECT_NE(range.find("got 1"), std::string::npos) << range;
  const std::string type = optionError({{"generations", std::string("many")}});
  EXPECT_NE(type.find("'generations'"), std::string::npos) << type;
  EXPECT_NE(type.find("\"many\""), std::string::npos) << type;
  const std::string choice = optionError({{"crossover", std::string("uniform")}});
  EXPECT_NE(choice.find("sbx"), std::string::npos) << choice;
  const std::string unknown = optionError({{"popsize", 10L}});
  EXPECT_NE(unknown.find("popsize"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("population"), std::string::npos) << unknown;  // lists valid names
  EXPECT_NE(optionError({{"elite", 50L}}).find("elite"), std::string::npos);
  EXPECT_NE(optionError({{"population", 2.5}}).find("integer"), std::string::npos);
  EXPECT_NE(optionError({{"crossover_rate", 1.5}}).find("crossover_rate"), std::string::npos);
  EXPECT_NE(optionError({{"initial_point", 1L}}).find("initial_point"), std::string::npos);

  const SolveResult r = solveWithGa(Bracken(), ga({{"tournament_size", 0L}}));
  EXPECT_EQ(r.status, SolveStatus::InvalidProblem);
  EXPECT_NE(r.message.find("tournament_size"), std::string::npos);
}

TEST(DebBetter, FeasibilityRulesOrder) {
  const double tol = 1e-6;
  EXPECT_TRUE(debBetter(100.0, 0.0, -100.0, 1e-3, tol));   // feasible beats infeasible, any objective
  EXPECT_FALSE(debBetter(-100.0, 1e-3, 100.0, 0.0, tol));
  EXPECT_TRUE(debBetter(1.0, 1e-7, 2.0, 0.0, tol));         // both feasible (within tol): objective
  EXPECT_FALSE(debBetter(2.0, 0.0, 1.0, 0.0, tol));
  EXPECT_TRUE(debBetter(50.0, 0.1, 1.0, 0.2, tol));         // both infeasible: violation
  EXPECT_FALSE(debBetter(1.0, 0.2, 50.0, 0.1, tol));
  EXPECT_TRUE(debBetter(1.0, 5.0, 1.0, kInfinity, tol));    // a failed evaluation is worst
  EXPECT_FALSE(debBetter(1.0, 0.0, 1.0, 0.0, tol));         // ties are not "better"
}

// ----------------------------------------------------------------------------------- solving

TEST(Ga, SolvesAnInequalityConstrainedProblemWithinOnePercent) {
  Bracken p;
  const SolveResult r = solveWithGa(p, ga({{"population", 60L}, {"generations", 150L}}));
  ASSERT_EQ(r.status, SolveStatus::Feasible) << r.message;
  EXPECT_LE(r.max_violation, 1e-6);
  EXPECT_NEAR(r.objective, 1.0, 0.01);
  EXPECT_NEAR(r.x[0], 1.0, 0.05);
  EXPECT_EQ(r.history.size(), 151u);  // generation 0 + 150
  EXPECT_EQ(r.iterations, 150);
  EXPECT_EQ(r.evaluations, 60 + 150 * (60 - 2));  // elites are not re-evaluated
  EXPECT_EQ(r.evaluations, p.calls);
  EXPECT_EQ(r.gradient_evaluations, 0);
  for (size_t i = 1; i < r.history.size(); ++i) {  // elitism: the best never gets worse
    EXPECT_LE(r.history[i].objective, r.history[i - 1].objective + 1e-12);
  }
}

TEST(Ga, Hs71IsFeasibleWithALooseEqualityTolerance) {
  SolverSpec spec = ga({{"population", 80L}, {"generations", 300L}});
  spec.max_violation = 0.05;
  const SolveResult r = solveWithGa(Hs71(), spec);
  // The equality Σx² = 40 is hard for a GA: ask for feasibility within the loose tolerance and a
  // plausible objective only (this seed ends about 12% above the optimum).
  ASSERT_EQ(r.status, SolveStatus::Feasible) << r.message;
  EXPECT_LE(r.max_violation, 0.05);
  EXPECT_GT(r.objective, 16.5);
  EXPECT_LT(r.objective, 1.2 * 17.014);
}

void expectSameRun(const SolveResult& a, const SolveResult& b) {
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.objective, b.objective);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].objective, b.history[i].objective) << i;
    EXPECT_EQ(a.history[i].violation, b.history[i].violation) << i;
    EXPECT_EQ(a.history[i].evaluations, b.history[i].evaluations) << i;
  }
}

TEST(Ga, SameSeedSameRunAtAnyThreadCountOtherSeedDiffers) {
  const Hs71 p;
  const OptionMap base = {{"population", 30L}, {"generations", 40L}, {"threads", 1L}};
  const SolveResult first = solveWithGa(p, ga(base, 7));
  expectSameRun(first, solveWithGa(p, ga(base, 7)));
  OptionMap threaded = base;
  threaded["threads"] = 2L;
  expectSameRun(first, solveWithGa(p, ga(threaded, 7)));
  threaded["threads"] = 5L;
  expectSameRun(first, solveWithGa(p, ga(threaded, 7)));
  EXPECT_NE(first.x, solveWithGa(p, ga(base, 8)).x);
}

TEST(Ga, EveryOperatorCombinationRuns) {
  const Bracken p;
  for (const char* crossover : {"sbx", "single_point"}) {
    for (const char* mutation : {"polynomial", "gaussian"}) {
      const SolveResult r = solveWithGa(p, ga({{"crossover", std::string(crossover)},
                                               {"mutation", std::string(mutation)},
                                               {"population", 40L}, {"generations", 60L},
                                               {"tournament_size", 3L}, {"elite", 1L}}));
      EXPECT_EQ(r.status, SolveStatus::Feasible) << crossover << "/" << mutation << ": " << r.message;
      EXPECT_LT(r.objective, 1.3) << crossover << "/" << mutation;
    }
  }
}

TEST(Ga, TargetObjectiveStopsEarlyAsSolved) {
  const SolveResult r = solveWithGa(Bracken(), ga({{"target_objective", 1.5}, {"generations", 500L}}));
  EXPECT_EQ(r.status, SolveStatus::Solved) << r.message;
  EXPECT_LE(r.objective, 1.5);
  EXPECT_LT(r.iterations, 500);
}

TEST(Ga, ProgressCallbackCanStop) {
  int calls = 0;
  const SolveResult r = solveWithGa(Bracken(), ga({}), [&](const HistoryEntry& h) {
    EXPECT_EQ(h.iteration, calls);
    return ++calls < 4;
  });
  EXPECT_EQ(r.history.size(), 4u);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_NE(r.message.find("progress"), std::string::npos);
}

TEST(Ga, InitialPointIsAnIndividual) {
  // Zero generations: the result is the best of the initial population, which holds the start.
  struct StartIsOptimal : Bracken {
    Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(1, 1); }
  } p;
  const SolveResult with = solveWithGa(p, ga({{"generations", 0L}, {"population", 5L}}));
  EXPECT_EQ(with.x, Eigen::Vector2d(1, 1));
  const SolveResult without = solveWithGa(p, ga({{"generations", 0L}, {"population", 5L}, {"initial_point", false}}));
  EXPECT_NE(without.x, Eigen::Vector2d(1, 1));
}

TEST(Ga, NeedsFiniteBounds) {
  struct Open : Bracken {
    Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-kInfinity, -3); }
  } p;
  const SolveResult r = solveWithGa(p, ga({}));
  EXPECT_EQ(r.status, SolveStatus::InvalidProblem);
  EXPECT_NE(r.message.find("finite bounds"), std::string::npos);
}

TEST(Ga, FailedEvaluationsCountAsInfinitelyViolated) {
  Bracken p;
  p.fail_below = 0.0;  // half the box fails; the optimum x0 = 1 is in the good half
  const SolveResult r = solveWithGa(p, ga({{"population", 40L}, {"generations", 60L}}));
  EXPECT_EQ(r.status, SolveStatus::Feasible) << r.message;
  EXPECT_GE(r.x[0], 0.0);
  EXPECT_NE(r.message.find("failed"), std::string::npos);
  Bracken everywhere;
  everywhere.fail_below = 10.0;
  const SolveResult none = solveWithGa(everywhere, ga({{"population", 10L}, {"generations", 5L}}));
  EXPECT_EQ(none.status, SolveStatus::EvaluationFailed) << none.message;
  EXPECT_TRUE(std::isnan(none.objective));
  EXPECT_NE(none.message.find("evaluation(s) failed, the first: x0 too small"), std::string::npos) << none.message;
}

TEST(Ga, ExceptionFromEvaluatePropagates) {
  struct Throwing : Bracken {
    void evaluate(const Eigen::VectorXd& x, bool g, NlpEvaluation& out) const override {
      if (x[1] > 2.5) throw std::domain_error("bracken exploded");
      Bracken::evaluate(x, g, out);
    }
  } p;
  EXPECT_THROW(solveWithGa(p, ga({{"threads", 3L}})), std::domain_error);
}

}  // namespace
}  // namespace flexplan
