// flexplan compare (planning/studies/compare.hpp): budgets, options and real comparisons on short
// budgets (diffdrive-parking; the Yue et al. arm with one element per link), serial and distributed.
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
using ::testing::HasSubstr;

TEST(CompareBudget, ParsesBothKindsAndNone) {
  const CompareBudget e = CompareBudget::parse("evaluations=500");
  EXPECT_EQ(e.kind, CompareBudget::Kind::Evaluations);
  EXPECT_EQ(e.value, 500.0);
  EXPECT_EQ(e.text(), "evaluations=500");
  const CompareBudget s = CompareBudget::parse("seconds=2.5");
  EXPECT_EQ(s.kind, CompareBudget::Kind::Seconds);
  EXPECT_EQ(s.value, 2.5);
  EXPECT_EQ(CompareBudget::parse(s.text()).value, 2.5);
  EXPECT_EQ(CompareBudget::parse("").kind, CompareBudget::Kind::None);
  EXPECT_EQ(CompareBudget::parse("none").kind, CompareBudget::Kind::None);
  EXPECT_TRUE(e.exhausted(500, 0.0));
  EXPECT_FALSE(e.exhausted(499, 1e9));
  EXPECT_TRUE(s.exhausted(0, 2.5));
  EXPECT_FALSE(CompareBudget{}.exhausted(1000000, 1e9));
}

TEST(CompareBudget, BadTextSaysWhatWasExpected) {
  for (const char* bad : {"evaluations=0", "evaluations=1.5", "evaluations=", "evaluations",
                          "seconds=-1", "seconds=abc", "minutes=3", "500"}) {
    try {
      CompareBudget::parse(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("expected evaluations=N")) << bad;
      EXPECT_THAT(e.what(), HasSubstr(std::string("'") + bad + "'"));
    }
  }
}

