// flexplan compare (planning/compare.hpp): options, the tracing decorator, real comparisons on
// short budgets (diffdrive-parking; the seed arm with one element per link), the statistics and
// the performance profile on hand-made reports, and the files written.
#include "planning/studies/compare.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "support/test_problems.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kParking = std::string(FLEXPLAN_TEST_PROBLEMS) + "/diffdrive-parking.yaml";
const std::string kSeedArm = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

const CompareRun& findRun(const CompareReport& report, const std::string& optimizer, int run) {
  for (const CompareRun& r : report.runs)
    if (r.optimizer == optimizer && r.run == run) return r;
  throw std::runtime_error("no run " + std::to_string(run) + " of " + optimizer);
}

Eigen::VectorXd valuesByName(const CompareRun& run, const std::vector<std::string>& names) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto it = std::find(run.variable_names.begin(), run.variable_names.end(), names[i]);
    if (it == run.variable_names.end())
      throw std::runtime_error(names[i] + " not in " + run.optimizer);
    v[static_cast<Eigen::Index>(i)] = run.start[it - run.variable_names.begin()];
  }
  return v;
}

// ------------------------------------------------------------------------------------ options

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

// ------------------------------------------------------------------------------ TracedProblem

TEST(TracedProblem, OverridesTheStartForwardsTheRestAndTracesFeasibleImprovements) {
  testing::Hs71 hs71;
  const Eigen::Vector4d start(2, 2, 2, 2);
  const TracedProblem traced(hs71, start, 1e-6);
  EXPECT_EQ(traced.startPoint(), start);
  EXPECT_EQ(traced.numVariables(), 4);
  EXPECT_EQ(traced.numConstraints(), 2);
  EXPECT_EQ(traced.upperBounds(), hs71.upperBounds());
  EXPECT_EQ(traced.constraintLower(), hs71.constraintLower());
  EXPECT_TRUE(traced.providesGradients());

  NlpEvaluation e;
  traced.evaluate(Eigen::Vector4d(1, 5, 5, 1), false, e);  // infeasible: Σx² = 52
  const Eigen::Vector4d feasible(1.0, 4.742999644, 3.821149979, 1.379408293);  // the optimum
  traced.evaluate(feasible, true, e);
  EXPECT_TRUE(e.has_gradients);  // gradients forwarded
  traced.evaluate(Eigen::Vector4d(1, 4.742999644, 3.821149979, 1.379408293) * 1.0, false,
                  e);  // equal: no entry
  EXPECT_EQ(traced.evaluations(), 3);
  const auto trace = traced.trace();
  ASSERT_EQ(trace.size(), 1u);
  EXPECT_EQ(trace[0].evaluations, 2);
  EXPECT_NEAR(trace[0].objective, testing::kHs71Optimum, 1e-5);
  EXPECT_THROW(TracedProblem(hs71, Eigen::Vector2d(1, 1), 1e-6), std::invalid_argument);
}

TEST(TracedProblem, CountsWhatTheSolverReports) {
  testing::Hs71 hs71;
  hs71.gradients = false;  // finite differences around the decorator: every point counted
  const TracedProblem traced(hs71, hs71.startPoint(), 1e-6);
  SolverSpec spec;
  spec.name = "nlopt:LD_SLSQP";
  const SolveResult r = solve(traced, spec);
  EXPECT_EQ(r.status, SolveStatus::Solved) << r.message;
  EXPECT_EQ(traced.evaluations(), r.evaluations);
  ASSERT_FALSE(traced.trace().empty());
  EXPECT_LE(traced.trace().back().objective, r.objective);
  for (std::size_t i = 1; i < traced.trace().size(); ++i) {
    EXPECT_LT(traced.trace()[i].objective, traced.trace()[i - 1].objective);
    EXPECT_GT(traced.trace()[i].evaluations, traced.trace()[i - 1].evaluations);
  }
}

// ------------------------------------------------------------------------ real comparisons

