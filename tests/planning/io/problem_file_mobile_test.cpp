// The problem loader on differential-drive documents: the named parking file, the mobile
// defaults of a minimal document, and the errors of its keys (the arm's side, and the keys a
// mobile robot refuses on an arm: problem_file_test.cpp).
#include "planning/io/problem_file.hpp"
#include "planning/io/problem_search.hpp"

#include <numbers>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planning/robots/differential_drive/differential_drive_kind.hpp"
#include "support/problem_file_errors.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;
using flexplan::testing::loadError;

const std::string kDifferentialDriveFile = std::string(FLEXPLAN_TEST_PROBLEMS) + "/diffdrive-parking.yaml";

// A minimal differential-drive document: everything optional left out.
const std::string kMinimalDrive =
    "name: d\n"
    "robot: {type: differential_drive, body_mass: 0.9, body_radius: 0.07, wheel_mass: 0.03,\n"
    "        wheel_radius: 0.033, wheel_separation: 0.16}\n"
    "start: {pose: [0.5, -0.5, 0.1]}\n"
    "goal: {pose: [1, 1, pi]}\n";

TEST(ProblemFile, DifferentialDriveParkingFileLoads) {
  const ProblemSpec spec = loadProblemFile(kDifferentialDriveFile);
  const auto& robot = robotSpecAs<DifferentialDriveRobotSpec>(spec, "differential_drive");
  EXPECT_EQ(robot.joints(), 2);
  EXPECT_DOUBLE_EQ(robot.params.wheel_radius, 0.033);
  EXPECT_DOUBLE_EQ(robot.params.wheel_separation, 0.160);
  EXPECT_DOUBLE_EQ(robot.params.rolling_smoothing, 0.05);
  EXPECT_FALSE(robot.params.decoupled);
  EXPECT_EQ(spec.start_q, Eigen::Vector2d::Zero());
  EXPECT_EQ(planarPose(spec.start_pose), Eigen::Vector3d::Zero());
  ASSERT_EQ(spec.goal.kind, GoalSpec::Kind::Pose);
  EXPECT_DOUBLE_EQ(spec.goal.pose[3], std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(spec.goal.position_tolerance, 0.02);
  EXPECT_DOUBLE_EQ(spec.goal.heading_tolerance, 0.05);
  ASSERT_EQ(spec.environment.obstacles.size(), 2u);
  EXPECT_DOUBLE_EQ(spec.environment.obstacles[1].center.x(), 1.4);
  ASSERT_TRUE(spec.environment.workspace.has_value());
  EXPECT_DOUBLE_EQ((*spec.environment.workspace)[3], 1.5);
  EXPECT_DOUBLE_EQ(spec.environment.clearance, 0.02);
  EXPECT_FALSE(spec.environment.robot_radius.has_value());
  EXPECT_EQ(spec.objective.type, "energy");
  EXPECT_DOUBLE_EQ(spec.objective.scale, 1000.0);
  ASSERT_EQ(spec.limits.qd.size(), 2u);
  EXPECT_DOUBLE_EQ(spec.limits.qd[1].second, 6.67);
  EXPECT_EQ(spec.limits.tau, (std::vector<double>{0.06, 0.06}));
  const auto shipped = listProblems({FLEXPLAN_TEST_PROBLEMS});
  EXPECT_NE(std::find(shipped.begin(), shipped.end(), "diffdrive-parking"), shipped.end());
}

TEST(ProblemFile, DifferentialDriveMinimalDocumentGetsMobileDefaults) {
  const ProblemSpec spec = loadProblemText(kMinimalDrive, "d.yaml");
  EXPECT_EQ(spec.start_q, Eigen::Vector2d::Zero());
  EXPECT_EQ(planarPose(spec.start_pose), Eigen::Vector3d(0.5, -0.5, 0.1));
  EXPECT_DOUBLE_EQ(spec.goal.pose[3], std::numbers::pi);
  EXPECT_DOUBLE_EQ(spec.goal.position_tolerance, 0.02);
  EXPECT_DOUBLE_EQ(spec.goal.heading_tolerance, 0.05);
  EXPECT_TRUE(spec.environment.empty());
  EXPECT_EQ(spec.objective.type, "energy");
  EXPECT_DOUBLE_EQ(spec.objective.scale, 1.0);
  const auto& p = robotSpecAs<DifferentialDriveRobotSpec>(spec, "differential_drive").params;
  EXPECT_DOUBLE_EQ(p.viscous_friction, 0.0);
  EXPECT_DOUBLE_EQ(p.rolling_resistance, 0.0);

  const ProblemSpec full = loadProblemText(
      kMinimalDrive +
          "environment:\n  obstacles: [{center: [1, 0], radius: 0.2}]\n  robot_radius: 0.1\n"
          "objective: {type: path_length}\n",
      "d.yaml", {"goal.tolerance.heading=0.1", "start.q=[1, 2]"});
  EXPECT_DOUBLE_EQ(full.goal.heading_tolerance, 0.1);
  EXPECT_EQ(full.start_q, Eigen::Vector2d(1, 2));
  EXPECT_EQ(full.environment.robot_radius, 0.1);
  EXPECT_EQ(full.objective.type, "path_length");
}

TEST(ProblemFile, DifferentialDriveKeysAreCheckedWithPathAndLine) {
  const auto missing = loadError(
      "name: d\nrobot: {type: differential_drive, body_mass: 1, body_radius: 0.07,\n"
      "        wheel_radius: 0.033, wheel_separation: 0.16}\nstart: {}\ngoal: {pose: [1, 1, 0]}\n");
  EXPECT_EQ(missing.key_path, "robot.wheel_mass");
  EXPECT_THAT(missing.detail, HasSubstr("missing required key"));

  const auto validated = loadError(kMinimalDrive, {"robot.wheel_mass=0", "robot.body_radius=0"});
  EXPECT_THAT(validated.detail, HasSubstr("wheel_mass or body_radius"));

  const auto pose_size = loadError(kMinimalDrive, {"goal.pose=[1, 2]"});
  EXPECT_EQ(pose_size.key_path, "goal.pose");
  EXPECT_THAT(pose_size.detail, HasSubstr("x, y, heading"));

  const auto joint_goal = loadError(kMinimalDrive, {"goal.q=[1, 1]"});
  EXPECT_EQ(joint_goal.key_path, "goal.q");
  EXPECT_THAT(joint_goal.detail, HasSubstr("not available for robot.type differential_drive"));

  std::string no_goal_pose = kMinimalDrive;
  no_goal_pose.replace(no_goal_pose.find("goal: {pose: [1, 1, pi]}"), 24, "goal: {tolerance: {position: 0.1}}");
  EXPECT_EQ(loadError(no_goal_pose).key_path, "goal.pose");

  const auto workspace = loadError(kMinimalDrive + "environment: {workspace: [1, 0, 0, 1]}\n");
  EXPECT_EQ(workspace.key_path, "environment.workspace");
  EXPECT_EQ(workspace.line, 6);
  EXPECT_THAT(workspace.detail, HasSubstr("xmin < xmax"));

  const auto radius = loadError(kMinimalDrive + "environment: {obstacles: [{center: [1, 0]}]}\n");
  EXPECT_EQ(radius.key_path, "environment.obstacles[0].radius");

  const auto tip = loadError(kMinimalDrive + "objective: {type: peak_tip_deflection}\n");
  EXPECT_EQ(tip.key_path, "objective.type");
  EXPECT_THAT(tip.detail, HasSubstr("energy | duration | path_length | peak_torque"));

  const auto window = loadError(kMinimalDrive + "objective: {window: [0, 1]}\n");
  EXPECT_EQ(window.key_path, "objective.window");
}

// The B-spline's shape keys are the arm's: another kind's trajectory table does not take them.
TEST(ProblemFile, DifferentialDriveRefusesTheBSplineKeys) {
  for (const std::string key : {"degree", "control_points"}) {
    const auto drive = loadError(kMinimalDrive + "trajectory: {" + key + ": 6}\n");
    EXPECT_EQ(drive.key_path, "trajectory." + key);
    EXPECT_THAT(drive.detail, HasSubstr("available for: planar_flexible_chain"));
  }
  const auto form = loadError(kMinimalDrive + "trajectory: {form: bspline}\n");
  EXPECT_EQ(form.key_path, "trajectory.form");
  EXPECT_THAT(form.detail, HasSubstr("available for: planar_flexible_chain"));
}

// Weighted objective terms are the arm's (ProblemFile.ObjectiveTermsAreWeightedAndChecked).
TEST(ProblemFile, DifferentialDriveRefusesWeightedObjectiveTerms) {
  const auto drive = loadError(kMinimalDrive + "objective: {terms: [{type: energy}]}\n");
  EXPECT_EQ(drive.key_path, "objective.terms");
  EXPECT_THAT(drive.detail, HasSubstr("available for: planar_flexible_chain"));
}

}  // namespace
}  // namespace flexplan
