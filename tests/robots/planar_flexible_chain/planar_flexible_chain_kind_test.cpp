// The planar_flexible_chain robot kind (planar_flexible_chain_kind.cpp): its capabilities, the
// modes verb against the model, the kinematics verb's inverse kinematics round trip, the rigid
// dynamics report's split, and the overrides that make a gradient check cheap.
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_kind.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "dynamics/flexible_chain/flexible_chain.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/kinds/baselines.hpp"
#include "planning/kinds/inspection.hpp"
#include "planning/kinds/modes.hpp"

namespace flexplan {
namespace {

const std::string kSeed = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";

TEST(PlanarFlexibleChainKind, ProvidesModesAndBaselines) {
  const RobotKind kind = planarFlexibleChainKind();
  EXPECT_EQ(kind.name, "planar_flexible_chain");
  EXPECT_NE(kind.capability<ModesCapability>(), nullptr);
  EXPECT_NE(kind.capability<BaselinesCapability>(), nullptr);
  EXPECT_NE(kind.capability<KinematicsCapability>(), nullptr);
  EXPECT_NE(kind.capability<DynamicsCapability>(), nullptr);
  EXPECT_FALSE(kind.capability<DynamicsCapability>()->regressor);
  const ProblemSpec spec = loadProblemFile(kSeed);
  EXPECT_FALSE(kind.gradientCheckOverrides(spec).empty());
  const std::vector<std::string> columns = kind.recordColumns(spec);
  EXPECT_EQ(columns.front(), "t");
  EXPECT_EQ(columns.back(), "tip_deflection");
}

TEST(PlanarFlexibleChainKind, ModesAreTheModelsFrequenciesLockedAndFree) {
  const ProblemSpec spec = loadProblemFile(kSeed);
  const RobotKind kind = planarFlexibleChainKind();  // the capabilities live in the kind
  const auto& modes = *kind.capability<ModesCapability>();
  const FlexibleChainModel model(flexibleChainParams(spec));
  const std::vector<double> locked = modes.modes(spec, {spec.start_q, false});
  EXPECT_EQ(locked, naturalFrequencies(model, spec.start_q, JointCondition::Locked));
  ASSERT_GE(locked.size(), 2u);
  EXPECT_NEAR(locked[0], 2.44, 0.01);  // the first locked-joint mode at the start posture
  const std::vector<double> free = modes.modes(spec, {spec.start_q, true});
  EXPECT_EQ(free.size(), locked.size() + static_cast<std::size_t>(model.nq()));
}

TEST(PlanarFlexibleChainKind, InverseKinematicsOfTheForwardPoseGivesTheJointsBack) {
  const ProblemSpec spec = loadProblemFile(kSeed);
  const RobotKind kind = planarFlexibleChainKind();  // the capabilities live in the kind
  const auto& kinematics = *kind.capability<KinematicsCapability>();
  KinematicsQuery forward;
  forward.q = Eigen::Vector3d(0.3, 0.9, -0.4);  // elbow up: q2 > 0
  const InspectionReport f = kinematics.kinematics(spec, forward);
  KinematicsQuery inverse;
  inverse.pose = Pose6(f.at("pose").value);
  const InspectionReport i = kinematics.kinematics(spec, inverse);
  EXPECT_TRUE(i.at("q").value.isApprox(*forward.q, 1e-10)) << i.at("q").value.transpose();
  inverse.pose = Pose6::Zero();
  (*inverse.pose)[0] = 10.0;  // far beyond the arm's reach
  EXPECT_THROW(kinematics.kinematics(spec, inverse), std::invalid_argument);
}

TEST(PlanarFlexibleChainKind, DynamicsSplitsTorqueIntoInertialAndGravity) {
  const ProblemSpec spec = loadProblemFile(kSeed);
  const RobotKind kind = planarFlexibleChainKind();  // the capabilities live in the kind
  const auto& dynamics = *kind.capability<DynamicsCapability>();
  DynamicsQuery query;
  query.q = Eigen::Vector3d(0.2, 0.8, 0.6);
  query.qd = Eigen::Vector3d(0.5, -0.2, 0.1);
  query.qdd = Eigen::Vector3d(1.0, 0.0, -1.0);
  const InspectionReport r = dynamics.dynamics(spec, query);
  EXPECT_TRUE(r.at("tau").value.isApprox(r.at("inertial").value + r.at("gravity").value, 1e-12));
  query.qd->setZero();
  query.qdd->setZero();
  const InspectionReport at_rest = dynamics.dynamics(spec, query);
  EXPECT_TRUE(at_rest.at("tau").value.isApprox(at_rest.at("gravity").value, 1e-12));
  query.q.reset();
  EXPECT_THROW(dynamics.dynamics(spec, query), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
