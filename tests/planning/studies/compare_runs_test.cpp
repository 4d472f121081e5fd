// The runs of a comparison (compare_runs.cpp): the tracing decorator and the starts each run gets.
#include "planning/studies/compare_internal.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planning/studies/compare.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "support/compare_fixtures.hpp"

namespace flexplan {
namespace {

using namespace compare_fixtures;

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

}  // namespace
}  // namespace flexplan
