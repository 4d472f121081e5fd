#include "dynamics/hybrid_serial_parallel/carriage_error_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "dynamics/hybrid_serial_parallel/hybrid_serial_parallel.hpp"

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using Vector6 = Eigen::Matrix<double, 6, 1>;

constexpr double kA1 = 0.9, kA3 = 0.22, kA4 = 0.5;

/// Joint vectors (d1, d2, θ3, θ4) spread over the carriage's working ranges.
std::vector<VectorXd> carriageSamples() {
  std::vector<VectorXd> out;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 8; ++k) {
    VectorXd q(4);
    q << 0.8 * u(rng), 0.5 * u(rng), std::numbers::pi * u(rng), (0.35 + 1.2 * u(rng));
    out.push_back(q);
  }
  return out;
}

Vector6 endFrameError(const SerialChainParams& nominal, const VectorXd& dh, const VectorXd& q) {
  const SerialChainModel a(nominal), b(perturbedChain(nominal, dh));
  SerialChainData da(a), db(b);
  forwardKinematics(a, da, q);
  forwardKinematics(b, db, q);
  return poseDifference(da.tool_position, da.tool_rotation, db.tool_position, db.tool_rotation);
}

MatrixXd identification(const SerialChainParams& params, const VectorXd& q) {
  const SerialChainModel model(params);
  SerialChainData data(model);
  MatrixXd G(6, dhErrorCount(model.joints()));
  identificationJacobian(model, data, q, G);
  return G;
}

TEST(CarriageErrorModel, DhProductEqualsTheClosedFormForwardKinematics) {
  const SerialChainModel model(HybridParams::iwr().carriage);
  SerialChainData data(model);
  for (const VectorXd& q : carriageSamples()) {
    forwardKinematics(model, data, q);
    const double d1 = q(0), d2 = q(1), t3 = q(2), t4 = q(3);
    const Vector3d closed(kA1 + kA4 * std::sin(t4),
                          -d2 - kA3 * std::sin(t3) - kA4 * std::sin(t3) * std::cos(t4),
                          d1 + kA3 * std::cos(t3) + kA4 * std::cos(t3) * std::cos(t4));
    EXPECT_LT((data.tool_position - closed).norm(), 1e-14) << q.transpose();
    const Matrix3d& R = data.tool_rotation;
    EXPECT_NEAR(std::atan2(R(2, 1), R(1, 1)), t3, 1e-13);
  }
}

TEST(CarriageErrorModel, ClosedFormInverseKinematicsRoundTrips) {
  const SerialChainModel model(HybridParams::iwr().carriage);
  SerialChainData data(model);
  for (const VectorXd& q : carriageSamples()) {
    forwardKinematics(model, data, q);
    const Vector3d p = data.tool_position;
    const Matrix3d& R = data.tool_rotation;
    const double t3 = std::atan2(R(2, 1), R(1, 1));
    const double t4 = std::asin((p.x() - kA1) / kA4);
    const double d1 = p.z() - kA3 * std::cos(t3) - kA4 * std::cos(t3) * std::cos(t4);
    const double d2 = -p.y() - kA3 * std::sin(t3) - kA4 * std::sin(t3) * std::cos(t4);
    EXPECT_LT((Eigen::Vector4d(d1, d2, t3, t4) - q).norm(), 1e-12) << q.transpose();
  }
}

void expectMatchesFiniteDifferences(const SerialChainParams& params, const VectorXd& q) {
  const MatrixXd G = identification(params, q);
  const int m = static_cast<int>(G.cols());
  const double h = 1e-6;
  for (int k = 0; k < m; ++k) {
    VectorXd dh = VectorXd::Zero(m);
    dh(k) = h;
    const Vector6 fd = (endFrameError(params, dh, q) - endFrameError(params, -dh, q)) / (2 * h);
    EXPECT_LT((fd - G.col(k)).norm(), 1e-8)
        << "parameter " << k << " at q " << q.transpose() << "\nG " << G.col(k).transpose()
        << "\nfd " << fd.transpose();
  }
}

TEST(CarriageErrorModel, IdentificationJacobianMatchesThePerturbedChainForEachParameter) {
  for (const VectorXd& q : carriageSamples()) {
    expectMatchesFiniteDifferences(HybridParams::iwr().carriage, q);
  }
}

TEST(CarriageErrorModel, IdentificationJacobianHoldsForModifiedDhAndAToolOffset) {
  SerialChainParams puma = SerialChainParams::puma560();
  puma.tool_position = Vector3d(0.03, -0.02, 0.1);
  VectorXd q(6);
  q << 0.3, -0.7, 0.4, 1.1, -0.5, 0.9;
  expectMatchesFiniteDifferences(puma, q);
  puma.convention = SerialChainParams::Convention::Modified;
  expectMatchesFiniteDifferences(puma, q);
}

TEST(CarriageErrorModel, FirstOrderErrorIsExactToSecondOrder) {
  const SerialChainParams params = HybridParams::iwr().carriage;
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (const VectorXd& q : carriageSamples()) {
    const MatrixXd G = identification(params, q);
    VectorXd direction(16);
    for (int k = 0; k < 16; ++k) direction(k) = 1e-3 * n01(rng);
    const auto residual = [&](double s) {
      return (endFrameError(params, s * direction, q) - G * (s * direction)).norm();
    };
    // Halving the errors quarters the residual: the neglected terms are quadratic.
    const double ratio = residual(1.0) / residual(0.5);
    EXPECT_GT(ratio, 3.5);
    EXPECT_LT(ratio, 4.5);
    EXPECT_LT(residual(1.0), 0.05 * (G * direction).norm());
  }
}

TEST(CarriageErrorModel, PerturbedChainShiftsEachConstantByItsError) {
  const SerialChainParams nominal = HybridParams::iwr().carriage;
  VectorXd dh(16);
  for (int k = 0; k < 16; ++k) dh(k) = 0.001 * (k + 1);
  const SerialChainParams real = perturbedChain(nominal, dh);
  for (int i = 0; i < 4; ++i) {
    const auto& a = nominal.joints[static_cast<std::size_t>(i)];
    const auto& b = real.joints[static_cast<std::size_t>(i)];
    EXPECT_NEAR(b.theta - a.theta, dh(i), 1e-15);
    EXPECT_NEAR(b.d - a.d, dh(4 + i), 1e-15);
    EXPECT_NEAR(b.a - a.a, dh(8 + i), 1e-15);
    EXPECT_NEAR(b.alpha - a.alpha, dh(12 + i), 1e-15);
  }
  EXPECT_THROW(perturbedChain(nominal, VectorXd::Zero(15)), std::invalid_argument);
  const SerialChainModel model(nominal);
  SerialChainData data(model);
  MatrixXd wrong(6, 15);
  EXPECT_THROW(identificationJacobian(model, data, VectorXd::Zero(4), wrong),
               std::invalid_argument);
}

TEST(CarriageErrorModel, PoseDifferenceIsTheRotationVector) {
  const Matrix3d R = Eigen::AngleAxisd(0.4, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Vector3d w(0.01, -0.02, 0.015);
  const Matrix3d R_real = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * R;
  const Vector6 d = poseDifference(Vector3d(1, 2, 3), R, Vector3d(1.1, 2, 3), R_real);
  EXPECT_LT((d.tail<3>() - w).norm(), 1e-14);
  EXPECT_NEAR(d(0), 0.1, 1e-14);
}

}  // namespace
}  // namespace flexplan
