// The DH chain section shared by the serial_chain kind and the hybrid's carriage (dh_chain.cpp):
// its parser through a problem file, the reach bound, and damped-least-squares inverse kinematics.
#include "planning/robots/dh_chain/dh_chain.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "planning/io/problem_file.hpp"
#include "planning/robots/serial_chain/serial_chain_kind.hpp"
#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

const std::string kPuma = std::string(FLEXPLAN_TEST_PROBLEMS) + "/puma-point-to-point.yaml";

TEST(DhChain, ReachBoundSumsTheLinkOffsetsAndTheTool) {
  SerialChainParams p;
  SerialJointParams revolute;
  revolute.a = 0.3;
  revolute.d = 0.4;  // sqrt(0.3² + 0.4²) = 0.5
  SerialJointParams prismatic;
  prismatic.type = SerialJointParams::Type::Prismatic;
  prismatic.d = 0.1;
  p.joints = {revolute, prismatic};
  p.tool_position = Eigen::Vector3d(0.0, 0.0, 0.2);
  // The prismatic joint's stroke [-0.3, 0.5] puts d at most |0.1 + 0.5| = 0.6 from its origin.
  EXPECT_NEAR(serialChainReachBound(p, {{-1.0, 1.0}, {-0.3, 0.5}}), 0.5 + 0.6 + 0.2, 1e-15);
  // Without a stroke the prismatic joint can reach anywhere along its axis.
  EXPECT_EQ(serialChainReachBound(p, {{-1.0, 1.0}}), std::numeric_limits<double>::infinity());
}

TEST(DhChain, ParsedSectionIsTheChainOfTheFile) {
  const ProblemSpec spec = loadProblemFile(kPuma);
  const SerialChainParams& p = serialChainParams(spec);
  EXPECT_EQ(p.jointCount(), 6);
  EXPECT_GT(serialChainReachBound(p, spec.limits.q), 0.5);
}

TEST(DhChain, InverseKinematicsRecoversRandomPostures) {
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

}  // namespace
}  // namespace flexplan
