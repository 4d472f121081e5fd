// The serial_chain kind's point-to-point problem (serial_chain_problem.cpp) on
// problems/puma-point-to-point.yaml: the start, a pose goal through inverse kinematics, the
// task-space form, a solve around the obstacle, and the exact gradients (fixed and free
// durations, with and without the obstacle, each objective) against central differences.
#include "planning/robots/serial_chain/serial_chain_problem.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/robots/serial_chain/serial_chain_kind.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/trajectory/pose.hpp"
#include "planning/trajectory/sampling.hpp"
#include "support/problem_file_errors.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

const std::string kPuma = std::string(FLEXPLAN_TEST_PROBLEMS) + "/puma-point-to-point.yaml";

ProblemFileError loadError(const std::vector<std::string>& sets) { return testing::loadFileError(kPuma, sets); }

TEST(SerialChainProblem, StartIsTheStraightLineAndTheObstacleBlocksIt) {
  const ProblemSpec spec = loadProblemFile(kPuma);
  const auto problem = makePlanningProblem(spec);
  EXPECT_EQ(problem->numVariables(), 12);
  const RunRecord start = problem->record(problem->startPoint());
  ASSERT_TRUE(start.ok);
  EXPECT_LT(start.metrics.at("clearance1"), 0.0)
      << "the file places the sphere across the straight path";
  // Computed torques replayed through CVODES forward dynamics give the motion back.
  EXPECT_LT(start.metrics.at("replay_error"), 1e-5);
  EXPECT_FALSE(start.planar);
}

TEST(SerialChainProblem, APoseGoalIsReachedThroughTheInverseKinematics) {
  const ProblemSpec joint = loadProblemFile(kPuma);
  const SerialChainModel model(serialChainParams(joint));
  SerialChainData data(model);
  forwardKinematics(model, data, joint.goal.q);
  char pose[256];
  const Eigen::Vector3d abg = zyxFromRotation(data.tool_rotation);
  std::snprintf(pose, sizeof pose, "goal={pose: [%.17g, %.17g, %.17g, %.17g, %.17g, %.17g]}",
                data.tool_position.x(), data.tool_position.y(), data.tool_position.z(), abg[0],
                abg[1], abg[2]);
  const auto by_pose = makePlanningProblem(loadProblemFile(kPuma, {pose}));
  const RunRecord rec = by_pose->record(by_pose->startPoint());
  const Eigen::Index last = rec.table.rows() - 1;
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(rec.table(last, rec.table.cols() - 3 + c), data.tool_position[c],
                1e-9);  // tool_x, tool_y, tool_z
  }
  // Beyond the chain's reach bound: refused when the file is loaded, before any IK.
  EXPECT_EQ(loadError({"goal={pose: [3, 3, 3, 0, 0, 0]}"}).key_path, "goal.pose");
  EXPECT_EQ(
      loadError({"goal={pose: [0.5, 0.2, 0.5, 0, 0, 0], tolerance: {position: 0.01}}"}).key_path,
      "goal.tolerance");
}

TEST(SerialChainProblem, TaskSpaceFormMovesTheToolAlongThePoseTrajectory) {
  const ProblemSpec spec =
      loadProblemFile(kPuma, {"trajectory.form=task_space", "simulation.gradient=finite_difference"});
  const SerialChainProblem problem(spec, {});
  ASSERT_EQ(problem.numVariables(), 12);
  EXPECT_FALSE(problem.providesGradients()) << "the task-space form has no exact gradients";
  EXPECT_EQ(problem.variableNames().front(), "via1.x");
  const Eigen::VectorXd x = problem.startPoint();
  const SerialChainMotion m = problem.sample(x);
  const TaskSpaceTrajectory pose(problem.trajectoryParameters(x));
  SerialChainData data(problem.model());
  TaskSpaceState state;
  for (Eigen::Index k = 0; k < m.q.cols(); k += 10) {
    pose.evaluate(m.times[static_cast<std::size_t>(k)], state);
    forwardKinematics(problem.model(), data, m.q.col(k));
    EXPECT_LT((data.tool_position - state.position).norm(), 1e-9)
        << "t = " << m.times[static_cast<std::size_t>(k)];
    EXPECT_LT((data.tool_rotation - state.rotation).norm(), 1e-9);
    // q̇ maps to the pose trajectory's twist.
    Eigen::MatrixXd J(6, 6);
    toolJacobian(problem.model(), data, m.q.col(k), J);
    Eigen::Matrix<double, 6, 1> twist;
    twist << state.velocity, state.angular_velocity;
    EXPECT_LT((J * m.qd.col(k) - twist).norm(), 1e-8);
  }
  EXPECT_LT((m.q.col(0) - spec.start_q).norm(), 1e-9);
  // The tool arrives at the goal's pose; the joints follow the inverse kinematics continued along
  // the path, which may end on another branch than goal.q (a wrist flip reaches the same pose).
  SerialChainData goal(problem.model());
  forwardKinematics(problem.model(), goal, spec.goal.q);
  forwardKinematics(problem.model(), data, m.q.col(m.q.cols() - 1));
  EXPECT_LT((data.tool_position - goal.tool_position).norm(), 1e-9);
  EXPECT_LT((data.tool_rotation - goal.tool_rotation).norm(), 1e-9);
  const RunRecord rec = problem.record(x);
  EXPECT_LT(rec.metrics.at("replay_error"), 1e-4);
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  EXPECT_TRUE(eval.ok) << eval.error;
}

