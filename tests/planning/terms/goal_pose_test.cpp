#include "planning/terms/goal_pose.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using std::numbers::pi;

Matrix3d turn(double angle, const Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

TEST(RotationLog, RecoversRotationVectorsFromTinyToAlmostAHalfTurn) {
  const Vector3d axis = Vector3d(1.0, -2.0, 0.5).normalized();
  for (const double angle : {0.0, 1e-12, 1e-8, 1e-5, 1e-3, 0.3, 1.0, 2.5, 3.0, pi - 1e-6}) {
    const Vector3d phi = rotationLog(turn(angle, axis));
    EXPECT_LT((phi - angle * axis).norm(), 1e-15 + 4e-16 * angle) << angle;
    EXPECT_LT((rotationExp(angle * axis) - turn(angle, axis)).norm(), 1e-15) << angle;
  }
}

TEST(RotationLog, AHalfTurnHasAngleExactlyPi) {
  for (const Vector3d& axis : std::vector<Vector3d>{Vector3d::UnitX(), Vector3d::UnitZ(),
                                                    Vector3d(1, 1, 0).normalized()}) {
    const Vector3d phi = rotationLog(turn(pi, axis));
    EXPECT_NEAR(phi.norm(), pi, 1e-15);
    EXPECT_NEAR(std::abs(phi.normalized().dot(axis)), 1.0,
                1e-15);  // either sign: both are a half turn
  }
}

TEST(RotationLogJacobian, MatchesDifferencesOfTheLogUnderLeftPerturbations) {
  const Vector3d axis = Vector3d(0.3, 0.9, -0.4).normalized();
  for (const double angle : {0.0, 1e-6, 5e-4, 0.999e-3, 1.001e-3, 0.5, 2.0, 3.1}) {
    const Vector3d phi = angle * axis;
    const Matrix3d R = rotationExp(phi), J = rotationLogJacobian(phi);
    const double h = 1e-7;
    for (int i = 0; i < 3; ++i) {
      const Vector3d d = h * Vector3d::Unit(i);
      const Vector3d fd =
          (rotationLog(rotationExp(d) * R) - rotationLog(rotationExp(-d) * R)) / (2.0 * h);
      EXPECT_LT((J.col(i) - fd).norm(), 1e-7) << "angle " << angle << ", column " << i;
    }
  }
  EXPECT_EQ(rotationLogJacobian(Vector3d::Zero()), Matrix3d::Identity());
}

TEST(RotationLogJacobian, SeriesAndClosedFormMeetAtTheSwitch) {
  const Vector3d below = (1e-3 - 1e-15) * Vector3d::UnitY(), above = 1e-3 * Vector3d::UnitY();
  EXPECT_LT((rotationLogJacobian(below) - rotationLogJacobian(above)).norm(), 1e-12);
}

TEST(GoalPoseTerm, RowsByErrorForm) {
  GoalPoseTerm::Options o;
  o.position_tolerance = 0.01;
  o.orientation_tolerance = 0.05;
  const GoalPoseTerm full(Pose3{}, o);
  EXPECT_EQ(full.rows().names, (std::vector<std::string>{"goal_x", "goal_y", "goal_z", "goal_rx",
                                                         "goal_ry", "goal_rz"}));
  EXPECT_EQ(full.rows().lower[0], -0.01);
  EXPECT_EQ(full.rows().upper[5], 0.05);
  o.position = GoalPoseTerm::PositionError::Distance;
  o.orientation = GoalPoseTerm::OrientationError::Angle;
  const GoalPoseTerm norms(Pose3{}, o);
  EXPECT_EQ(norms.rows().names, (std::vector<std::string>{"goal_distance", "goal_angle"}));
  EXPECT_EQ(norms.rows().lower[1], -kInfinity);
  o.orientation = GoalPoseTerm::OrientationError::None;
  EXPECT_EQ(GoalPoseTerm(Pose3{}, o).size(), 1);
}

TEST(GoalPoseTerm, ErrorIsTheRotationVectorInTheGoalFrame) {
  Pose3 goal;
  goal.rotation = turn(0.8, Vector3d::UnitZ());
  Pose3 reached;
  reached.rotation = goal.rotation * turn(0.2, Vector3d::UnitX());  // 0.2 rad about the goal's x
  const GoalPoseTerm term(goal, {GoalPoseTerm::PositionError::None,
                                 GoalPoseTerm::OrientationError::RotationVector, 0, 0});
  TermValue v;
  term.evaluate(reached, v.output(3, 0, false));
  EXPECT_LT((v.value - Eigen::Vector3d(0.2, 0.0, 0.0)).norm(), 1e-15);
}

TEST(GoalPoseTerm, RejectsBadGoalsAndShapes) {
  Pose3 bad;
  bad.rotation(0, 0) = 2.0;
  EXPECT_THROW(GoalPoseTerm(bad, {}), std::invalid_argument);
  GoalPoseTerm::Options negative;
  negative.position_tolerance = -1.0;
  EXPECT_THROW(GoalPoseTerm(Pose3{}, negative), std::invalid_argument);
  const GoalPoseTerm term(Pose3{}, {});
  TermValue v;
  EXPECT_THROW(term.evaluate(Pose3{}, MatrixXd::Zero(3, 2), v.output(6, 2, true)),
               std::invalid_argument);
  EXPECT_THROW(term.evaluate(Pose3{}, v.output(6, 2, true)), std::invalid_argument);
}

TEST(PlanarGoalTerm, ReproducesTheDifferentialDriveGoalRowsBitForBit) {
  // DifferentialDriveProblem::values: goal_distance = |(x, y)(T) - goal|, goal_heading = wrap(θ(T) -
  // θ_goal).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d goal(u(rng), u(rng), u(rng)), end(u(rng), u(rng), u(rng));
    const double distance = (end.head<2>() - goal.head<2>()).norm();
    const double a = end[2] - goal[2];
    const double heading = std::atan2(std::sin(a), std::cos(a));
    const PlanarGoalTerm term(goal, {PlanarGoalTerm::PositionError::Distance, 0.05, 0.1});
    TermValue v;
    term.evaluate(end, v.output(2, 0, false));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(v.value[0]), std::bit_cast<std::uint64_t>(distance));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(v.value[1]), std::bit_cast<std::uint64_t>(heading));
  }
  const PlanarGoalTerm term(Eigen::Vector3d::Zero(),
                            {PlanarGoalTerm::PositionError::Distance, 0.05, 0.1});
  EXPECT_EQ(term.rows().names, (std::vector<std::string>{"goal_distance", "goal_heading"}));
  EXPECT_EQ(term.rows().lower[0], -kInfinity);
  EXPECT_EQ(term.rows().upper[0], 0.05);
  EXPECT_EQ(term.rows().lower[1], -0.1);
}

TEST(PlanarGoalTerm, DistanceGradientIsZeroAtTheGoal) {
  const PlanarGoalTerm term(Eigen::Vector3d(1.0, 2.0, 0.0),
                            {PlanarGoalTerm::PositionError::Distance, 0.05, 0.1});
  TermValue v;
  term.evaluate(Eigen::Vector3d(1.0, 2.0, 0.3), MatrixXd::Identity(3, 3), v.output(2, 3, true));
  EXPECT_EQ(v.value[0], 0.0);
  EXPECT_EQ(v.jacobian.row(0).norm(), 0.0);
  EXPECT_EQ(v.jacobian(1, 2), 1.0);
}

}  // namespace
}  // namespace flexplan
