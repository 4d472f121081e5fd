// The h4 robot kind on the planning side: its robot section, the inspection verbs and the
// errors at the key concerned.
#include "planning/robots/h4/h4_kind.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "planning/io/problem_file.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/kinds/inspection.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

const std::string kPickPlace = std::string(FLEXPLAN_TEST_PROBLEMS) + "/h4-pick-place.yaml";
const std::string kAccuracy = std::string(FLEXPLAN_TEST_PROBLEMS) + "/h4-accuracy.yaml";

std::string loadError(const std::vector<std::string>& sets) {
  try {
    loadProblemFile(kPickPlace, sets);
  } catch (const ProblemFileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

TEST(H4Kind, ProblemFilesUseTheReconstructedGeometry) {
  for (const std::string& file : {kPickPlace, kAccuracy}) {
    const H4Params& p = h4Spec(loadProblemFile(file)).params;
    const H4Params r = H4Params::reconstructed();
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(p.motor_position[i], r.motor_position[i]) << file << " arm " << i;
      EXPECT_NEAR(p.motor_angle[i], r.motor_angle[i], 1e-15);
      EXPECT_EQ(p.arm_length[i], r.arm_length[i]);
      EXPECT_EQ(p.forearm_length[i], r.forearm_length[i]);
      EXPECT_EQ(p.branch[i], r.branch[i]);
    }
    EXPECT_EQ(p.half_spacing, r.half_spacing);
    EXPECT_EQ(p.bar_offset, r.bar_offset);
  }
  const H4RobotSpec& a = h4Spec(loadProblemFile(kAccuracy));
  EXPECT_EQ(a.accuracy.steps, 5);
  EXPECT_DOUBLE_EQ(a.accuracy.errors.arm.first, -3e-3);
  EXPECT_DOUBLE_EQ(a.sensor.counts_per_rev, 4e4);
}

TEST(H4Kind, BadValuesNameTheKey) {
  EXPECT_THAT(loadError({"robot.arms[2].arm=-1"}), HasSubstr("robot.arms[2].arm"));
  EXPECT_THAT(loadError({"robot.arms[0].branch=0"}), HasSubstr("robot.arms[0].branch"));
  EXPECT_THAT(loadError({"goal.pose=[0, 0, -2, 0, 0, 0]"}), HasSubstr("goal.pose"));
  EXPECT_THAT(loadError({"goal.pose=[0, 0, -0.5, 0, 0.1, 0]"}), HasSubstr("goal.pose"));
  EXPECT_THAT(loadError({"robot.accuracy.errors.arm=[1, -1]"}),
              HasSubstr("robot.accuracy.errors.arm"));
}

TEST(H4Kind, KinematicsOfAPoseAndBackByForwardKinematics) {
  const ProblemSpec spec = loadProblemFile(kPickPlace);
  const RobotKind& kind = robotKind("h4");
  KinematicsQuery inverse;
  inverse.pose = Pose6::Zero();
  *inverse.pose << 0.05, -0.02, -0.45, 0.1, 0, 0;
  const InspectionReport a = kind.capability<KinematicsCapability>()->kinematics(spec, inverse);
  EXPECT_EQ(a.at("jacobian").value.rows(), 4);
  EXPECT_EQ(a.at("jx").value.cols(), 4);
  EXPECT_EQ(a.at("branch").value, Eigen::Vector4d::Ones());
  EXPECT_GT(a.at("condition_number").value(0, 0), 1.0);
  KinematicsQuery forward;
  forward.q = a.at("q").value;
  const InspectionReport b = kind.capability<KinematicsCapability>()->kinematics(spec, forward);
  EXPECT_LT((b.at("pose").value - inverse.pose->matrix()).cwiseAbs().maxCoeff(), 1e-12);
  inverse.pose = Pose6::Zero();
  (*inverse.pose)[2] = -2.0;
  EXPECT_THROW(kind.capability<KinematicsCapability>()->kinematics(spec, inverse), std::invalid_argument);
}

TEST(H4Kind, DynamicsOfAPoseMotionEqualsThatOfItsJointMotion) {
  const ProblemSpec spec = loadProblemFile(kPickPlace);
  const RobotKind& kind = robotKind("h4");
  DynamicsQuery pose;
  pose.pose = Pose6::Zero();
  *pose.pose << 0.02, 0.03, -0.5, 0.05, 0, 0;
  pose.velocity = Pose6::Zero();
  *pose.velocity << 0.3, -0.2, 0.1, 1.0, 0, 0;
  pose.acceleration = Pose6::Zero();
  *pose.acceleration << 2.0, 1.0, -3.0, 5.0, 0, 0;
  const InspectionReport a = kind.capability<DynamicsCapability>()->dynamics(spec, pose);
  DynamicsQuery joints;
  joints.q = a.at("q").value;
  joints.qd = a.at("qd").value;
  joints.qdd = a.at("qdd").value;
  const InspectionReport b = kind.capability<DynamicsCapability>()->dynamics(spec, joints);
  EXPECT_LT((a.at("tau").value - b.at("tau").value).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(a.at("tau").value.cwiseAbs().maxCoeff(), 0.1);
}

}  // namespace
}  // namespace flexplan
