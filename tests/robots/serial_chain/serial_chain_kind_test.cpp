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
#include "support/problem_file_errors.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

const std::string kPuma = std::string(FLEXPLAN_TEST_PROBLEMS) + "/puma-point-to-point.yaml";

ProblemFileError loadError(const std::vector<std::string>& sets) { return testing::loadFileError(kPuma, sets); }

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
  EXPECT_EQ(loadError({"simulation.gradient=adjoint"}).key_path, "simulation.gradient");
  // Exact gradients exist in joint space only.
  EXPECT_EQ(loadError({"simulation.gradient=sensitivity", "trajectory.form=task_space"}).key_path,
            "trajectory.form");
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
