#include "planning/robots/differential_drive/differential_drive_problem.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan {
namespace {

using ::testing::ElementsAre;

const std::string kFile = std::string(FLEXPLAN_TEST_PROBLEMS) + "/diffdrive-parking.yaml";

std::unique_ptr<PlanningProblem> parking(const std::vector<std::string>& sets = {}) {
  return makePlanningProblem(loadProblemFile(kFile, sets));
}

int column(const RunRecord& rec, const std::string& name) {
  const auto it = std::find(rec.columns.begin(), rec.columns.end(), name);
  return it == rec.columns.end() ? -1 : static_cast<int>(it - rec.columns.begin());
}

TEST(DifferentialDriveProblem, BuildsFromTheParkingFileWithFiniteBounds) {
  const auto problem = parking();
  const auto* drive = dynamic_cast<const DifferentialDriveProblem*>(problem.get());
  ASSERT_NE(drive, nullptr);
  EXPECT_EQ(problem->numVariables(), 10);  // 2 vias x (2 q + 2 qd) + 2 final wheel angles
  EXPECT_EQ(problem->variableNames().front(), "via1.q1");
  EXPECT_EQ(problem->variableNames().back(), "goal.q2");
  EXPECT_TRUE(problem->lowerBounds().allFinite());
  EXPECT_TRUE(problem->upperBounds().allFinite());
  EXPECT_THAT(problem->constraintNames(),
              ElementsAre("qd_max1", "qd_min1", "qd_max2", "qd_min2", "tau_peak1", "tau_peak2",
                          "goal_distance", "goal_heading", "clearance1", "clearance2",
                          "workspace_xmin", "workspace_xmax", "workspace_ymin", "workspace_ymax"));
  EXPECT_DOUBLE_EQ(drive->footprintRadius(), 0.08);  // the wheels stick out of the 0.07 m body
}

TEST(DifferentialDriveProblem, StartPointEvaluatesAndArrivesAtTheGoal) {
  const auto problem = parking();
  const Eigen::VectorXd x0 = problem->startPoint();
  NlpEvaluation eval;
  problem->evaluate(x0, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_GT(eval.objective, 0.0);
  const RunRecord rec = problem->record(x0);
  ASSERT_TRUE(rec.ok) << rec.message;
  EXPECT_THAT(rec.columns, ElementsAre("t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau1",
                                       "tau2", "x", "y", "heading"));
  // The start is refined to arrive (it does not know the obstacles).
  EXPECT_LT(rec.metrics.at("goal_distance"), 0.1 * 0.02);
  EXPECT_LT(std::abs(rec.metrics.at("goal_heading_error")), 0.1 * 0.05);
  EXPECT_DOUBLE_EQ(rec.metrics.at("objective"), eval.objective);
  EXPECT_EQ(rec.obstacles.size(), 2u);
  EXPECT_EQ(rec.targets.size(), 2u);
  EXPECT_GE(rec.frames.size(), 5u);
  EXPECT_EQ(rec.column_limits.at("qd1").second, 6.67);
  EXPECT_EQ(rec.column_limits.at("tau2").first, -0.06);
  // At rest at both ends; the table's first row is the start pose.
  EXPECT_NEAR(rec.table(0, column(rec, "qd1")), 0.0, 1e-12);
  EXPECT_NEAR(rec.table(rec.table.rows() - 1, column(rec, "qd2")), 0.0, 1e-9);
  EXPECT_NEAR(rec.table(0, column(rec, "x")), 0.0, 1e-15);
}

TEST(DifferentialDriveProblem, ConstantWheelSpeedsDriveTheAnalyticCircle) {
  const DifferentialDriveModel model(DifferentialDriveParams::turtlebot3Burger());
  const double r = 0.033, L = 0.160;
  const Eigen::Vector2d qd(6.0, 4.0);  // right faster: a left turn
  const double R = (L / 2) * (qd[0] + qd[1]) / (qd[0] - qd[1]);
  const double omega = r * (qd[0] - qd[1]) / L;
  std::vector<double> times;
  for (int k = 0; k <= 40; ++k) times.push_back(0.5 * k);
  IntegratorOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  const IntegrationResult res = integrateDifferentialDrivePose(
      model, Eigen::Vector3d::Zero(), [&](double) { return qd; }, times, options);
  ASSERT_TRUE(res.ok()) << res.message;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double t = times[k];
    const Eigen::Vector3d p = res.states.col(static_cast<Eigen::Index>(k));
    EXPECT_NEAR(p[0], R * std::sin(omega * t), 1e-7) << t;
    EXPECT_NEAR(p[1], R * (1 - std::cos(omega * t)), 1e-7) << t;
    EXPECT_NEAR(p[2], omega * t, 1e-9) << t;
    EXPECT_NEAR((p.head<2>() - Eigen::Vector2d(0, R)).norm(), R, 1e-7) << t;
  }
  EXPECT_NEAR(R, model.turningRadius(qd), 1e-12);
}

TEST(DifferentialDriveProblem, ObjectivesAreTheRecordedMetrics) {
  for (const char* type : {"path_length", "peak_torque"}) {
    const auto problem = parking({std::string("objective.type=") + type, "objective.scale=1"});
    const Eigen::VectorXd x0 = problem->startPoint();
    NlpEvaluation eval;
    problem->evaluate(x0, false, eval);
    ASSERT_TRUE(eval.ok) << eval.error;
    const RunRecord rec = problem->record(x0);
    const double expected = std::string(type) == "path_length"
                                ? rec.metrics.at("path_length")
                                : std::max(rec.metrics.at("peak_abs_tau1"), rec.metrics.at("peak_abs_tau2"));
    EXPECT_NEAR(eval.objective, expected, 1e-12) << type;
  }
  // The straight-line distance bounds the path length from below.
  const RunRecord rec = parking()->record(parking()->startPoint());
  EXPECT_GT(rec.metrics.at("path_length"), std::sqrt(5.0));
  // duration needs free durations; then the durations are variables.
  EXPECT_THROW(parking({"objective.type=duration"}), std::invalid_argument);
  const auto timed = parking({"objective.type=duration", "trajectory.free_durations=true",
                              "trajectory.duration_bounds=[1, 15]"});
  EXPECT_EQ(timed->numVariables(), 13);
  EXPECT_EQ(timed->variableNames().back(), "T3");
}

TEST(DifferentialDriveProblem, ArmsRejectAnEnvironment) {
  ProblemSpec spec = loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml");
  ObstacleSpec disc;
  disc.center = Eigen::Vector3d(0.3, 0.3, 0.0);
  disc.radius = 0.05;
  spec.environment.obstacles.push_back(disc);
  EXPECT_THROW(makePlanningProblem(spec), std::invalid_argument);
}

// ---- solved: goal reached, obstacles cleared, limits held ------------------------------------

void expectValidPlan(const PlanningProblem& problem, const SolveResult& result) {
  ASSERT_TRUE(isSuccess(result.status)) << toString(result.status) << ": " << result.message;
  const RunRecord rec = problem.record(result.x);
  ASSERT_TRUE(rec.ok) << rec.message;
  const ProblemSpec& spec = problem.spec();
  const Eigen::Index last = rec.table.rows() - 1;
  const Eigen::Vector2d end(rec.table(last, column(rec, "x")), rec.table(last, column(rec, "y")));
  EXPECT_LE((end - spec.goal.pose.head<2>()).norm(), spec.goal.position_tolerance + 1e-6);
  const double heading = rec.table(last, column(rec, "heading"));
  EXPECT_LE(std::abs(std::remainder(heading - spec.goal.pose[3], 2 * std::numbers::pi)),
            spec.goal.heading_tolerance + 1e-6);
  const double footprint = dynamic_cast<const DifferentialDriveProblem&>(problem).footprintRadius();
  for (const ObstacleSpec& o : spec.environment.obstacles) {
    double d = 1e9;
    for (Eigen::Index k = 0; k <= last; ++k) {
      d = std::min(d, (Eigen::Vector2d(rec.table(k, column(rec, "x")), rec.table(k, column(rec, "y"))) -
                       o.center.head<2>()).norm());
    }
    EXPECT_GE(d, o.radius + footprint + spec.environment.clearance - 1e-5);
  }
  for (const char* c : {"qd1", "qd2"}) {
    EXPECT_LE(rec.table.col(column(rec, c)).cwiseAbs().maxCoeff(), 6.67 + 1e-6) << c;
  }
  for (const char* c : {"tau1", "tau2"}) {
    EXPECT_LE(rec.table.col(column(rec, c)).cwiseAbs().maxCoeff(), 0.06 + 1e-9) << c;
  }
  const auto& w = *spec.environment.workspace;
  EXPECT_GE(rec.table.col(column(rec, "x")).minCoeff(), w[0] + footprint);
  EXPECT_LE(rec.table.col(column(rec, "y")).maxCoeff(), w[3] - footprint);
  EXPECT_LE(result.max_violation, spec.optimizer.max_violation);
}

TEST(DifferentialDriveProblem, IpoptFindsAFeasibleCollisionFreePlan) {
  const auto problem = parking();
  const SolveResult result = solve(*problem, problem->spec().optimizer);
  expectValidPlan(*problem, result);
  // Better than the start (which grazes obstacle 1).
  NlpEvaluation start;
  problem->evaluate(problem->startPoint(), false, start);
  EXPECT_LT(result.objective, start.objective);
}

TEST(DifferentialDriveProblem, NloptSlsqpFindsAFeasibleCollisionFreePlan) {
  const auto problem = parking({"optimizer.name=nlopt:LD_SLSQP", "optimizer.options={maxeval: 3000}"});
  const SolveResult result = solve(*problem, problem->spec().optimizer);
  expectValidPlan(*problem, result);
}

TEST(DifferentialDriveProblem, GaWithASmallBudgetFindsAFeasibleCollisionFreePlan) {
  const auto problem = parking(
      {"optimizer.name=ga",
       "optimizer.options={population: 40, generations: 60, mutation: gaussian, gaussian_sigma: 0.002}"});
  const SolveResult result = solve(*problem, problem->spec().optimizer);
  expectValidPlan(*problem, result);
}

}  // namespace
}  // namespace flexplan
