#include "planning/solvers/ga_solver.hpp"

#include <gtest/gtest.h>

#include "support/test_problems.hpp"
#include "planning/solvers/solver_registry.hpp"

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

// ------------------------------------------------------------------------------------ islands

TEST(GaOptions, IslandOptionsParseAndAreChecked) {
  const GaOptions o = GaOptions::fromOptions(
      {{"population", 10L}, {"islands", 3L}, {"migration_interval", 4L}, {"migration_rate", 0.5}});
  EXPECT_EQ(o.islands, 3);
  EXPECT_EQ(o.migration_interval, 4);
  EXPECT_EQ(o.islandSize(0), 4);  // 10 = 4 + 3 + 3
  EXPECT_EQ(o.islandSize(2), 3);
  EXPECT_EQ(o.migrants(), 2);  // round(0.5 · 3)
  EXPECT_EQ(GaOptions::fromOptions({{"migration_rate", 0.0}, {"islands", 2L}}).migrants(), 0);
  EXPECT_EQ(GaOptions::fromOptions({{"migration_rate", 0.01}, {"islands", 2L}}).migrants(), 1);
  EXPECT_EQ(GaOptions::fromOptions({{"migration_rate", 1.0}, {"islands", 2L}}).migrants(), 24);
  EXPECT_NE(optionError({{"population", 10L}, {"islands", 6L}})
                .find("'islands': expected an integer in [1, population / 2]"),
            std::string::npos);
  EXPECT_NE(optionError({{"islands", 0L}}).find("islands"), std::string::npos);
  EXPECT_NE(optionError({{"population", 10L}, {"islands", 5L}})
                .find("'elite': expected an integer in [0, smallest island), got 2"),
            std::string::npos);
  EXPECT_NE(
      optionError({{"population", 12L}, {"islands", 4L}, {"elite", 1L}, {"tournament_size", 4L}})
          .find("tournament_size"),
      std::string::npos);
  EXPECT_NE(optionError({{"migration_interval", 0L}}).find("migration_interval"),
            std::string::npos);
  EXPECT_NE(optionError({{"migration_rate", 1.5}})
                .find("'migration_rate': expected a number in [0, 1], got 1.5"),
            std::string::npos);
}

// Pinned before islands existed: one island must keep drawing exactly as the plain GA did.
TEST(GaIslands, OneIslandIsThePlainGa) {
  const Hs71 p;
  const OptionMap base = {{"population", 20L}, {"generations", 15L}, {"threads", 1L}};
  for (const OptionMap& options : {base, OptionMap{{"population", 20L},
                                                   {"generations", 15L},
                                                   {"threads", 1L},
                                                   {"islands", 1L},
                                                   {"migration_interval", 1L},
                                                   {"migration_rate", 0.5}}}) {
    const SolveResult r = solveWithGa(p, ga(options, 3));
    EXPECT_EQ(r.objective, 0x1.99f3f7327ec53p+6);
    EXPECT_EQ(r.max_violation, 0x1.8c1a956a3p-10);
    EXPECT_EQ(r.x, Eigen::Vector4d(0x1.eeb7ec9fe19ccp+1, 0x1.5ff40bde45c9dp+1, 0x1.a43623ac3f66p+1,
                                   0x1.4bf2bb570487ap+1));
    EXPECT_EQ(r.evaluations, 290);
  }
}

TEST(GaIslands, SameSeedSameRunAtAnyThreadCount) {
  const Hs71 p;
  const OptionMap base = {{"population", 30L},    {"generations", 30L}, {"threads", 1L},
                          {"islands", 3L},        {"elite", 1L},        {"migration_interval", 5L},
                          {"migration_rate", 0.2}};
  const SolveResult first = solveWithGa(p, ga(base, 7));
  EXPECT_NE(first.message.find("3 islands, 6 migration(s)"), std::string::npos) << first.message;
  EXPECT_EQ(first.evaluations, 30 + 30 * 27);  // one elite per island
  OptionMap threaded = base;
  threaded["threads"] = 2L;
  expectSameRun(first, solveWithGa(p, ga(threaded, 7)));
  threaded["threads"] = 4L;
  expectSameRun(first, solveWithGa(p, ga(threaded, 7)));
  OptionMap isolated = base;
  isolated["migration_rate"] = 0.0;
  EXPECT_NE(first.x, solveWithGa(p, ga(isolated, 7)).x);
}

