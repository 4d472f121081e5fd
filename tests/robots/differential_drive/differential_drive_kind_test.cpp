// The differential_drive robot kind (differential_drive_kind.cpp): its rules and capabilities,
// the checks made at load (planar poses, cylinders only, start clear of obstacles), and the
// inspection verbs against the model.
#include "planning/robots/differential_drive/differential_drive_kind.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "dynamics/differential_drive/differential_drive.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/kinds/inspection.hpp"
#include "planning/kinds/modes.hpp"
#include "support/problem_file_errors.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

const std::string kParking = std::string(FLEXPLAN_TEST_PROBLEMS) + "/diffdrive-parking.yaml";

using testing::loadFileError;

TEST(DifferentialDriveKind, HasInspectionButNoModes) {
  const RobotKind kind = differentialDriveKind();
  EXPECT_EQ(kind.name, "differential_drive");
  EXPECT_TRUE(kind.rules.planar);
  EXPECT_TRUE(kind.rules.start_pose);
  EXPECT_NE(kind.capability<KinematicsCapability>(), nullptr);
  EXPECT_NE(kind.capability<DynamicsCapability>(), nullptr);
  EXPECT_EQ(kind.capability<ModesCapability>(), nullptr);
  const ProblemSpec spec = loadProblemFile(kParking);
  const std::vector<std::string> columns = kind.recordColumns(spec);
  ASSERT_FALSE(columns.empty());
  EXPECT_EQ(columns.front(), "t");
  EXPECT_EQ(columns.back(), "heading");
}

TEST(DifferentialDriveKind, LoadRefusesNonPlanarPosesAndObstaclesOtherThanCircles) {
  EXPECT_EQ(loadFileError(kParking, {"start.pose=[0, 0, 0, 0, 0.1, 0]"}).key_path, "start.pose");
  const ProblemFileError sphere =
      loadFileError(kParking, {"environment.obstacles=[{shape: sphere, center: [1, 1, 0], radius: 0.1}]"});
  EXPECT_EQ(sphere.key_path, "environment.obstacles");
  EXPECT_THAT(sphere.detail, HasSubstr("cylinders"));
  const ProblemFileError inside =
      loadFileError(kParking, {"environment.obstacles=[{shape: cylinder, center: [0, 0, 0], radius: 0.3}]"});
  EXPECT_EQ(inside.key_path, "start.pose");
}

TEST(DifferentialDriveKind, DynamicsReportIsTheModelsInverseDynamics) {
  const ProblemSpec spec = loadProblemFile(kParking);
  const RobotKind kind = differentialDriveKind();  // the capabilities live in the kind
  const auto& dynamics = *kind.capability<DynamicsCapability>();
  DynamicsQuery query;
  query.qd = Eigen::Vector2d(2.0, -1.0);
  query.qdd = Eigen::Vector2d(0.5, 1.5);
  const InspectionReport report = dynamics.dynamics(spec, query);
  const DifferentialDriveModel model(robotSpecAs<DifferentialDriveRobotSpec>(spec, "differential_drive").params);
  const Eigen::Vector2d tau = model.inverseDynamics(*query.qd, *query.qdd);
  EXPECT_TRUE(report.at("tau").value.isApprox(tau, 1e-15));
  // tau = inertial + load (friction) torques, no gravity in the plane.
  EXPECT_TRUE((report.at("inertial").value + report.at("friction").value).isApprox(tau, 1e-12));
  EXPECT_EQ(report.at("gravity").value.norm(), 0.0);
  query.qd.reset();
  EXPECT_THROW(dynamics.dynamics(spec, query), std::invalid_argument);
}

TEST(DifferentialDriveKind, KinematicsReportsTheStartPoseAndRefusesInverseKinematics) {
  const ProblemSpec spec = loadProblemFile(kParking, {"start.pose=[0.5, -0.25, 0.3]"});
  const RobotKind kind = differentialDriveKind();  // the capabilities live in the kind
  const auto& kinematics = *kind.capability<KinematicsCapability>();
  KinematicsQuery query;
  query.q = Eigen::Vector2d(0.0, 0.0);
  const InspectionReport report = kinematics.kinematics(spec, query);
  const Eigen::MatrixXd pose = report.at("pose").value;
  EXPECT_DOUBLE_EQ(pose(0), 0.5);
  EXPECT_DOUBLE_EQ(pose(1), -0.25);
  EXPECT_DOUBLE_EQ(pose(3), 0.3);
  query.pose = Pose6::Zero();
  EXPECT_THROW(kinematics.kinematics(spec, query), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
