// The serial_chain robot kind on the planning side: its robot section, inverse kinematics, the
// inspection verbs and the point-to-point problem of problems/puma-point-to-point.yaml.
#include "planning/robots/serial_chain/serial_chain_kind.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "planning/io/problem_file.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/robots/serial_chain/serial_chain_problem.hpp"
#include "planning/trajectory/pose.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/kinds/inspection.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

const std::string kPuma = std::string(FLEXPLAN_TEST_PROBLEMS) + "/puma-point-to-point.yaml";

ProblemFileError loadError(const std::vector<std::string>& sets) {
  try {
    loadProblemFile(kPuma, sets);
  } catch (const ProblemFileError& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return ProblemFileError("", 0, 0, "", "");
}

TEST(SerialChainKind, ReadsTheDhTableOfTheProblemFile) {
  const ProblemSpec spec = loadProblemFile(kPuma);
  const SerialChainParams& p = serialChainParams(spec);
  ASSERT_EQ(p.jointCount(), 6);
  EXPECT_EQ(p.convention, SerialChainParams::Convention::Standard);
  EXPECT_DOUBLE_EQ(p.joints[1].a, 0.4318);
  EXPECT_DOUBLE_EQ(p.joints[2].alpha, -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(p.joints[1].mass, 17.4);
  EXPECT_DOUBLE_EQ(p.joints[1].com.x(), -0.3638);
  EXPECT_DOUBLE_EQ(p.joints[1].inertia[2], 0.539);
  EXPECT_DOUBLE_EQ(p.joints[0].viscous, 0.5);
  EXPECT_DOUBLE_EQ(p.tool_position.z(), 0.1);
  EXPECT_EQ(spec.environment.obstacles.front().shape, ObstacleSpec::Shape::Sphere);
}

TEST(SerialChainKind, BadRobotSectionsNameTheKey) {
  EXPECT_EQ(loadError({"robot.convention=craig"}).key_path, "robot.convention");
  EXPECT_EQ(loadError({"robot.joints[0].type=spherical"}).key_path, "robot.joints[0].type");
  const auto inertia = loadError({"robot.joints[1].inertia=[1, 2, 3]"});
  EXPECT_EQ(inertia.key_path, "robot.joints[1].inertia");
  EXPECT_THAT(inertia.detail, HasSubstr("ixx, iyy, izz, ixy, ixz, iyz"));
  const auto mass = loadError({"robot.joints[2].mass=-1"});
  EXPECT_EQ(mass.key_path, "robot.joints[2].mass");
  EXPECT_EQ(loadError({"robot.joints[0].friction.dry=1"}).key_path, "robot.joints[0].friction.dry");
  const auto window = loadError({"objective.window=[0, 1]"});
  EXPECT_EQ(window.key_path, "objective.window");
  EXPECT_THAT(window.detail, HasSubstr("not available for robot.type serial_chain"));
  EXPECT_EQ(loadError({"objective.type=peak_tip_deflection"}).key_path, "objective.type");
  EXPECT_EQ(loadError({"simulation.gradient=sensitivity"}).key_path, "simulation.gradient");
}

TEST(SerialChainKind, InverseKinematicsRecoversRandomPostures) {
  const SerialChainModel model(serialChainParams(loadProblemFile(kPuma)));
  SerialChainData data(model);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-1.0, 1.0), nudge(-0.2, 0.2);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q[j] = angle(rng);
    q[4] += 0.6;  // away from the wrist singularity q5 = 0
    forwardKinematics(model, data, q);
    Pose6 pose;
    pose << data.tool_position, zyxFromRotation(data.tool_rotation);
    Eigen::VectorXd guess = q;
    for (int j = 0; j < 6; ++j) guess[j] += nudge(rng);
    const SerialChainIkResult ik = serialChainInverseKinematics(model, pose, guess);
    ASSERT_TRUE(ik.converged) << "trial " << trial;
    forwardKinematics(model, data, ik.q);
    EXPECT_LT((data.tool_position - pose.head<3>()).norm(), 1e-9);
    EXPECT_LT((data.tool_rotation - rotationFromZYX(pose.tail<3>())).norm(), 1e-9);
  }
}