TEST(CompareOptions, ValidateRejectsBadValues) {
  CompareOptions o;
  o.optimizers = {"ipopt", "ga"};
  EXPECT_NO_THROW(o.validate());
  auto rejects = [](CompareOptions bad, const std::string& what) {
    try {
      bad.validate();
      ADD_FAILURE() << "accepted; expected an error about " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  CompareOptions unknown = o;
  unknown.optimizers.push_back("simulated_annealing");
  rejects(unknown, "unknown optimizer 'simulated_annealing'");
  CompareOptions no_algorithm = o;
  no_algorithm.optimizers = {"nlopt:NO_SUCH_ALGORITHM"};
  rejects(no_algorithm, "NO_SUCH_ALGORITHM");
  CompareOptions twice = o;
  twice.optimizers.push_back("ga");
  rejects(twice, "listed twice");
  CompareOptions none = o;
  none.optimizers.clear();
  rejects(none, "at least one optimizer");
  CompareOptions runs = o;
  runs.runs = 0;
  rejects(runs, "runs must be >= 1, got 0");
  CompareOptions tol = o;
  tol.tolerance = -0.1;
  rejects(tol, "tolerance");
  CompareOptions perturbation = o;
  perturbation.perturbation = 0;
  rejects(perturbation, "perturbation");
  CompareOptions stray = o;
  stray.optimizer_options["nlopt:LN_COBYLA"]["maxeval"] = 10L;
  rejects(stray, "not among the optimizers");
}

TEST(CompareOptions, OptimizerOptionTextIsTyped) {
  CompareOptions o;
  addOptimizerOption(o, "ga:population=24");
  addOptimizerOption(o, "nlopt:LN_COBYLA:maxeval=300");
  addOptimizerOption(o, "ipopt:tol=1e-6");
  addOptimizerOption(o, "ipopt:mu_strategy=adaptive");
  addOptimizerOption(o, "ga:initial_point=false");
  EXPECT_EQ(std::get<long>(o.optimizer_options.at("ga").at("population")), 24);
  EXPECT_EQ(std::get<long>(o.optimizer_options.at("nlopt:LN_COBYLA").at("maxeval")), 300);
  EXPECT_EQ(std::get<double>(o.optimizer_options.at("ipopt").at("tol")), 1e-6);
  EXPECT_EQ(std::get<std::string>(o.optimizer_options.at("ipopt").at("mu_strategy")), "adaptive");
  EXPECT_FALSE(std::get<bool>(o.optimizer_options.at("ga").at("initial_point")));
  for (const char* bad : {"population=24", "ga:=3", "ga:population", ":x=1"})
    EXPECT_THROW(addOptimizerOption(o, bad), std::invalid_argument) << bad;
}

TEST(CompareOptions, StochasticOptimizersAreTheGaAndNloptGlobalOnes) {
  EXPECT_TRUE(isStochasticOptimizer("ga"));
  EXPECT_TRUE(isStochasticOptimizer("nlopt:GN_ISRES"));
  EXPECT_TRUE(isStochasticOptimizer("nlopt:G_MLSL_LDS:LD_LBFGS"));
  EXPECT_FALSE(isStochasticOptimizer("ipopt"));
  EXPECT_FALSE(isStochasticOptimizer("nlopt:LD_SLSQP"));
  EXPECT_FALSE(isStochasticOptimizer("nlopt:AUGLAG:LN_COBYLA"));
}

TEST(CompareOptimizers, ParkingRunsEveryOptimizerFromSharedStartsWithinTheBudget) {
  const ProblemSpec spec = loadProblemFile(kParking);
  const long budget = 60;
  const CompareOptions options = parkingOptions(budget);
  int finished = 0;
  CompareCallbacks callbacks;
  callbacks.run_finished = [&](const CompareRun&) { ++finished; };
  const CompareReport report = compareOptimizers(spec, options, callbacks);

  ASSERT_EQ(report.runs.size(), 6u);  // optimizers x runs
  EXPECT_EQ(finished, 6);
  EXPECT_FALSE(report.interrupted);
  EXPECT_EQ(report.problem_name, "diffdrive-parking");
  EXPECT_EQ(report.options.seed, spec.optimizer.seed);
  EXPECT_EQ(report.runs[0].optimizer, "ipopt");  // round by round
  EXPECT_EQ(report.runs[3].run, 1);

  const auto problem = makePlanningProblem(spec);
  const Eigen::VectorXd x0 = problem->startPoint();
  const int n = problem->numVariables();
  for (const CompareRun& run : report.runs) {
    SCOPED_TRACE(run.optimizer + " run " + std::to_string(run.run));
    EXPECT_EQ(run.seed, spec.optimizer.seed + static_cast<unsigned long>(run.run));
    EXPECT_EQ(run.evaluations, run.result.evaluations);  // the decorator saw every model evaluation
    EXPECT_GE(run.result.evaluations, budget);  // the budget bound, not the optimizer's limits
    // Overrun: at most one iteration: a central-difference gradient (2n + 1) and a few line-search
    // points (Ipopt, SLSQP), one generation of 10 (GA, minus 2 elites).
    EXPECT_LE(run.result.evaluations, budget + (run.stochastic ? 10 : 2 * n + 1 + 10));
    ASSERT_EQ(run.start.size(), n);
    if (run.run == 0 || run.stochastic) {
      EXPECT_EQ(run.start, x0);
    }
    EXPECT_EQ(run.perturbed_start, run.run > 0 && !run.stochastic);
    EXPECT_EQ(run.stochastic, run.optimizer == "ga");
  }
  // Run 1 of the local solvers: one perturbed start, shared, inside the bounds.
  const CompareRun& ipopt1 = findRun(report, "ipopt", 1);
  EXPECT_EQ(ipopt1.start, findRun(report, "nlopt:LD_SLSQP", 1).start);
  EXPECT_NE(ipopt1.start, x0);
  EXPECT_TRUE((ipopt1.start.array() >= problem->lowerBounds().array()).all());
  EXPECT_TRUE((ipopt1.start.array() <= problem->upperBounds().array()).all());
  const Eigen::VectorXd range = problem->upperBounds() - problem->lowerBounds();
  EXPECT_TRUE(
      ((ipopt1.start - x0).cwiseAbs().array() <= options.perturbation * range.array() + 1e-12)
          .all());
}

TEST(CompareOptimizers, TheSameOptionsGiveTheSameStartsAndGaResults) {
  const ProblemSpec spec = loadProblemFile(kParking);
  CompareOptions o;
  o.optimizers = {"nlopt:LN_COBYLA", "ga"};
  o.runs = 2;
  o.seed = 7;
  o.budget = CompareBudget::parse("evaluations=20");
  o.optimizer_options["ga"]["population"] = 10L;
  const CompareReport a = compareOptimizers(spec, o), b = compareOptimizers(spec, o);
  ASSERT_EQ(a.runs.size(), 4u);
  ASSERT_EQ(b.runs.size(), 4u);
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].seed, 7u + static_cast<unsigned long>(a.runs[i].run));
    EXPECT_EQ(a.runs[i].start, b.runs[i].start);
    EXPECT_EQ(a.runs[i].result.x, b.runs[i].result.x);  // deterministic for a seed
  }
}

TEST(CompareOptimizers, AStopFromTheCallbackKeepsOnlyFinishedRuns) {
  const ProblemSpec spec = loadProblemFile(kParking);
  CompareOptions o = parkingOptions(40);
  int calls = 0;
  CompareCallbacks callbacks;
  // Stop during the second run (SLSQP's): Ipopt's first run stays, SLSQP's is dropped.
  callbacks.progress = [&](const std::string& optimizer, int, const HistoryEntry&) {
    ++calls;
    return optimizer == "ipopt";
  };
  const CompareReport report = compareOptimizers(spec, o, callbacks);
  EXPECT_TRUE(report.interrupted);
  ASSERT_EQ(report.runs.size(), 1u);
  EXPECT_EQ(report.runs[0].optimizer, "ipopt");
  EXPECT_GT(calls, 1);
}