CompareOptions parkingOptions(long budget) {
  CompareOptions o;
  o.optimizers = {"ipopt", "nlopt:LD_SLSQP", "ga"};
  o.runs = 2;
  o.budget.kind = CompareBudget::Kind::Evaluations;
  o.budget.value = double(budget);
  o.optimizer_options["ga"]["population"] = 10L;
  return o;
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

TEST(CompareOptimizers, ExtraVariablesOfOneFormKeepTheirOwnStart) {
  // The seed arm, small: SLSQP gets the epigraph form (an extra "peak_bound"), COBYLA the direct
  // max. Run 1 must share the common variables by name and leave peak_bound to SLSQP's problem.
  std::vector<std::string> sets = {"simulation.output_dt=0.01"};
  for (int i = 0; i < 3; ++i) sets.push_back("robot.links[" + std::to_string(i) + "].elements=1");
  const ProblemSpec spec = loadProblemFile(kSeedArm, sets);
  CompareOptions o;
  o.optimizers = {"nlopt:LD_SLSQP", "nlopt:LN_COBYLA"};
  o.runs = 2;
  o.budget = CompareBudget::parse("evaluations=1");  // only the start and its first gradient
  const CompareReport report = compareOptimizers(spec, o);
  ASSERT_EQ(report.runs.size(), 4u);

  const CompareRun& ipopt = findRun(report, "nlopt:LD_SLSQP", 1);
  const CompareRun& cobyla = findRun(report, "nlopt:LN_COBYLA", 1);
  std::vector<std::string> shared;
  for (const std::string& name : cobyla.variable_names) {
    if (std::find(ipopt.variable_names.begin(), ipopt.variable_names.end(), name) !=
        ipopt.variable_names.end())
      shared.push_back(name);
  }
  ASSERT_EQ(shared.size(), cobyla.variable_names.size());  // COBYLA's variables are all in SLSQP's
  ASSERT_GT(ipopt.variable_names.size(), shared.size());   // and SLSQP has its epigraph bound too
  EXPECT_EQ(valuesByName(ipopt, shared), valuesByName(cobyla, shared));
  EXPECT_NE(valuesByName(ipopt, shared), valuesByName(findRun(report, "nlopt:LD_SLSQP", 0), shared));
  for (std::size_t i = 0; i < ipopt.variable_names.size(); ++i) {
    const std::string& name = ipopt.variable_names[i];
    if (std::find(shared.begin(), shared.end(), name) != shared.end()) continue;
    // Not perturbed: the same as in run 0, the problem's own start.
    EXPECT_EQ(ipopt.start[Eigen::Index(i)], findRun(report, "nlopt:LD_SLSQP", 0).start[Eigen::Index(i)])
        << name;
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

// ------------------------------------------------------------------ hand-made report analysis

CompareRun madeRun(const std::string& optimizer, int run, double objective, double violation,
                   long evaluations, double wall_s, std::vector<CompareTracePoint> trace) {
  CompareRun r;
  r.optimizer = optimizer;
  r.run = run;
  r.seed = 1 + static_cast<unsigned long>(run);
  r.stochastic = optimizer == "ga";
  r.perturbed_start = run > 0 && !r.stochastic;
  r.result.status = violation <= 1e-6 ? SolveStatus::Solved : SolveStatus::Infeasible;
  r.result.optimizer = optimizer;
  r.result.objective = objective;
  r.result.max_violation = violation;
  r.result.evaluations = evaluations;
  r.result.iterations = 3;
  r.result.wall_time_s = wall_s;
  r.result.message = "made, by hand";
  r.trace = std::move(trace);
  r.evaluations = evaluations;
  r.elapsed_s = wall_s;
  return r;
}

/// Best known 1.0 (a, run 0). Tolerance 1 %: the target is f <= 1.01.
CompareReport madeReport() {
  CompareReport report;
  report.problem_name = "made";
  report.problem_source = "by hand";
  report.problem_hash = "0123456789abcdef";
  report.options.optimizers = {"a", "ga"};
  report.options.runs = 3;
  report.options.seed = 1;
  report.options.tolerance = 0.01;
  report.max_violation = 1e-6;
  report.num_variables = {4, 4};
  report.num_constraints = {2, 2};
  report.runs = {
      madeRun("a", 0, 1.0, 0.0, 100, 1.0, {{10, 0.1, 3.0}, {40, 0.4, 1.005}, {90, 0.9, 1.0}}),
      madeRun("ga", 0, 1.008, 0.0, 400, 4.0, {{50, 0.5, 2.0}, {200, 2.0, 1.008}}),
      madeRun("a", 1, 1.5, 0.0, 60, 0.5, {{60, 0.5, 1.5}}),
      madeRun("ga", 1, 1.009, 0.0, 300, 2.0, {{20, 0.2, 1.009}}),
      madeRun("a", 2, 0.5, 0.1, 80, 2.0, {}),  // lower, but infeasible: not the best known
      madeRun("ga", 2, 1.2, 0.0, 500, 6.0, {{100, 1.0, 1.2}}),
  };
  return report;
}

// ------------------------------------------------------------------------ distributed runs

/// compare.csv without the columns that may differ between a serial and a distributed run.
std::string csvWithout(const std::string& text, const std::set<std::string>& dropped) {
  std::string out;
  std::vector<bool> keep;
  for (const std::string& line : lines(text)) {
    std::vector<std::string> cells;
    std::stringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    if (keep.empty())
      for (const std::string& c : cells) keep.push_back(!dropped.count(c));
    for (std::size_t j = 0; j < cells.size() && j < keep.size(); ++j)
      if (keep[j]) out += cells[j] + ",";
    out += "\n";
  }
  return out;
}

CompareOptions smallParking() {
  CompareOptions o;
  o.optimizers = {"nlopt:LN_COBYLA", "ga", "nlopt:LD_SLSQP"};
  o.runs = 2;
  o.seed = 5;
  o.budget = CompareBudget::parse("evaluations=25");
  o.optimizer_options["ga"]["population"] = 8L;
  return o;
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

TEST(CompareAnalysis, BestKnownSuccessAndMediansOfAHandMadeReport) {
  const CompareReport report = madeReport();
  EXPECT_EQ(bestKnownObjective(report), 1.0);
  EXPECT_TRUE(withinTolerance(1.0099, 1.0, 0.01));
  EXPECT_FALSE(withinTolerance(1.0101, 1.0, 0.01));
  EXPECT_TRUE(withinTolerance(-1.01, -1.0, 0.01));   // below the best is always within
  EXPECT_FALSE(withinTolerance(-0.98, -1.0, 0.01));  // relative to |f*|
  EXPECT_FALSE(withinTolerance(std::nan(""), 1.0, 0.01));
  EXPECT_TRUE(runSucceeded(report.runs[0], report));
  EXPECT_FALSE(runSucceeded(report.runs[2], report));  // 1.5
  EXPECT_FALSE(runSucceeded(report.runs[4], report));  // infeasible

  const auto s = summarizeComparison(report);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].optimizer, "a");
  EXPECT_EQ(s[0].runs, 3);
  EXPECT_EQ(s[0].feasible_runs, 2);
  EXPECT_EQ(s[0].successes, 1);
  EXPECT_DOUBLE_EQ(s[0].success_rate, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s[0].median_objective, 1.25);  // feasible runs only: 1.0 and 1.5
  EXPECT_EQ(s[0].best_objective, 1.0);
  EXPECT_EQ(s[0].worst_objective, 1.5);
  EXPECT_EQ(s[0].median_evaluations, 80);  // all runs: 60, 80, 100
  EXPECT_EQ(s[0].median_wall_s, 1.0);
  EXPECT_EQ(s[1].successes, 2);
  EXPECT_DOUBLE_EQ(s[1].success_rate, 2.0 / 3.0);
  EXPECT_EQ(s[1].median_objective, 1.009);
  EXPECT_EQ(s[1].worst_objective, 1.2);
  EXPECT_EQ(s[1].median_evaluations, 400);
}

TEST(CompareAnalysis, PerformanceProfileOfAHandMadeReport) {
  const CompareReport report = madeReport();
  EXPECT_EQ(evaluationsToTarget(report.runs[0], report), 40);  // 1.005 first within 1 %
  EXPECT_EQ(evaluationsToTarget(report.runs[1], report), 200);
  EXPECT_TRUE(std::isinf(evaluationsToTarget(report.runs[2], report)));

  const PerformanceProfile p = performanceProfile(report);
  ASSERT_EQ(p.instances, (std::vector<int>{0, 1, 2}));
  // Instance 0: a 40, ga 200 → ratios 1, 5. Instance 1: a never, ga 20 → inf, 1.
  // Instance 2: nobody reaches the target → inf for both.
  EXPECT_EQ(p.cost(0, 0), 40);
  EXPECT_EQ(p.ratio(0, 0), 1.0);
  EXPECT_EQ(p.ratio(1, 0), 5.0);
  EXPECT_TRUE(std::isinf(p.ratio(0, 1)));
  EXPECT_EQ(p.ratio(1, 1), 1.0);
  EXPECT_TRUE(std::isinf(p.ratio(0, 2)));
  EXPECT_TRUE(std::isinf(p.ratio(1, 2)));
  EXPECT_DOUBLE_EQ(p.fraction(0, 1.0), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.fraction(0, 1e9), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.fraction(1, 1.0), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.fraction(1, 4.9), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.fraction(1, 5.0), 2.0 / 3.0);

  CompareReport partial = report;
  partial.runs.pop_back();  // ga's run 2 missing: instance 2 is left out
  EXPECT_EQ(performanceProfile(partial).instances, (std::vector<int>{0, 1}));
}

TEST(CompareOutputs, WritesTablesHistoryAndPlots) {
  const fs::path dir =
      fs::temp_directory_path() / ("flexplan_compare_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CompareReport report = madeReport();
  const PlotReport plots = writeCompareOutputs(dir, report);

  const auto csv = lines(readFile(dir / "compare.csv"));
  ASSERT_EQ(csv.size(), 7u);  // header + 6 runs
  EXPECT_EQ(csv[0],
            "optimizer,run,seed,kind,start,status,success,feasible,objective,violation,evaluations,"
            "gradient_evaluations,iterations,wall_s,evaluations_to_target,message");
  EXPECT_EQ(csv[1].rfind("a,0,1,local,problem,Solved,true,true,1,0,100,0,3,1,40,", 0), 0u)
      << csv[1];
  EXPECT_EQ(csv[3].rfind("a,1,2,local,perturbed,Solved,false,true,1.5,", 0), 0u) << csv[3];
  EXPECT_THAT(csv[5], HasSubstr(",Infeasible,false,false,0.5,0.1,"));
  EXPECT_THAT(csv[5], HasSubstr(",inf,\"made, by hand\""));

  const auto history = lines(readFile(dir / "compare_history.csv"));
  ASSERT_EQ(history.size(), 1u + 8u + 6u);  // header, 8 trace points, one end row per run
  EXPECT_EQ(history[0], "optimizer,run,event,evaluations,elapsed_s,best_objective");
  EXPECT_EQ(history[1], "a,0,improvement,10,0.1,3");
  EXPECT_EQ(history[4], "a,0,end,100,1,1");
  EXPECT_THAT(readFile(dir / "compare_history.csv"), HasSubstr("a,2,end,80,2,nan"));

  const std::string md = readFile(dir / "compare.md");
  EXPECT_THAT(md, HasSubstr("# flexplan compare: made"));
  EXPECT_THAT(md, HasSubstr("budget: none"));
  EXPECT_THAT(md, HasSubstr("3 run(s) each"));
  EXPECT_THAT(md, HasSubstr("best known objective 1 (a run 0)"));
  EXPECT_THAT(md, HasSubstr("| a | 3 | 2 | 33 % | 1.25 | 1 | 1.5 | 80 | 1 |"));
  EXPECT_THAT(md, HasSubstr("| ga | 3 | 3 | 67 % | 1.009 | 1.008 | 1.2 | 400 | 4 |"));
  EXPECT_THAT(md,
              HasSubstr("| 2 | 3 | perturbed | Infeasible | 0.5 | 0.1 | 80 | ∞ | 3 | 2 | no |"));

  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_TRUE(plots.warnings.empty()) << plots.warnings.front();
    for (const char* png : {"compare_convergence_evaluations.png", "compare_convergence_time.png",
                            "compare_profile.png"})
      EXPECT_TRUE(fs::exists(dir / png)) << png;
  }
  for (const auto& entry : fs::directory_iterator(dir)) EXPECT_NE(entry.path().extension(), ".tmp");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace flexplan
