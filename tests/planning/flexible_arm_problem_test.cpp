// The seed planning problem end to end: variables, constraints, evaluation, and the solvers on it.
#include "flexplan/planning/flexible_arm_problem.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "flexplan/planning/problem_file.hpp"

namespace flexplan {
namespace {

const std::string kSeed = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";

// The seed case on a coarse mesh and output grid, so a test solve takes seconds.
ProblemSpec coarseSeed(std::vector<std::string> extra = {}) {
  std::vector<std::string> overrides = {"robot.links[0].elements=1", "robot.links[1].elements=1",
                                        "robot.links[2].elements=1", "simulation.output_dt=0.01",
                                        "simulation.rtol=1e-4", "simulation.atol=1e-6"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return loadProblemFile(kSeed, overrides);
}

TEST(FlexibleArmProblem, SeedCaseHasSevenVariablesAndTheSeedConstraints) {
  const FlexibleArmProblem problem(loadProblemFile(kSeed));
  ASSERT_EQ(problem.numVariables(), 7);
  EXPECT_EQ(problem.variableNames().front(), "goal.phi");
  EXPECT_EQ(problem.variableNames()[1], "via1.q1");
  EXPECT_EQ(problem.variableNames()[6], "via1.qd3");
  // 3 quantities x 3 joints x (max, min) + 3 torque peaks + reachability.
  EXPECT_EQ(problem.numConstraints(), 22);
  const auto names = problem.constraintNames();
  EXPECT_EQ(names.back(), "reach_margin");
  EXPECT_DOUBLE_EQ(problem.constraintUpper()[0], std::numbers::pi);
}

TEST(FlexibleArmProblem, StartPointIsTheStraightJointLineAndReachesTheGoal) {
  const FlexibleArmProblem problem(coarseSeed());
  const Eigen::VectorXd x = problem.startPoint();
  const TrajectoryParameters p = problem.trajectoryParameters(x);
  const Eigen::Vector2d tip = rigidEndpointPosition(problem.model(), p.q_goal);
  EXPECT_NEAR(tip.x(), -0.30, 1e-12);
  EXPECT_NEAR(tip.y(), 0.50, 1e-12);
  // Via point on the straight line at half time of a quintic-timed motion.
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(p.via_q(j, 0), 0.5 * (p.q0[j] + p.q_goal[j]), 1e-12);
    EXPECT_NEAR(p.via_qd(j, 0), 1.875 * (p.q_goal[j] - p.q0[j]) / 2.0, 1e-12);
  }
}

TEST(FlexibleArmProblem, EvaluationGivesObjectiveAndConstraintsConsistentWithTheRecord) {
  const FlexibleArmProblem problem(coarseSeed());
  const Eigen::VectorXd x = problem.startPoint();
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_GT(eval.objective, 1e-4);
  EXPECT_LT(eval.objective, 0.1);
  const RunRecord rec = problem.record(x);
  ASSERT_TRUE(rec.ok);
  EXPECT_NEAR(rec.metrics.at("objective"), eval.objective, 1e-12);
  EXPECT_NEAR(rec.metrics.at("peak_tip_deflection"), eval.objective, 1e-12);
  EXPECT_EQ(rec.columns.size(), 16u);
  EXPECT_EQ(rec.columns[10], "tau1");
  // Torque peaks on the 10 ms grid never exceed the peaks over the finer output grid.
  const auto names = problem.constraintNames();
  for (int j = 0; j < 3; ++j) {
    const auto it = std::find(names.begin(), names.end(), "tau_peak" + std::to_string(j + 1));
    const double grid_peak = eval.constraints[it - names.begin()];
    EXPECT_LE(grid_peak, rec.metrics.at("peak_abs_tau" + std::to_string(j + 1)) + 1e-12);
    EXPECT_GT(grid_peak, 0.9 * rec.metrics.at("peak_abs_tau" + std::to_string(j + 1)));
  }
  EXPECT_GE(eval.constraints[names.size() - 1], 0.0);  // reachable
}

TEST(FlexibleArmProblem, UnreachableRedundancyIsAViolatedConstraintNotAFailure) {
  const FlexibleArmProblem problem(coarseSeed());
  Eigen::VectorXd x = problem.startPoint();
  x[0] = std::atan2(0.5, -0.3) + std::numbers::pi;  // last link pointing away from the goal
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_LT(eval.constraints[problem.numConstraints() - 1], 0.0);
  EXPECT_GT(maxViolation(problem, x, eval), 0.0);
}

TEST(FlexibleArmProblem, ObjectivesAreSelectable) {
  for (const std::string type : {"rms_tip_deflection", "energy", "duration"}) {
    const FlexibleArmProblem problem(coarseSeed({"objective.type=" + type}));
    NlpEvaluation eval;
    problem.evaluate(problem.startPoint(), false, eval);
    ASSERT_TRUE(eval.ok) << type << ": " << eval.error;
    EXPECT_GT(eval.objective, 0.0) << type;
  }
  const FlexibleArmProblem timed(coarseSeed({"objective.type=duration"}));
  NlpEvaluation eval;
  timed.evaluate(timed.startPoint(), false, eval);
  EXPECT_DOUBLE_EQ(eval.objective, 2.0);
  const FlexibleArmProblem residual(
      coarseSeed({"objective.type=residual_vibration", "objective.settle_time=0.5"}));
  residual.evaluate(residual.startPoint(), false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_GT(eval.objective, 0.0);
  EXPECT_THROW(FlexibleArmProblem(coarseSeed({"objective.type=residual_vibration"})),
               std::invalid_argument);
}

TEST(FlexibleArmProblem, FreeDurationsAndJointGoalsChangeTheVariables) {
  const FlexibleArmProblem free_t(coarseSeed({"trajectory.free_durations=true"}));
  EXPECT_EQ(free_t.numVariables(), 9);
  EXPECT_EQ(free_t.variableNames().back(), "T2");
  const FlexibleArmProblem joint_goal(coarseSeed({"goal={q: [2.0, 0.9, 0.1]}"}));
  EXPECT_EQ(joint_goal.numVariables(), 6);
  EXPECT_EQ(joint_goal.numConstraints(), 21);
}

TEST(FlexibleArmProblem, InitialGuessNamesAreChecked) {
  const FlexibleArmProblem ok(coarseSeed({"initial_guess={goal.phi: 1.9}"}));
  EXPECT_DOUBLE_EQ(ok.startPoint()[0], 1.9);
  const FlexibleArmProblem bad(coarseSeed({"initial_guess={via9.q1: 1.0}"}));
  EXPECT_THROW(bad.startPoint(), std::invalid_argument);
}

// Each solver, on a small budget, must improve on the straight joint-space line and respect
// every limit; SLSQP (the default) must cut the peak deflection by 20 % — the seed's finding
// that the straight line is far from the best.
struct SolverCase {
  std::string label;
  std::vector<std::string> overrides;
  double required_ratio;  ///< end objective < ratio x start objective
};

void PrintTo(const SolverCase& c, std::ostream* os) { *os << c.label; }

class SolverOnSeed : public ::testing::TestWithParam<SolverCase> {};

TEST_P(SolverOnSeed, ImprovesOnTheStraightLineWithinLimits) {
  const FlexibleArmProblem problem(coarseSeed(GetParam().overrides));
  NlpEvaluation start;
  problem.evaluate(problem.startPoint(), false, start);
  ASSERT_TRUE(start.ok);
  ASSERT_EQ(maxViolation(problem, problem.startPoint(), start), 0.0);
  const SolveResult result = solve(problem, problem.spec().optimizer);
  ASSERT_EQ(result.x.size(), 7);
  NlpEvaluation end;
  problem.evaluate(result.x, false, end);
  ASSERT_TRUE(end.ok) << end.error;
  EXPECT_LT(end.objective, GetParam().required_ratio * start.objective) << result.message;
  EXPECT_LE(maxViolation(problem, result.x, end), 1e-5) << result.message;
  EXPECT_NEAR(result.objective, end.objective, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(
    Budgets, SolverOnSeed,
    ::testing::Values(
        SolverCase{"ipopt", {"optimizer.name=ipopt",
                    "optimizer.options={max_iter: 10, fd_threads: 2, fd_step: 1.0e-3, obj_scaling_factor: 100.0}"},
                   1.0},
        SolverCase{"slsqp", {"optimizer.options={maxeval: 60, fd_threads: 2, fd_step: 1.0e-3}"}, 0.8},
        SolverCase{"cobyla", {"optimizer.name=nlopt:LN_COBYLA", "optimizer.options={maxeval: 100}"}, 1.0},
        SolverCase{"ga", {"optimizer.name=ga", "optimizer.options={population: 16, generations: 10}"}, 1.0}),
    [](const ::testing::TestParamInfo<SolverCase>& info) { return info.param.label; });

}  // namespace
}  // namespace flexplan