// A batch evaluator that evaluates the shares of three "ranks" out of order gives the same run.
TEST(Ga, ABatchEvaluatorGivesTheSameRunAndSeesEveryGeneration) {
  const Hs71 p;
  const OptionMap options = {{"population", 20L},
                             {"generations", 12L},
                             {"threads", 1L},
                             {"islands", 2L},
                             {"migration_interval", 3L}};
  const SolveResult plain = solveWithGa(p, ga(options, 4));
  SolverSpec spec = ga(options, 4);
  int batches = 0;
  long points = 0;
  spec.batch_evaluator = [&](const NlpProblem& problem, const std::vector<Eigen::VectorXd>& xs,
                             std::vector<NlpEvaluation>& out, int threads) {
    EXPECT_EQ(threads, 1);
    ++batches;
    points += long(xs.size());
    out.assign(xs.size(), NlpEvaluation{});
    for (int share : {2, 0, 1})
      for (size_t i = xs.size() * size_t(share) / 3; i < xs.size() * size_t(share + 1) / 3; ++i)
        problem.evaluate(xs[i], false, out[i]);
  };
  const SolveResult shared = solveWithGa(p, spec);
  expectSameRun(plain, shared);
  EXPECT_EQ(batches, 13);  // the initial population and 12 generations
  EXPECT_EQ(points, shared.evaluations);
  spec.batch_evaluator = [](const NlpProblem&, const std::vector<Eigen::VectorXd>&,
                            std::vector<NlpEvaluation>&,
                            int) { throw std::runtime_error("rank 2: lost"); };
  EXPECT_THROW(solveWithGa(p, spec), std::runtime_error);
}

// Records every evaluated point, in order (threads = 1: the order of the batches).
struct Recording : Bracken {
  mutable std::vector<Eigen::VectorXd> seen;
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(1, 1); }  // the optimum
  void evaluate(const Eigen::VectorXd& x, bool g, NlpEvaluation& out) const override {
    seen.push_back(x);
    Bracken::evaluate(x, g, out);
  }
};

// Without crossover and mutation children are copies of tournament winners, so the start point
// (the optimum, island 0's first member) reaches island 1 only by migration. Islands of 4 with
// one elite: per generation island 0's 3 children are evaluated, then island 1's 3.
TEST(GaIslands, MigrationCarriesTheBestToTheNextIsland) {
  const OptionMap base = {
      {"population", 8L},      {"generations", 3L},    {"threads", 1L},
      {"islands", 2L},         {"elite", 1L},          {"tournament_size", 4L},
      {"crossover_rate", 0.0}, {"mutation_rate", 0.0}, {"migration_interval", 1L},
      {"migration_rate", 0.25}};
  // Copies of the start among island 1's children of generation g (1-based).
  auto islandOneCopies = [](const Recording& p, int g) {
    int copies = 0;
    for (size_t j = 8 + 6 * size_t(g - 1) + 3; j < 8 + 6 * size_t(g); ++j)
      copies += p.seen[j] == Eigen::Vector2d(1, 1) ? 1 : 0;
    return copies;
  };
  Recording migrating;
  const SolveResult r = solveWithGa(migrating, ga(base));
  ASSERT_EQ(migrating.seen.size(), 8u + 3 * 6);
  EXPECT_EQ(r.x, Eigen::Vector2d(1, 1));
  // It migrates after generation 1; from then on island 1's 4-member tournaments (with
  // replacement) mostly pick it.
  EXPECT_EQ(islandOneCopies(migrating, 1), 0);
  EXPECT_GE(islandOneCopies(migrating, 2) + islandOneCopies(migrating, 3), 3);
  OptionMap isolated = base;
  isolated["migration_rate"] = 0.0;
  Recording alone;
  solveWithGa(alone, ga(isolated));
  for (int g = 1; g <= 3; ++g) EXPECT_EQ(islandOneCopies(alone, g), 0) << g;
}

}  // namespace
}  // namespace flexplan