TEST(SerialChainProblem, TaskSpaceIsRefusedWhereAKindHasNoPoseTrajectory) {
  try {
    loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml",
                    {"trajectory.form=task_space"});
    FAIL() << "the planar arm accepted a task-space form";
  } catch (const ProblemFileError& e) {
    EXPECT_EQ(e.key_path, "trajectory.form");
    EXPECT_THAT(e.detail, HasSubstr("available for: serial_chain"));
  }
}

TEST(SerialChainProblem, SlsqpFindsAFeasibleMotionAroundTheObstacle) {
  const ProblemSpec spec = loadProblemFile(kPuma, {"optimizer.options={maxeval: 150}"});
  const auto problem = makePlanningProblem(spec);
  NlpEvaluation start_eval;
  problem->evaluate(problem->startPoint(), false, start_eval);
  const SolveResult result = solve(*problem, spec.optimizer);
  ASSERT_TRUE(isSuccess(result.status)) << result.message;
  EXPECT_LE(result.max_violation, 1e-6);
  const RunRecord rec = problem->record(result.x);
  EXPECT_GE(rec.metrics.at("clearance1"), -1e-6);
  for (int j = 1; j <= 6; ++j) {
    EXPECT_LE(rec.metrics.at("peak_abs_tau" + std::to_string(j)),
              spec.limits.tau[static_cast<std::size_t>(j - 1)] + 1e-6);
  }
  EXPECT_LT(rec.metrics.at("replay_error"), 1e-5);
}


// ---------------------------------------------------------------------------------------------
// Exact gradients against central differences.

// Central differences of the values, h_i = 1e-6 max(1, |x_i|): the values are algebraic (no
// integrator), so the differences are good to ~1e-9 relative (truncation h², round-off eps/h).
NlpEvaluation centralDifferences(const NlpProblem& problem, const Eigen::VectorXd& x) {
  const int n = problem.numVariables();
  NlpEvaluation d, plus, minus;
  d.gradient.resize(n);
  d.jacobian.resize(problem.numConstraints(), n);
  for (int i = 0; i < n; ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    problem.evaluate(xp, false, plus);
    problem.evaluate(xm, false, minus);
    EXPECT_TRUE(plus.ok && minus.ok) << plus.error << minus.error;
    d.gradient[i] = (plus.objective - minus.objective) / (2 * h);
    d.jacobian.col(i) = (plus.constraints - minus.constraints) / (2 * h);
  }
  return d;
}

// Worst |exact − difference| of one output row relative to its largest entry (a row of exact
// zeros, e.g. an extremum at the fixed start, is compared against 0.1: the differences carry ~5e-9 of round-off there).
double rowError(const Eigen::RowVectorXd& exact, const Eigen::RowVectorXd& numeric) {
  const double scale = std::max(numeric.cwiseAbs().maxCoeff(), 0.1);
  return (exact - numeric).cwiseAbs().maxCoeff() / scale;
}

// Random points around the start: every variable moved by up to 15 % of its span (or 0.15 for
// an unbounded one), durations by up to ±20 %, clipped to the bounds.
std::vector<Eigen::VectorXd> randomPoints(const NlpProblem& problem, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::VectorXd lo = problem.lowerBounds(), hi = problem.upperBounds(), x0 = problem.startPoint();
  const std::vector<std::string> names = problem.variableNames();
  std::vector<Eigen::VectorXd> points;
  for (int p = 0; p < count; ++p) {
    Eigen::VectorXd x = x0;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const bool duration = names[static_cast<std::size_t>(i)].front() == 'T';
      const double span = std::isfinite(hi[i] - lo[i]) ? hi[i] - lo[i] : 1.0;
      x[i] += unit(rng) * (duration ? 0.2 * x0[i] : 0.15 * span);
      x[i] = std::clamp(x[i], lo[i], hi[i]);
    }
    points.push_back(x);
  }
  return points;
}

// Every row of [∇f; ∂g/∂x] within `tolerance` of central differences at each point.
void expectExactGradients(const std::vector<std::string>& sets, int points, double tolerance) {
  const ProblemSpec spec = loadProblemFile(kPuma, sets);
  const SerialChainProblem problem(spec, {});
  ASSERT_TRUE(problem.providesGradients());
  const std::vector<std::string> rows = problem.constraintNames();
  for (const Eigen::VectorXd& x : randomPoints(problem, points, 2024)) {
    NlpEvaluation exact;
    problem.evaluate(x, true, exact);
    ASSERT_TRUE(exact.ok) << exact.error;
    ASSERT_TRUE(exact.has_gradients);
    const NlpEvaluation numeric = centralDifferences(problem, x);
    EXPECT_LT(rowError(exact.gradient.transpose(), numeric.gradient.transpose()), tolerance)
        << "objective " << spec.objective.type << "\nexact   " << exact.gradient.transpose()
        << "\nnumeric " << numeric.gradient.transpose();
    for (Eigen::Index r = 0; r < exact.jacobian.rows(); ++r) {
      EXPECT_LT(rowError(exact.jacobian.row(r), numeric.jacobian.row(r)), tolerance)
          << rows[static_cast<std::size_t>(r)] << "\nexact   " << exact.jacobian.row(r)
          << "\nnumeric " << numeric.jacobian.row(r);
    }
  }
}