TEST(SerialChainKind, KinematicsReportHasPoseJacobianAndMassMatrix) {
  const ProblemSpec spec = loadProblemFile(kPuma);
  const RobotKind& kind = robotKind("serial_chain");
  KinematicsQuery query;
  query.q = spec.start_q;
  const InspectionReport fk = kind.capability<KinematicsCapability>()->kinematics(spec, query);
  EXPECT_EQ(fk.at("jacobian").value.rows(), 6);
  EXPECT_EQ(fk.at("jacobian").value.cols(), 6);
  EXPECT_EQ(fk.at("mass_matrix").value.rows(), 6);
  const Eigen::MatrixXd pose = fk.at("pose").value;
  // The inverse from that pose gives the same posture's tool pose back.
  KinematicsQuery inverse;
  inverse.pose = Pose6(pose);
  const InspectionReport ik = kind.capability<KinematicsCapability>()->kinematics(spec, inverse);
  EXPECT_LT((ik.at("pose").value - pose).norm(), 1e-9);
}

TEST(SerialChainKind, DynamicsSplitsIntoInertialGravityAndFriction) {
  const ProblemSpec spec = loadProblemFile(kPuma);
  DynamicsQuery query;
  query.q = spec.start_q;
  query.qd = Eigen::VectorXd::Constant(6, 0.3);
  query.qdd = Eigen::VectorXd::Constant(6, -0.5);
  const InspectionReport r = robotKind("serial_chain").capability<DynamicsCapability>()->dynamics(spec, query);
  const Eigen::MatrixXd sum =
      r.at("inertial").value + r.at("gravity").value + r.at("friction").value;
  EXPECT_LT((r.at("tau").value - sum).norm(), 1e-9);
  EXPECT_GT(r.at("gravity").value.norm(), 1.0);  // the PUMA holds its arm against gravity
  EXPECT_NEAR(r.at("friction").value(0), 0.5 * 0.3,
              1e-3);  // viscous 0.5 N m s/rad (tanh ≈ 1 term is 0)
}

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
TEST(SerialChainKind, AGoalBeyondTheReachBoundIsRefusedAtLoad) {
  // The PUMA's DH offsets and tool sum to under 1.5 m: a goal 3 m out cannot be reached, and the
  // loader says so (before, only the solve's inverse kinematics found it).
  const auto far = loadError({"goal={pose: [3, 0, 0.5, 0, 0, 0]}"});
  EXPECT_EQ(far.key_path, "goal.pose");
  EXPECT_THAT(far.detail, HasSubstr("out of reach"));
  EXPECT_THAT(far.detail, HasSubstr("reaches at most"));
  // A reachable goal pose still loads.
  EXPECT_NO_THROW(loadProblemFile(kPuma, {"goal={pose: [0.5, 0.2, 0.5, 0, 0, 0]}"}));
}

TEST(SerialChainKind, AStartOrGoalToolPointInsideAnObstacleIsRefusedAtLoad) {
  // A sphere around the start posture's tool point.
  const ProblemSpec spec = loadProblemFile(kPuma);
  const SerialChainModel model(serialChainParams(spec));
  SerialChainData data(model);
  forwardKinematics(model, data, spec.start_q);
  const Eigen::Vector3d start = data.tool_position;
  const std::string at_start = "environment.obstacles[0].center=[" + std::to_string(start.x()) +
                               ", " + std::to_string(start.y()) + ", " + std::to_string(start.z()) +
                               "]";
  const auto inside = loadError({at_start});
  EXPECT_EQ(inside.key_path, "start.q");
  EXPECT_THAT(inside.detail, HasSubstr("inside obstacle 1"));
  // The same for the joint goal's tool point, and for a goal pose.
  forwardKinematics(model, data, spec.goal.q);
  const Eigen::Vector3d goal = data.tool_position;
  const auto at_goal =
      loadError({"environment.obstacles[0].center=[" + std::to_string(goal.x()) + ", " +
                 std::to_string(goal.y()) + ", " + std::to_string(goal.z()) + "]"});
  EXPECT_EQ(at_goal.key_path, "goal.q");
  const auto pose = loadError({"goal={pose: [0.55, 0.30, 0.78, 0, 0, 0]}"});
  EXPECT_EQ(pose.key_path, "goal.pose");
  EXPECT_THAT(pose.detail, HasSubstr("inside obstacle 1"));
}

}  // namespace flexplan
