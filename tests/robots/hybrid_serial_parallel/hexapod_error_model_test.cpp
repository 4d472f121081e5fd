#include "dynamics/hybrid_serial_parallel/hexapod_error_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "dynamics/hybrid_serial_parallel/carriage_error_model.hpp"
#include "dynamics/hybrid_serial_parallel/hybrid_serial_parallel.hpp"

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

const HexapodLegGeometry& iwrHexapod() {
  static const HexapodLegGeometry g = HybridParams::iwr().hexapod;
  return g;
}

RigidPose home() { return {Vector3d(0, 0, 0.5), Matrix3d::Identity()}; }

Matrix3d rotationExp(const Vector3d& w) {
  return w.norm() == 0.0 ? Matrix3d::Identity()
                         : Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
}

RigidPose moved(const RigidPose& pose, const Vector6d& dX) {
  return {pose.position + dX.head<3>(), rotationExp(dX.tail<3>()) * pose.rotation};
}

/// Platform poses around the workspace: a few cm off centre, up to ~10° tilted.
std::vector<RigidPose> samplePoses() {
  std::vector<RigidPose> out{home()};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 6; ++k) {
    const Vector3d w(0.15 * u(rng), 0.15 * u(rng), 0.2 * u(rng));
    out.push_back({Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.5 + 0.05 * u(rng)), rotationExp(w)});
  }
  return out;
}

/// Exact platform error when the legs are set to l(pose) + δl on the geometry moved by δp.
Vector6d exactPoseError(const RigidPose& pose, const Vector6d& dl, const Vector36d& dp) {
  const HexapodForwardResult fk = hexapodForwardKinematics(
      perturbedGeometry(iwrHexapod(), dp), hexapodLegLengths(iwrHexapod(), pose) + dl, pose);
  EXPECT_TRUE(fk.converged);
  return poseDifference(pose.position, pose.rotation, fk.pose.position, fk.pose.rotation);
}

TEST(HexapodErrorModel, InverseJacobianMatchesFiniteDifferencesOfLegLengths) {
  const double h = 1e-6;
  for (const RigidPose& pose : samplePoses()) {
    const Matrix6d J1 = hexapodInverseJacobian(iwrHexapod(), pose);
    for (int k = 0; k < 6; ++k) {
      const Vector6d e = Vector6d::Unit(k) * h;
      const Vector6d fd = (hexapodLegLengths(iwrHexapod(), moved(pose, e)) -
                           hexapodLegLengths(iwrHexapod(), moved(pose, -e))) /
                          (2 * h);
      EXPECT_LT((fd - J1.col(k)).norm(), 1e-8) << "column " << k;
    }
  }
}

TEST(HexapodErrorModel, GeometryJacobianMatchesFiniteDifferencesOfLegLengths) {
  const double h = 1e-6;
  for (const RigidPose& pose : samplePoses()) {
    const HexapodGeometryJacobian J2 = hexapodGeometryJacobian(iwrHexapod(), pose);
    for (int k = 0; k < 36; ++k) {
      const Vector36d e = Vector36d::Unit(k) * h;
      const Vector6d fd = (hexapodLegLengths(perturbedGeometry(iwrHexapod(), e), pose) -
                           hexapodLegLengths(perturbedGeometry(iwrHexapod(), -e), pose)) /
                          (2 * h);
      EXPECT_LT((fd - J2.col(k)).norm(), 1e-8) << "column " << k;
    }
  }
}

TEST(HexapodErrorModel, ForwardKinematicsInvertsTheLegLengths) {
  for (const RigidPose& pose : samplePoses()) {
    const HexapodForwardResult fk =
        hexapodForwardKinematics(iwrHexapod(), hexapodLegLengths(iwrHexapod(), pose), home());
    ASSERT_TRUE(fk.converged);
    EXPECT_LT(
        poseDifference(pose.position, pose.rotation, fk.pose.position, fk.pose.rotation).norm(),
        1e-12);
    EXPECT_LE(fk.iterations, 8);
  }
}

TEST(HexapodErrorModel, PoseErrorMatchesPerturbedKinematicsForEachLegAndJointError) {
  const double h = 1e-5;
  for (const RigidPose& pose : samplePoses()) {
    for (int k = 0; k < 6; ++k) {
      const Vector6d dl = Vector6d::Unit(k) * h;
      const Vector6d model = hexapodPoseError(iwrHexapod(), pose, dl, Vector36d::Zero());
      const Vector6d fd = (exactPoseError(pose, dl, Vector36d::Zero()) -
                           exactPoseError(pose, -dl, Vector36d::Zero())) /
                          2;
      EXPECT_LT((fd - model).norm(), 1e-6 * h) << "leg " << k;
    }
    for (int k = 0; k < 36; ++k) {
      const Vector36d dp = Vector36d::Unit(k) * h;
      const Vector6d model = hexapodPoseError(iwrHexapod(), pose, Vector6d::Zero(), dp);
      const Vector6d fd = (exactPoseError(pose, Vector6d::Zero(), dp) -
                           exactPoseError(pose, Vector6d::Zero(), -dp)) /
                          2;
      EXPECT_LT((fd - model).norm(), 1e-6 * h) << "joint coordinate " << k;
    }
  }
}

TEST(HexapodErrorModel, EqualLegErrorsAtHomeGiveAPureVerticalError) {
  const double dl = 1e-4;
  const RigidPose pose = home();
  const Vector6d dX =
      hexapodPoseError(iwrHexapod(), pose, Vector6d::Constant(dl), Vector36d::Zero());
  const double l = hexapodLegLengths(iwrHexapod(), pose)(0);
  const double h = pose.position.z();
  EXPECT_NEAR(dX(2), dl * l / h, 1e-16);
  EXPECT_LT((dX - Vector6d::Unit(2) * dX(2)).norm(), 1e-17);
  // The exact displacement agrees to second order.
  const Vector6d exact = exactPoseError(pose, Vector6d::Constant(dl), Vector36d::Zero());
  EXPECT_LT((exact - dX).norm(), 5e-3 * dX.norm());
}

TEST(HexapodErrorModel, FirstOrderIsExactToSecondOrder) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 1e-3);
  for (const RigidPose& pose : samplePoses()) {
    Vector6d dl;
    Vector36d dp;
    for (auto& v : dl) v = n01(rng);
    for (auto& v : dp) v = n01(rng);
    const auto residual = [&](double s) {
      return (exactPoseError(pose, s * dl, s * dp) -
              hexapodPoseError(iwrHexapod(), pose, s * dl, s * dp))
          .norm();
    };
    const double ratio = residual(1.0) / residual(0.5);
    EXPECT_GT(ratio, 3.5);
    EXPECT_LT(ratio, 4.5);
  }
}

TEST(HexapodErrorModel, ValidateNamesACoincidentJoint) {
  HexapodLegGeometry g = iwrHexapod();
  g.platform_points[3] = g.platform_points[1];
  try {
    g.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "platform_points[3]: coincides with platform_points[1]");
  }
  g = iwrHexapod();
  g.base_points[0].x() = std::nan("");
  EXPECT_THROW(g.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
