// The serial_chain kind's point-to-point problem (serial_chain_problem.cpp) on
// problems/puma-point-to-point.yaml: the start, a pose goal through inverse kinematics, the
// task-space form, and a solve around the obstacle.
#include "planning/robots/serial_chain/serial_chain_problem.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "planning/io/problem_file.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/robots/serial_chain/serial_chain_kind.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/trajectory/pose.hpp"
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
  const ProblemSpec spec = loadProblemFile(kPuma, {"trajectory.form=task_space"});
  const SerialChainProblem problem(spec, {});
  ASSERT_EQ(problem.numVariables(), 12);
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

}  // namespace
}  // namespace flexplan
