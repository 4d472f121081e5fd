#include "planning/robots/hybrid_serial_parallel/hybrid_serial_parallel_kind.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/kinds/inspection.hpp"
#include "planning/kinds/accuracy.hpp"

namespace flexplan {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;
using ::testing::HasSubstr;

ProblemSpec load(const std::vector<std::string>& sets = {}) {
  return loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/iwr-accuracy.yaml", sets);
}

ProblemFileError loadError(const std::vector<std::string>& sets) {
  try {
    load(sets);
  } catch (const ProblemFileError& e) {
    return e;
  }
  ADD_FAILURE() << "the file loaded";
  return ProblemFileError("", 0, 0, "", "");
}

TEST(HybridSerialParallelKind, TheIwrFileIsTheReconstructedRobot) {
  const ProblemSpec spec = load();
  const HybridRobotSpec& robot = hybridRobotSpec(spec);
  const HybridParams iwr = HybridParams::iwr();
  EXPECT_EQ(robot.joints(), 10);
  ASSERT_EQ(robot.params.carriage.jointCount(), 4);
  for (std::size_t i = 0; i < 4; ++i) {
    const SerialJointParams& a = robot.params.carriage.joints[i];
    const SerialJointParams& b = iwr.carriage.joints[i];
    EXPECT_EQ(a.type, b.type);
    EXPECT_DOUBLE_EQ(a.a, b.a);
    EXPECT_DOUBLE_EQ(a.alpha, b.alpha);
    EXPECT_DOUBLE_EQ(a.theta, b.theta);
  }
  for (std::size_t i = 0; i < 6; ++i) {
    const GoughStewartLegParams& a = robot.params.hexapod.legs[i];
    const GoughStewartLegParams& b = iwr.hexapod.legs[i];
    EXPECT_LT((a.base_point - b.base_point).norm(), 1e-15);
    EXPECT_LT((a.platform_point - b.platform_point).norm(), 1e-15);
    EXPECT_NEAR(a.frame_angle, b.frame_angle, 1e-15);
  }
  EXPECT_NEAR(robot.magnitudes.dh(0), 0.01 * std::numbers::pi / 180, 1e-18);
  EXPECT_DOUBLE_EQ(robot.magnitudes.joints(35), 1e-4);
  EXPECT_DOUBLE_EQ(robot.errors.legs(5), 1e-4);
}

TEST(HybridSerialParallelKind, KinematicsGivesToolCarriageAndLegsAndInvertsThem) {
  const ProblemSpec spec = load();
  const RobotKind& kind = robotKind("hybrid_serial_parallel");
  KinematicsQuery forward;
  forward.q = spec.start_q;
  const InspectionReport f = kind.capability<KinematicsCapability>()->kinematics(spec, forward);
  // The start: carriage (0.2 m, 0.2 m, 90°, 90°), platform near home: the tool near the seam start.
  EXPECT_NEAR(f.at("pose").value(0), 1.4, 1e-3);
  EXPECT_NEAR(f.at("pose").value(1), -0.92, 1e-3);
  EXPECT_NEAR(f.at("pose").value(2), 0.2, 1e-3);
  EXPECT_EQ(f.at("jacobian").value.cols(), 10);
  EXPECT_EQ(f.at("carriage_rotation").value.rows(), 3);
  KinematicsQuery inverse;
  inverse.pose = f.at("pose").value.col(0);
  inverse.fixed_joints = spec.start_q.head(4);
  const InspectionReport i = kind.capability<KinematicsCapability>()->kinematics(spec, inverse);
  EXPECT_LT((i.at("leg_lengths").value - spec.start_q.tail(6)).norm(), 1e-9);
  inverse.fixed_joints = VectorXd::Zero(3);
  EXPECT_THROW(kind.capability<KinematicsCapability>()->kinematics(spec, inverse), std::invalid_argument);
}

TEST(HybridSerialParallelKind, AccuracyAtOneConfigurationComposesTheErrors) {
  const ProblemSpec spec = load();
  AccuracyQuery query;
  query.q = spec.start_q;
  const AccuracyReport r = robotKind("hybrid_serial_parallel").capability<AccuracyCapability>()->accuracy(spec, query);
  const Eigen::MatrixXd tool = r.values.at("tool_error").value;
  const Eigen::MatrixXd sum =
      r.values.at("carriage_error_at_tool").value + r.values.at("hexapod_error").value;
  EXPECT_LT((tool - sum).norm(), 1e-18);
  // The carriage's orientation error acts on the ~0.5 m lever arm to the tool.
  EXPECT_GT(
      (r.values.at("carriage_error_at_tool").value - r.values.at("carriage_error").value).norm(),
      1e-5);
  EXPECT_LT((r.values.at("exact_tool_error").value - tool).norm(), 1e-2 * tool.norm());
  for (const char* name : {"carriage_std", "hexapod_std", "tool_std"}) {
    EXPECT_TRUE((r.values.at(name).value.array() > 0).all()) << name;
  }
}

TEST(HybridSerialParallelKind, OneErrorSetAloneMovesTheToolByItsOwnColumn) {
  // Replacing robot.errors with a one-key mapping leaves every other error zero.
  const ProblemSpec spec = load({"robot.errors={hexapod: {legs: [1.0e-4, 0, 0, 0, 0, 0]}}"});
  const HybridRobotSpec& robot = hybridRobotSpec(spec);
  EXPECT_EQ(robot.errors.dh.norm(), 0.0);
  EXPECT_EQ(robot.errors.joints.norm(), 0.0);
  EXPECT_EQ(robot.errors.legs, (Vector6d() << 1e-4, 0, 0, 0, 0, 0).finished());
  AccuracyQuery query;
  query.q = spec.start_q;
  const AccuracyReport r = robotKind("hybrid_serial_parallel").capability<AccuracyCapability>()->accuracy(spec, query);
  EXPECT_EQ(r.values.at("carriage_error").value.norm(), 0.0);
  EXPECT_GT(r.values.at("tool_error").value.norm(), 1e-5);
  EXPECT_LT((r.values.at("tool_error").value - r.values.at("hexapod_error").value).norm(), 1e-20);
  // A carriage parameter alone: Δd₂ moves the carriage end along z₁ = −y of the base frame.
  const ProblemSpec d2 = load({"robot.errors={carriage: {d: [0, 1.0e-4, 0, 0]}}"});
  const AccuracyReport c = robotKind("hybrid_serial_parallel").capability<AccuracyCapability>()->accuracy(d2, query);
  const Eigen::VectorXd expected = (Eigen::VectorXd(6) << 0, -1e-4, 0, 0, 0, 0).finished();
  EXPECT_LT((c.values.at("tool_error").value.col(0) - expected).norm(), 1e-18);
}

TEST(HybridSerialParallelKind, BadSectionsAreReportedAtTheirKeys) {
  EXPECT_EQ(loadError({"robot.carriage.type=planar_flexible_chain"}).key_path,
            "robot.carriage.type");
  EXPECT_EQ(loadError({"robot.hexapod.platform.angles=[1,2]"}).key_path,
            "robot.hexapod.platform.angles");
  // points and radius are two forms of one plate: both given is an error at the other form.
  EXPECT_EQ(loadError({"robot.hexapod.base.points=[[0,0,0]]"}).key_path,
            "robot.hexapod.base.radius");
  EXPECT_EQ(loadError({"robot.errors.carriage.theta=[1,2]"}).key_path,
            "robot.errors.carriage.theta");
  EXPECT_EQ(loadError({"robot.error_magnitudes.hexapod.legs=-1"}).key_path,
            "robot.error_magnitudes.hexapod.legs");
  EXPECT_EQ(loadError({"robot.seam.wall_normal=[0,0,1]"}).key_path, "robot.seam.wall_normal");
  const ProblemFileError e = loadError({"robot.hexapod.max_condition=0.5"});
  EXPECT_EQ(e.key_path, "robot.hexapod.max_condition");
  EXPECT_THAT(e.detail, HasSubstr(">= 1"));
}

TEST(HybridSerialParallelKind, SeamIsAStraightRunThenATangentArc) {
  HybridSeam seam;
  seam.start = Vector3d(1.0, -1.0, 0.2);
  seam.straight_length = 0.3;
  seam.arc_radius = 0.2;
  seam.arc_angle = -0.5;
  EXPECT_NEAR(seam.length(), 0.4, 1e-15);
  EXPECT_LT((seam.toolPose(0.0).position - seam.start).norm(), 1e-15);
  const RigidPose joint = seam.toolPose(0.3), after = seam.toolPose(0.3 + 1e-7);
  EXPECT_LT(((after.position - joint.position) / 1e-7 - Vector3d::UnitZ()).norm(), 1e-6);
  // Negative arc angle: turns away from n × t = +x, on a circle of the given radius.
  const Vector3d centre = seam.start + 0.3 * Vector3d::UnitZ() - 0.2 * Vector3d::UnitX();
  for (double s : {0.32, 0.35, 0.4}) {
    EXPECT_NEAR((seam.toolPose(s).position - centre).norm(), 0.2, 1e-14);
    const Eigen::Matrix3d R = seam.toolPose(s).rotation;
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    EXPECT_LT((R.col(2) + seam.wall_normal).norm(), 1e-14);  // torch into the wall
  }
  EXPECT_LT(seam.toolPose(0.4).position.x(), seam.start.x());
}

}  // namespace
TEST(HybridSerialParallelKind, ASeamBeyondTheReachBoundIsRefusedAtLoad) {
  // A sufficient test (carriage DH offsets + hexapod joints + leg strokes): a seam 10 m away
  // cannot be welded, and the loader says so instead of a solve failing at every knot.
  const std::string seam = std::string(FLEXPLAN_TEST_PROBLEMS) + "/iwr-seam.yaml";
  try {
    loadProblemFile(seam, {"robot.seam.start=[10, -0.92, 0.1]"});
    ADD_FAILURE() << "the file loaded";
  } catch (const ProblemFileError& e) {
    EXPECT_EQ(e.key_path, "robot.seam");
    EXPECT_THAT(e.detail, HasSubstr("out of reach: the seam point at arc length 0 m"));
  }
  EXPECT_NO_THROW(loadProblemFile(seam));
}

}  // namespace flexplan
