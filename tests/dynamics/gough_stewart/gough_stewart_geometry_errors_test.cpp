#include "dynamics/gough_stewart/gough_stewart_geometry_errors.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

const GoughStewartParams& nominal() {
  static const GoughStewartParams p = GoughStewartParams::palidaReconstruction();
  return p;
}

Vector6d home() { return (Vector6d() << 0.0, 0.0, 0.5, 0.0, 0.0, 0.0).finished(); }

/// Platform poses a few cm off centre and up to ~10° tilted (pose coordinates, Z-Y-X angles).
std::vector<Vector6d> samplePoses() {
  std::vector<Vector6d> out{home()};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 6; ++k) {
    Vector6d s;
    s << 0.05 * u(rng), 0.05 * u(rng), 0.5 + 0.05 * u(rng), 0.2 * u(rng), 0.15 * u(rng),
        0.15 * u(rng);
    out.push_back(s);
  }
  return out;
}

Vector6d legLengths(const GoughStewartParams& params, const Vector6d& s) {
  const GoughStewartModel model(params);
  GoughStewartData data(model);
  evaluateKinematics(model, data, s.head<3>(), goughStewartRotation(s));
  Vector6d l;
  for (int j = 0; j < kGoughStewartLegs; ++j) l(j) = data.legs[static_cast<std::size_t>(j)].q(2);
  return l;
}

/// Exact (δr_E, δΩ) from the nominal pose s to the pose the hexapod moved by δp reaches with its
/// legs at l(s) + δl.
Vector6d exactPoseError(const Vector6d& s, const Vector6d& dl, const Vector36d& dp) {
  const GoughStewartModel real(withJointErrors(nominal(), dp));
  GoughStewartData data(real);
  const GoughStewartFkResult fk =
      forwardKinematics(real, data, legLengths(nominal(), s) + dl, s, {50, 1e-14});
  EXPECT_EQ(fk.status, GoughStewartFkStatus::Converged);
  const Eigen::AngleAxisd turn(goughStewartRotation(fk.pose) * goughStewartRotation(s).transpose());
  Vector6d out;
  out << fk.pose.head<3>() - s.head<3>(), turn.angle() * turn.axis();
  return out;
}

Vector6d modelPoseError(const Vector6d& s, const Vector6d& dl, const Vector36d& dp) {
  const GoughStewartModel model(nominal());
  GoughStewartData data(model);
  evaluateKinematics(model, data, s.head<3>(), goughStewartRotation(s));
  Vector6d dX;
  EXPECT_TRUE(geometryPoseError(data, dl, dp, dX));
  return dX;
}

TEST(GoughStewartGeometryErrors, JointPositionJacobianMatchesFiniteDifferencesOfLegLengths) {
  const GoughStewartModel model(nominal());
  GoughStewartData data(model);
  const double h = 1e-6;
  for (const Vector6d& s : samplePoses()) {
    evaluateKinematics(model, data, s.head<3>(), goughStewartRotation(s));
    GoughStewartJointJacobian J2;
    jointPositionJacobian(data, J2);
    for (int k = 0; k < kGoughStewartJointCoordinates; ++k) {
      const Vector36d e = Vector36d::Unit(k) * h;
      const Vector6d fd = (legLengths(withJointErrors(nominal(), e), s) -
                           legLengths(withJointErrors(nominal(), -e), s)) /
                          (2 * h);
      EXPECT_LT((fd - J2.col(k)).norm(), 1e-8) << "column " << k;
    }
  }
}

TEST(GoughStewartGeometryErrors, ForwardJacobianInvertsTheInverseJacobian) {
  const GoughStewartModel model(nominal());
  GoughStewartData data(model);
  for (const Vector6d& s : samplePoses()) {
    evaluateKinematics(model, data, s.head<3>(), goughStewartRotation(s));
    Matrix6d J;
    ASSERT_TRUE(forwardJacobian(data, J));
    EXPECT_LT((J * data.inverse_jacobian - Matrix6d::Identity()).norm(), 1e-12);
  }
  data.transpose_lu.compute(Matrix6d::Zero());
  Matrix6d J = Matrix6d::Constant(7.0);
  Vector6d dX = Vector6d::Constant(7.0);
  EXPECT_FALSE(forwardJacobian(data, J));
  EXPECT_FALSE(geometryPoseError(data, Vector6d::Ones(), Vector36d::Zero(), dX));
  EXPECT_EQ(J, Matrix6d::Constant(7.0));
  EXPECT_EQ(dX, Vector6d::Constant(7.0));
}