TEST(CompareOptimizers, AnOptimizerThatCannotTakeTheProblemIsBadInput) {
  const ProblemSpec spec = loadProblemFile(kParking);
  CompareOptions o;
  o.optimizers = {"nlopt:LD_LBFGS"};  // no nonlinear constraints
  try {
    compareOptimizers(spec, o);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("nlopt:LD_LBFGS"));
    EXPECT_THAT(e.what(), HasSubstr("cannot handle"));
  }
  CompareOptions bad_option;
  bad_option.optimizers = {"ga"};
  bad_option.optimizer_options["ga"]["colour"] = std::string("red");
  EXPECT_THROW(compareOptimizers(spec, bad_option), std::invalid_argument);
}

// Ranks 1 and 2 stood in by threads: a second runner, its runs sent through JSON as over MPI.
TEST(CompareOptimizers, DistributedRunsEqualTheSerialOnesApartFromTimesAndRank) {
  const ProblemSpec spec = loadProblemFile(kParking);
  const CompareOptions serial = smallParking();
  const CompareReport a = compareOptimizers(spec, serial);
  const CompareRunner worker(spec, serial);
  ASSERT_EQ(worker.tasks(), 6);
  std::mutex one_at_a_time;  // the worker's problems are not shared between threads
  std::set<int> remote_ranks;
  CompareOptions o = serial;
  o.remote.ranks = 3;
  o.remote.run = [&](int rank, int task) {
    const std::lock_guard<std::mutex> lock(one_at_a_time);
    remote_ranks.insert(rank);
    return compareRunFromJson(compareRunJson(worker.run(task)));
  };
  int finished = 0, updates = 0;
  CompareCallbacks callbacks;
  callbacks.run_finished = [&](const CompareRun&) { ++finished; };
  callbacks.report_updated = [&](const CompareReport& so_far) {
    EXPECT_EQ(int(so_far.runs.size()), ++updates);
  };
  const CompareReport b = compareOptimizers(spec, o, callbacks);
  EXPECT_EQ(b.ranks, 3);
  EXPECT_EQ(finished, 6);
  EXPECT_EQ(updates, 6);
  ASSERT_EQ(b.runs.size(), a.runs.size());
  std::set<int> used;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(b.runs[i].optimizer, a.runs[i].optimizer) << i;  // task order, as serially
    EXPECT_EQ(b.runs[i].result.x, a.runs[i].result.x) << i;
    EXPECT_EQ(b.runs[i].trace.size(), a.runs[i].trace.size()) << i;
    used.insert(b.runs[i].rank);
  }
  EXPECT_TRUE(used.count(0)) << "rank 0 runs tasks too";
  EXPECT_FALSE(remote_ranks.empty());
  for (int r : remote_ranks) EXPECT_TRUE(used.count(r)) << r;
  const std::set<std::string> times = {"wall_s", "rank"};
  EXPECT_EQ(csvWithout(compareCsvText(b), times), csvWithout(compareCsvText(a), times));
  EXPECT_THAT(lines(compareCsvText(b))[0], ::testing::EndsWith(",rank"));
  EXPECT_THAT(lines(compareCsvText(a))[0], ::testing::Not(::testing::EndsWith(",rank")));
  EXPECT_THAT(compareMarkdown(b), HasSubstr("distributed over 3 MPI ranks"));
}

TEST(CompareOptimizers, ARunFailingOnARankIsReportedAndTheOthersGoOn) {
  const ProblemSpec spec = loadProblemFile(kParking);
  CompareOptions o = smallParking();
  const CompareRunner worker(spec, o);
  std::mutex one_at_a_time;
  o.remote.ranks = 2;
  // The first task rank 1 receives fails, whichever it is: which tasks reach rank 1 depends on
  // how fast rank 0 works through its own (failing odd tasks only missed rank 1 now and then).
  int remote_calls = 0;
  o.remote.run = [&](int, int task) -> CompareRun {
    const std::lock_guard<std::mutex> lock(one_at_a_time);
    if (remote_calls++ == 0) throw std::runtime_error("rank gone wrong");
    return worker.run(task);
  };
  const CompareReport report = compareOptimizers(spec, o);
  ASSERT_EQ(report.runs.size(), 6u);
  int failed = 0;
  for (const CompareRun& run : report.runs) {
    if (run.result.status != SolveStatus::SolverError) continue;
    ++failed;
    EXPECT_EQ(run.rank, 1);
    EXPECT_EQ(run.result.message, "failed on rank 1: rank gone wrong");
    EXPECT_EQ(run.start.size(), Eigen::Index(run.variable_names.size()));
  }
  EXPECT_GE(failed, 1);
  // A rejection of the problem on a rank is still bad input.
  o.remote.run = [](int, int) -> CompareRun { throw std::invalid_argument("optimizer x: no"); };
  o.optimizers = {"nlopt:LN_COBYLA"};
  o.runs = 4;
  o.optimizer_options.clear();
  EXPECT_THROW(compareOptimizers(spec, o), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
