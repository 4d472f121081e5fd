// The gough_stewart robot kind on the planning side: its robot section, the inspection verbs.
#include "planning/robots/gough_stewart/gough_stewart_kind.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "planning/io/problem_file.hpp"
#include "planning/trajectory/pose.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/kinds/inspection.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

const std::string kCircle = std::string(FLEXPLAN_TEST_PROBLEMS) + "/palida-circle.yaml";
const std::string kPointToPoint =
    std::string(FLEXPLAN_TEST_PROBLEMS) + "/palida-point-to-point.yaml";

ProblemFileError loadError(const std::string& file, const std::vector<std::string>& sets) {
  try {
    loadProblemFile(file, sets);
  } catch (const ProblemFileError& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return ProblemFileError("", 0, 0, "", "");
}

TEST(GoughStewartKind, ProblemFilesHoldTheReconstructedGoughStewart) {
  const GoughStewartParams expected = GoughStewartParams::palidaReconstruction();
  for (const std::string& file : {kCircle, kPointToPoint}) {
    const GoughStewartParams& p = goughStewartSpec(loadProblemFile(file)).params;
    for (int j = 0; j < 6; ++j) {
      const auto& a = p.legs[static_cast<std::size_t>(j)];
      const auto& b = expected.legs[static_cast<std::size_t>(j)];
      EXPECT_LT((a.base_point - b.base_point).norm(), 1e-15) << file << " leg " << j;
      EXPECT_LT((a.platform_point - b.platform_point).norm(), 1e-15);
      EXPECT_NEAR(std::remainder(a.frame_angle - b.frame_angle, 2.0 * std::numbers::pi), 0.0,
                  1e-15);
      EXPECT_EQ(a.stator.com, b.stator.com);
      EXPECT_EQ(a.slider.com, b.slider.com);
      EXPECT_EQ(a.stator.inertia, b.stator.inertia);
      EXPECT_EQ(a.slider.inertia, b.slider.inertia);
      EXPECT_EQ(a.ring.mass, b.ring.mass);
      EXPECT_EQ(a.friction.length_viscous, b.friction.length_viscous);
      EXPECT_EQ(a.friction.beta_dry, b.friction.beta_dry);
    }
    EXPECT_EQ(p.platform.mass, expected.platform.mass);
    EXPECT_NEAR(goughStewartSpec(loadProblemFile(file)).cardan_limit,
                35.0 * std::numbers::pi / 180.0, 1e-15);
  }
}

TEST(GoughStewartKind, BadRobotSectionsNameTheKey) {
  const auto angles = loadError(kCircle, {"robot.base.angles=[0, 1, 2]"});
  EXPECT_EQ(angles.key_path, "robot.base.angles");
  EXPECT_THAT(angles.detail, HasSubstr("one angle per leg"));
  EXPECT_EQ(loadError(kCircle, {"robot.stator.mass=-1"}).key_path, "robot.stator.mass");
  EXPECT_EQ(loadError(kCircle, {"robot.leg_frames=tilted"}).key_path, "robot.leg_frames");
  EXPECT_EQ(loadError(kCircle, {"robot.max_condition=0.5"}).key_path, "robot.max_condition");
  EXPECT_EQ(loadError(kCircle, {"start.pose=[0, 0, 0.6, 0, 0, 0]"}).key_path, "start.pose");
  EXPECT_THAT(loadError(kPointToPoint, {"robot.base.points=[[0, 0, 0]]"}).key_path,
              HasSubstr("robot.base."));
}

TEST(GoughStewartKind, KinematicsReportsLegsInverseJacobianAndCondition) {
  const ProblemSpec spec = loadProblemFile(kPointToPoint);
  const RobotKind& kind = robotKind("gough_stewart");
  KinematicsQuery query;
  query.pose = Pose6::Zero();
  *query.pose << 0.0, 0.0, 0.6, 0.0, 0.0, 0.0;
  const InspectionReport report = kind.capability<KinematicsCapability>()->kinematics(spec, query);
  const Eigen::MatrixXd lengths = report.at("leg_lengths").value;
  ASSERT_EQ(lengths.size(), 6);
  for (int j = 1; j < 6; ++j) EXPECT_NEAR(lengths(j), lengths(0), 1e-14);
  EXPECT_EQ(report.at("alpha").value.size(), 6);
  EXPECT_EQ(report.at("beta").value.size(), 6);
  const Eigen::MatrixXd inverse_jacobian = report.at("inverse_jacobian").value;
  ASSERT_EQ(inverse_jacobian.rows(), 6);
  EXPECT_NEAR(inverse_jacobian.row(0).head<3>().norm(), 1.0, 1e-14);  // u_1
  EXPECT_GT(report.at("condition_number").value(0, 0), 1.0);
  // Leg lengths → pose by forward kinematics from start.pose.
  KinematicsQuery fk;
  fk.q = Eigen::VectorXd(lengths);
  const InspectionReport back = kind.capability<KinematicsCapability>()->kinematics(spec, fk);
  EXPECT_LT((back.at("pose").value - Eigen::MatrixXd(*query.pose)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(GoughStewartKind, DynamicsSplitsForcesAndGivesTheRegressor) {
  const ProblemSpec spec = loadProblemFile(kPointToPoint);
  const RobotKind& kind = robotKind("gough_stewart");
  ASSERT_NE(kind.capability<DynamicsCapability>(), nullptr);
  EXPECT_TRUE(kind.capability<DynamicsCapability>()->regressor);
  DynamicsQuery query;
  query.pose = Pose6::Zero();
  *query.pose << 0.02, -0.01, 0.62, 0.1, 0.05, -0.05;
  query.velocity = Pose6::Zero();
  *query.velocity << 0.3, -0.2, 0.1, 0.5, -0.4, 0.2;
  query.acceleration = Pose6::Zero();
  *query.acceleration << 1.0, 2.0, -1.5, 3.0, -2.0, 1.0;
  query.regressor = true;
  const InspectionReport report = kind.capability<DynamicsCapability>()->dynamics(spec, query);
  const Eigen::VectorXd forces = report.at("forces").value;
  const Eigen::VectorXd parts =
      report.at("inertial").value + report.at("gravity").value + report.at("friction").value;
  EXPECT_LT((forces - parts).cwiseAbs().maxCoeff(), 1e-10);
  const Eigen::VectorXd linear =
      report.at("regressor").value * report.at("base_parameters").value +
      report.at("friction_regressor").value * report.at("friction_parameters").value;
  EXPECT_LT((forces - linear).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(report.at("base_parameters_exact").value(0, 0), 1.0);
}

}  // namespace
TEST(GoughStewartKind, AStartOrGoalPoseOutsideTheLegStrokesIsRefusedAtLoad) {
  // The inverse kinematics is closed-form: a pose needing a leg outside limits.q is certainly
  // out of reach, and the loader says which leg (before, only a solve found it infeasible).
  const auto high = loadError(kPointToPoint, {"goal.pose=[0, 0, 0.95, 0, 0, 0]"});
  EXPECT_EQ(high.key_path, "goal.pose");
  EXPECT_THAT(high.detail, HasSubstr("out of reach: leg 1"));
  EXPECT_THAT(high.detail, HasSubstr("outside its stroke [0.55, 0.75] m (limits.q[0])"));
  const auto low = loadError(kPointToPoint, {"start.pose=[0, 0, 0.3, 0, 0, 0]"});
  EXPECT_EQ(low.key_path, "start.pose");
  EXPECT_THAT(low.detail, HasSubstr("out of reach"));
  EXPECT_NO_THROW(loadProblemFile(kPointToPoint));
  EXPECT_NO_THROW(loadProblemFile(kCircle));
}

}  // namespace flexplan