TEST(SerialChainProblem, ExactGradientsMatchCentralDifferencesWithFixedDurations) {
  expectExactGradients({}, 4, 1e-6);  // energy, joint/torque limits, clearance to the sphere
  expectExactGradients({"objective.type=peak_torque"}, 2, 1e-6);
  expectExactGradients({"objective.type=duration"}, 1, 1e-6);  // a zero gradient
}

TEST(SerialChainProblem, ExactGradientsMatchCentralDifferencesWithFreeDurations) {
  // Two via points: the durations shift later segments as well as stretch their own.
  for (const char* objective : {"energy", "peak_torque", "duration"}) {
    expectExactGradients({"trajectory.free_durations=true", std::string("objective.type=") + objective}, 3, 1e-6);
  }
  expectExactGradients({"trajectory.free_durations=true", "trajectory.via_points=2",
                        "trajectory.segment_durations=[0.7, 0.6, 0.7]"},
                       3, 1e-6);
}

TEST(SerialChainProblem, ExactGradientsMatchCentralDifferencesWithoutObstacles) {
  expectExactGradients({"environment.obstacles=[]"}, 2, 1e-6);
  expectExactGradients({"environment.obstacles=[]", "trajectory.free_durations=true"}, 2, 1e-6);
}

TEST(SerialChainProblem, ExactGradientsAtTheSolvedMotion) {
  // The optimum: active torque, velocity and clearance rows, the hardest place for a derivative.
  const ProblemSpec spec = loadProblemFile(kPuma);
  const SerialChainProblem problem(spec, {});
  const SolveResult result = solve(problem, spec.optimizer);
  ASSERT_TRUE(isSuccess(result.status)) << result.message;
  NlpEvaluation exact;
  problem.evaluate(result.x, true, exact);
  ASSERT_TRUE(exact.ok) << exact.error;
  const NlpEvaluation numeric = centralDifferences(problem, result.x);
  EXPECT_LT(rowError(exact.gradient.transpose(), numeric.gradient.transpose()), 1e-6);
  for (Eigen::Index r = 0; r < exact.jacobian.rows(); ++r)
    EXPECT_LT(rowError(exact.jacobian.row(r), numeric.jacobian.row(r)), 1e-6) << problem.constraintNames()[r];
}

TEST(SerialChainProblem, ValuesDoNotDependOnTheGradientMode) {
  const SerialChainProblem exact(loadProblemFile(kPuma), {});
  const SerialChainProblem differenced(loadProblemFile(kPuma, {"simulation.gradient=finite_difference"}), {});
  EXPECT_TRUE(exact.providesGradients());
  EXPECT_FALSE(differenced.providesGradients());
  for (const Eigen::VectorXd& x : randomPoints(exact, 3, 7)) {
    NlpEvaluation a, b;
    exact.evaluate(x, true, a);
    differenced.evaluate(x, true, b);  // values only: the solvers difference them
    ASSERT_TRUE(a.ok && b.ok) << a.error << b.error;
    EXPECT_FALSE(b.has_gradients);
    EXPECT_NEAR(a.objective, b.objective, 1e-12 * std::abs(b.objective));
    EXPECT_LT((a.constraints - b.constraints).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(SerialChainProblem, FreeDurationsSampleTheStartGridStretched) {
  const SerialChainProblem problem(loadProblemFile(kPuma, {"trajectory.free_durations=true"}), {});
  Eigen::VectorXd x = problem.startPoint();
  const std::vector<double> uniform = uniformTimes(2.0, 0.01);
  const SerialChainMotion start = problem.sample(x);
  ASSERT_EQ(start.times.size(), uniform.size());
  for (std::size_t k = 0; k < uniform.size(); ++k) EXPECT_NEAR(start.times[k], uniform[k], 1e-15);
  x.tail(2) << 1.3, 1.2;  // T = 2.5 s: as many samples, 1.25 times as far apart
  const SerialChainMotion stretched = problem.sample(x);
  ASSERT_EQ(stretched.times.size(), uniform.size());
  EXPECT_EQ(stretched.times.back(), 2.5);
  EXPECT_NEAR(stretched.times[1], 0.0125, 1e-15);
}

TEST(SerialChainProblem, SensitivityGradientsAreRefusedWithTheTaskSpaceForm) {
  const ProblemFileError e = loadError({"trajectory.form=task_space", "simulation.gradient=sensitivity"});
  EXPECT_EQ(e.key_path, "trajectory.form");
  EXPECT_THAT(e.detail, HasSubstr("simulation.gradient: finite_difference"));
}

}  // namespace
}  // namespace flexplan