TEST(GoughStewartGeometryErrors, PoseErrorMatchesPerturbedKinematicsForEachLegAndJointError) {
  const double h = 1e-5;
  for (const Vector6d& s : samplePoses()) {
    for (int k = 0; k < kGoughStewartLegs; ++k) {
      const Vector6d dl = Vector6d::Unit(k) * h;
      const Vector6d fd =
          (exactPoseError(s, dl, Vector36d::Zero()) - exactPoseError(s, -dl, Vector36d::Zero())) /
          2;
      EXPECT_LT((fd - modelPoseError(s, dl, Vector36d::Zero())).norm(), 1e-6 * h) << "leg " << k;
    }
    for (int k = 0; k < kGoughStewartJointCoordinates; ++k) {
      const Vector36d dp = Vector36d::Unit(k) * h;
      const Vector6d fd =
          (exactPoseError(s, Vector6d::Zero(), dp) - exactPoseError(s, Vector6d::Zero(), -dp)) / 2;
      EXPECT_LT((fd - modelPoseError(s, Vector6d::Zero(), dp)).norm(), 1e-6 * h)
          << "joint coordinate " << k;
    }
  }
}

TEST(GoughStewartGeometryErrors, EqualLegErrorsAtASymmetricPoseGiveAPureVerticalError) {
  const double dl = 1e-4;
  const Vector6d dX = modelPoseError(home(), Vector6d::Constant(dl), Vector36d::Zero());
  const double l = legLengths(nominal(), home())(0);
  EXPECT_NEAR(dX(2), dl * l / home()(2), 1e-16);
  EXPECT_LT((dX - Vector6d::Unit(2) * dX(2)).norm(), 1e-17);
  const Vector6d exact = exactPoseError(home(), Vector6d::Constant(dl), Vector36d::Zero());
  EXPECT_LT((exact - dX).norm(), 5e-3 * dX.norm());
}

TEST(GoughStewartGeometryErrors, FirstOrderIsExactToSecondOrder) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 1e-3);
  for (const Vector6d& s : samplePoses()) {
    Vector6d dl;
    Vector36d dp;
    for (auto& v : dl) v = n01(rng);
    for (auto& v : dp) v = n01(rng);
    const auto residual = [&](double scale) {
      return (exactPoseError(s, scale * dl, scale * dp) - modelPoseError(s, scale * dl, scale * dp))
          .norm();
    };
    const double ratio = residual(1.0) / residual(0.5);
    EXPECT_GT(ratio, 3.5);
    EXPECT_LT(ratio, 4.5);
  }
}

TEST(GoughStewartGeometryErrors, WithJointErrorsMovesEachJointByItsError) {
  Vector36d dp;
  for (int k = 0; k < kGoughStewartJointCoordinates; ++k) dp(k) = 1e-3 * (k + 1);
  const GoughStewartParams real = withJointErrors(nominal(), dp);
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const auto& a = real.legs[static_cast<std::size_t>(j)];
    const auto& b = nominal().legs[static_cast<std::size_t>(j)];
    EXPECT_LT((a.base_point - b.base_point - dp.segment<3>(6 * j)).norm(), 1e-15);
    EXPECT_LT((a.platform_point - b.platform_point - dp.segment<3>(6 * j + 3)).norm(), 1e-15);
    EXPECT_EQ(a.frame_angle, b.frame_angle);
  }
}

TEST(GoughStewartGeometryErrors, PoseCoordinatesInvertTheRotation) {
  for (const Vector6d& s : samplePoses()) {
    const Vector6d back = goughStewartPoseCoordinates(s.head<3>(), goughStewartRotation(s));
    EXPECT_LT((back - s).norm(), 1e-14);
  }
  // At β = π/2 only α − γ is defined: the rotation is still reproduced.
  Vector6d lock;
  lock << 0.1, 0.2, 0.3, 0.4, std::numbers::pi / 2, -0.3;
  const Vector6d back = goughStewartPoseCoordinates(lock.head<3>(), goughStewartRotation(lock));
  EXPECT_EQ(back(5), 0.0);
  EXPECT_LT((goughStewartRotation(back) - goughStewartRotation(lock)).norm(), 1e-12);
}

}  // namespace
}  // namespace flexplan
