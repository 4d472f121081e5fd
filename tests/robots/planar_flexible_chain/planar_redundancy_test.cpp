#include "planning/robots/planar_flexible_chain/planar_redundancy.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace flexplan {
namespace {

Eigen::VectorXd lengths3() { return Eigen::Vector3d(0.5, 0.35, 0.2); }

// Random reachable goals: a random pose's endpoint and last-link angle.
struct Goal {
  double x, y, phi;
};
Goal randomGoal(const PlanarRedundantArm& arm, std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  Eigen::VectorXd q(arm.links());
  for (int i = 0; i < arm.links(); ++i) q(i) = angle(rng);
  q(1) = std::copysign(std::max(std::abs(q(1)), 0.2), q(1));  // keep away from the singular rim
  if (std::abs(q(1)) > std::numbers::pi - 0.2) q(1) = std::copysign(std::numbers::pi - 0.2, q(1));
  const Eigen::Vector2d p = arm.endpoint(q);
  return {p.x(), p.y(), arm.lastLinkAngle(q)};
}

TEST(PlanarRedundantArm, RoundTripForBothElbowsThreeLinks) {
  const PlanarRedundantArm arm(lengths3());
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const Goal g = randomGoal(arm, rng);
    for (ElbowBranch elbow : {ElbowBranch::Up, ElbowBranch::Down}) {
      const PlanarIkResult ik = arm.inverse(g.x, g.y, g.phi, elbow);
      ASSERT_TRUE(ik.reachable);
      ASSERT_GE(ik.margin, 0.0);
      ASSERT_EQ(ik.q.size(), 3);
      ASSERT_EQ(ik.dq_dphi.size(), 3);
      const Eigen::Vector2d p = arm.endpoint(ik.q);
      EXPECT_NEAR(p.x(), g.x, 1e-12);
      EXPECT_NEAR(p.y(), g.y, 1e-12);
      EXPECT_NEAR(arm.lastLinkAngle(ik.q), g.phi, 1e-12);
      if (elbow == ElbowBranch::Up)
        EXPECT_GE(ik.q(1), 0.0);
      else
        EXPECT_LE(ik.q(1), 0.0);
    }
  }
}

TEST(PlanarRedundantArm, RoundTripTwoLinksIgnoresPhi) {
  const PlanarRedundantArm arm(Eigen::Vector2d(0.6, 0.4));
  std::mt19937 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const Goal g = randomGoal(arm, rng);
    for (ElbowBranch elbow : {ElbowBranch::Up, ElbowBranch::Down}) {
      const PlanarIkResult a = arm.inverse(g.x, g.y, 0.3, elbow);
      const PlanarIkResult b = arm.inverse(g.x, g.y, -2.0, elbow);
      ASSERT_TRUE(a.reachable);
      EXPECT_EQ(a.q, b.q);
      EXPECT_EQ(a.dq_dphi, Eigen::VectorXd::Zero(2));
      EXPECT_LT((arm.endpoint(a.q) - Eigen::Vector2d(g.x, g.y)).norm(), 1e-12);
      EXPECT_TRUE(elbow == ElbowBranch::Up ? a.q(1) >= 0.0 : a.q(1) <= 0.0);
    }
  }
}

TEST(PlanarRedundantArm, DqDphiAndMarginSlopeMatchCentralDifferences) {
  const PlanarRedundantArm arm(lengths3());
  std::mt19937 rng(23);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const Goal g = randomGoal(arm, rng);
    for (ElbowBranch elbow : {ElbowBranch::Up, ElbowBranch::Down}) {
      const PlanarIkResult ik = arm.inverse(g.x, g.y, g.phi, elbow);
      const PlanarIkResult plus = arm.inverse(g.x, g.y, g.phi + h, elbow);
      const PlanarIkResult minus = arm.inverse(g.x, g.y, g.phi - h, elbow);
      if (!plus.reachable || !minus.reachable) continue;
      Eigen::VectorXd fd = (plus.q - minus.q) / (2 * h);
      for (int i = 0; i < 3; ++i) {
        // atan2's branch cut may put q1 (and so q3) a full turn apart: unwrap.
        fd(i) = std::remainder(fd(i) * 2 * h, 2 * std::numbers::pi) / (2 * h);
        EXPECT_NEAR(ik.dq_dphi(i), fd(i), 1e-6 * std::max(1.0, std::abs(fd(i))))
            << "trial " << trial << " i " << i;
      }
      const double fdm = (plus.margin - minus.margin) / (2 * h);
      EXPECT_NEAR(ik.dmargin_dphi, fdm, 1e-6 * std::max(1.0, std::abs(fdm)));
    }
  }
}

TEST(PlanarRedundantArm, UnreachableGoalGivesNegativeMarginContinuousInPhi) {
  const PlanarRedundantArm arm(lengths3());
  // Too far: the wrist is 1.5 - 0.2 = 1.3 out along φ = 0, the sub-arm reaches 0.85.
  const PlanarIkResult far = arm.inverse(1.5, 0.0, 0.0, ElbowBranch::Up);
  EXPECT_FALSE(far.reachable);
  EXPECT_NEAR(far.margin, 0.85 - 1.3, 1e-14);
  EXPECT_TRUE(far.q.allFinite());
  EXPECT_NEAR(far.q(1), 0.0, 1e-12);  // stretched towards the wrist
  EXPECT_NEAR(arm.reachabilityMargin(1.5, 0.0, 0.0), far.margin, 1e-15);
  // Too near: the wrist inside the hole of radius |L1 - L2| = 0.15.
  const PlanarIkResult near = arm.inverse(0.25, 0.0, 0.0, ElbowBranch::Down);
  EXPECT_FALSE(near.reachable);
  EXPECT_NEAR(near.margin, 0.05 - 0.15, 1e-14);
  // Continuity in φ across reachable and unreachable poses.
  double previous = arm.reachabilityMargin(0.9, 0.1, -std::numbers::pi);
  bool saw_positive = false, saw_negative = false;
  for (int i = 1; i <= 20000; ++i) {
    const double phi = -std::numbers::pi + 2 * std::numbers::pi * i / 20000;
    const double mgn = arm.reachabilityMargin(0.9, 0.1, phi);
    EXPECT_LT(std::abs(mgn - previous), 2 * 0.2 * 2 * std::numbers::pi / 20000);
    saw_positive |= mgn > 0;
    saw_negative |= mgn < 0;
    previous = mgn;
  }
  EXPECT_TRUE(saw_positive && saw_negative);
}

TEST(PlanarRedundantArm, BadLinkCountsAndLengthsAreRejected) {
  auto message = [](const Eigen::VectorXd& l) {
    try {
      PlanarRedundantArm arm(l);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string four = message(Eigen::Vector4d(1, 1, 1, 1));
  EXPECT_NE(four.find("expected 2 or 3"), std::string::npos) << four;
  EXPECT_NE(four.find("got 4"), std::string::npos) << four;
  EXPECT_NE(four.find("not implemented"), std::string::npos) << four;
  EXPECT_NE(message(Eigen::VectorXd::Ones(1)).find("got 1"), std::string::npos);
  EXPECT_NE(message(Eigen::Vector3d(1, -1, 1)).find("link length 1"), std::string::npos);
  const PlanarRedundantArm arm(lengths3());
  EXPECT_THROW(arm.endpoint(Eigen::VectorXd::Zero(2)), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
