// ZYX Euler poses: R = Rz(α) Ry(β) Rx(γ) against Eigen's axis-angle product, angles back from R
// (ranges and the gimbal-lock convention), and the rate maps E, Ė, their inverse and the angular
// motion's partial derivatives against central finite differences.
#include "planning/trajectory/pose.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace flexplan {
namespace {

using std::numbers::pi;

Eigen::Matrix3d reference(const Eigen::Vector3d& abg) {
  return (Eigen::AngleAxisd(abg(0), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(abg(1), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(abg(2), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// Random angles with α, γ in (-π, π) and β in (-π/2, π/2) away from gimbal lock.
std::vector<Eigen::Vector3d> randomAngles(unsigned seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> around(-pi, pi), tilt(-1.5, 1.5);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < count; ++i) out.emplace_back(around(rng), tilt(rng), around(rng));
  return out;
}

Eigen::Vector3d randomVector(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return {n(rng), n(rng), n(rng)};
}

/// ω from Ṙ Rᵀ = [ω]× (the skew part, central differences of R along ψ(t)).
template <class Angles>
Eigen::Vector3d angularVelocityByDifferences(Angles psi, double t, double h) {
  const Eigen::Matrix3d rdot =
      (rotationFromZYX(psi(t + h)) - rotationFromZYX(psi(t - h))) / (2 * h);
  const Eigen::Matrix3d w = rdot * rotationFromZYX(psi(t)).transpose();
  return {0.5 * (w(2, 1) - w(1, 2)), 0.5 * (w(0, 2) - w(2, 0)), 0.5 * (w(1, 0) - w(0, 1))};
}

TEST(RotationFromZYX, IsTheProductOfTheThreeAxisRotations) {
  for (const Eigen::Vector3d& abg : randomAngles(1, 50)) {
    const Eigen::Matrix3d r = rotationFromZYX(abg);
    EXPECT_TRUE(r.isApprox(reference(abg), 1e-14)) << abg.transpose();
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    EXPECT_TRUE((r * r.transpose()).isIdentity(1e-14));
  }
  EXPECT_TRUE(rotationFromZYX(Eigen::Vector3d::Zero()).isIdentity(0.0));
  // A quarter turn about z takes x to y.
  EXPECT_TRUE((rotationFromZYX(Eigen::Vector3d(pi / 2, 0, 0)) * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-15));
}

TEST(ZyxFromRotation, RoundTripsWithinItsRanges) {
  for (const Eigen::Vector3d& abg : randomAngles(2, 200)) {
    const Eigen::Vector3d back = zyxFromRotation(rotationFromZYX(abg));
    EXPECT_TRUE(back.isApprox(abg, 1e-12)) << abg.transpose() << " -> " << back.transpose();
  }
  // Outside the ranges the angles come back as the equivalent ones inside: (α, β, γ) and
  // (α + π, π - β, γ + π) are the same rotation.
  const Eigen::Vector3d wide(0.3, 2.0, -0.4);
  const Eigen::Vector3d back = zyxFromRotation(rotationFromZYX(wide));
  EXPECT_NEAR(back(0), 0.3 - pi, 1e-12);
  EXPECT_NEAR(back(1), pi - 2.0, 1e-12);
  EXPECT_NEAR(back(2), -0.4 + pi, 1e-12);
  EXPECT_TRUE(rotationFromZYX(back).isApprox(rotationFromZYX(wide), 1e-12));
}

TEST(ZyxFromRotation, GimbalLockPutsTheWholeTurnIntoAlpha) {
  // β = +π/2: only α - γ is determined; β = -π/2: only α + γ.
  const Eigen::Vector3d up = zyxFromRotation(rotationFromZYX(Eigen::Vector3d(0.7, pi / 2, 0.2)));
  EXPECT_NEAR(up(0), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(up(1), pi / 2);
  EXPECT_EQ(up(2), 0.0);
  const Eigen::Vector3d down = zyxFromRotation(rotationFromZYX(Eigen::Vector3d(0.7, -pi / 2, 0.2)));
  EXPECT_NEAR(down(0), 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(down(1), -pi / 2);
  EXPECT_EQ(down(2), 0.0);
  for (const double beta : {pi / 2, -pi / 2}) {
    const Eigen::Matrix3d r = rotationFromZYX(Eigen::Vector3d(-2.0, beta, 1.1));
    EXPECT_TRUE(rotationFromZYX(zyxFromRotation(r)).isApprox(r, 1e-12)) << beta;
  }
}

TEST(PoseCoordinates, RoundTripThroughAPose) {
  PoseCoordinates s;
  s << 0.5, -1.0, 2.0, 0.3, -0.4, 1.2;
  const Pose pose = poseFromCoordinates(s);
  EXPECT_EQ(pose.position, Eigen::Vector3d(0.5, -1.0, 2.0));
  EXPECT_TRUE(pose.rotation.isApprox(reference(s.tail<3>()), 1e-14));
  EXPECT_TRUE(coordinatesFromPose(pose).isApprox(s, 1e-12));
  EXPECT_TRUE(coordinatesFromPose(Pose{}).isZero(0.0));
}

TEST(ZyxRateMap, MapsAngleRatesToTheAngularVelocityOfR) {
  std::mt19937 rng(3);
  for (const Eigen::Vector3d& abg : randomAngles(4, 30)) {
    const Eigen::Vector3d rate = randomVector(rng);
    const auto psi = [&](double t) -> Eigen::Vector3d { return abg + t * rate; };
    const Eigen::Vector3d omega = angularVelocityByDifferences(psi, 0.0, 1e-6);
    EXPECT_TRUE((zyxRateMap(abg) * rate).isApprox(omega, 1e-8)) << abg.transpose();
  }
  // E's columns are the axes: base z, the once-turned y, the twice-turned x.
  const Eigen::Vector3d abg(0.4, -0.3, 0.9);
  const Eigen::Matrix3d e = zyxRateMap(abg);
  EXPECT_TRUE(e.col(0).isApprox(Eigen::Vector3d::UnitZ(), 0.0));
  EXPECT_TRUE(e.col(1).isApprox(reference({abg(0), 0.0, 0.0}) * Eigen::Vector3d::UnitY(), 1e-15));
  EXPECT_TRUE(
      e.col(2).isApprox(reference({abg(0), abg(1), 0.0}) * Eigen::Vector3d::UnitX(), 1e-15));
  EXPECT_NEAR(e.determinant(), -std::cos(abg(1)), 1e-15);
}

TEST(ZyxRateMapDerivative, IsTheTimeDerivativeOfE) {
  std::mt19937 rng(5);
  const double h = 1e-6;
  for (const Eigen::Vector3d& abg : randomAngles(6, 30)) {
    const Eigen::Vector3d rate = randomVector(rng);
    const Eigen::Matrix3d by_differences =
        (zyxRateMap(abg + h * rate) - zyxRateMap(abg - h * rate)) / (2 * h);
    EXPECT_TRUE(zyxRateMapDerivative(abg, rate).isApprox(by_differences, 1e-8)) << abg.transpose();
  }
  // E does not depend on γ.
  EXPECT_TRUE(
      zyxRateMapDerivative(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0, 0, 5)).isZero(0.0));
}

TEST(ZyxRateFromAngularVelocity, InvertsEAwayFromGimbalLock) {
  std::mt19937 rng(7);
  for (const Eigen::Vector3d& abg : randomAngles(8, 50)) {
    const Eigen::Vector3d omega = randomVector(rng);
    const Eigen::Vector3d rate = zyxRateFromAngularVelocity(abg, omega);
    EXPECT_TRUE((zyxRateMap(abg) * rate).isApprox(omega, 1e-12)) << abg.transpose();
  }
  // A turn about the base z is a pure α rate.
  EXPECT_TRUE(zyxRateFromAngularVelocity(Eigen::Vector3d(0.3, 0.4, 0.5), Eigen::Vector3d(0, 0, 2))
                  .isApprox(Eigen::Vector3d(2, 0, 0), 1e-15));
}

TEST(ZyxRateFromAngularVelocity, ThrowsAtGimbalLock) {
  try {
    zyxRateFromAngularVelocity(Eigen::Vector3d(0.1, pi / 2, 0.0), Eigen::Vector3d(1, 0, 0));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("zyxRateFromAngularVelocity: expected |cos β| >= "));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("(away from gimbal lock), got β = 1.570796 rad"));
  }
  EXPECT_THROW(zyxRateFromAngularVelocity(Eigen::Vector3d(0, -pi / 2, 0), Eigen::Vector3d::Zero()),
               std::invalid_argument);
  EXPECT_NO_THROW(
      zyxRateFromAngularVelocity(Eigen::Vector3d(0, pi / 2 - 1e-6, 0), Eigen::Vector3d::Zero()));
}

TEST(ZyxAngularMotion, OmegaAndItsRateMatchDifferencesAlongAPath) {
  std::mt19937 rng(9);
  for (const Eigen::Vector3d& abg : randomAngles(10, 20)) {
    const Eigen::Vector3d rate = randomVector(rng), acceleration = randomVector(rng);
    const auto psi = [&](double t) -> Eigen::Vector3d {
      return abg + t * rate + 0.5 * t * t * acceleration;
    };
    const ZyxAngularMotion m = zyxAngularMotion(abg, rate, acceleration);
    EXPECT_TRUE(m.rate_map.isApprox(zyxRateMap(abg), 0.0));
    EXPECT_TRUE(m.rate_map_derivative.isApprox(zyxRateMapDerivative(abg, rate), 1e-15));
    EXPECT_TRUE(m.omega.isApprox(angularVelocityByDifferences(psi, 0.0, 1e-6), 1e-8));
    // ω̇ by differences of ω along the path (ω itself from E, exact).
    const double h = 1e-5;
    const auto omega = [&](double t) -> Eigen::Vector3d {
      const Eigen::Vector3d rate_t = rate + t * acceleration;
      return zyxRateMap(psi(t)) * rate_t;
    };
    const Eigen::Vector3d omega_dot = (omega(h) - omega(-h)) / (2 * h);
    EXPECT_TRUE(m.omega_dot.isApprox(omega_dot, 1e-8)) << abg.transpose();
  }
}

TEST(ZyxAngularMotion, PartialDerivativesMatchDifferences) {
  std::mt19937 rng(11);
  const double h = 1e-6;
  for (const Eigen::Vector3d& abg : randomAngles(12, 20)) {
    const Eigen::Vector3d rate = randomVector(rng), acceleration = randomVector(rng);
    const ZyxAngularMotion m = zyxAngularMotion(abg, rate, acceleration);
    Eigen::Matrix3d dw_dpsi, dwdot_dpsi, dwdot_drate, dwdot_dacc, dw_drate;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(i);
      const ZyxAngularMotion pa = zyxAngularMotion(abg + d, rate, acceleration),
                             ma = zyxAngularMotion(abg - d, rate, acceleration);
      const ZyxAngularMotion pr = zyxAngularMotion(abg, rate + d, acceleration),
                             mr = zyxAngularMotion(abg, rate - d, acceleration);
      const ZyxAngularMotion pc = zyxAngularMotion(abg, rate, acceleration + d),
                             mc = zyxAngularMotion(abg, rate, acceleration - d);
      dw_dpsi.col(i) = (pa.omega - ma.omega) / (2 * h);
      dwdot_dpsi.col(i) = (pa.omega_dot - ma.omega_dot) / (2 * h);
      dw_drate.col(i) = (pr.omega - mr.omega) / (2 * h);
      dwdot_drate.col(i) = (pr.omega_dot - mr.omega_dot) / (2 * h);
      dwdot_dacc.col(i) = (pc.omega_dot - mc.omega_dot) / (2 * h);
      EXPECT_EQ(pc.omega, mc.omega);  // ∂ω/∂ψ̈ = 0
    }
    const double tol = 1e-7;
    EXPECT_LT((m.domega_dangles - dw_dpsi).norm(), tol) << abg.transpose();
    EXPECT_LT((m.domega_dot_dangles - dwdot_dpsi).norm(), tol) << abg.transpose();
    EXPECT_LT((m.domega_dot_drates - dwdot_drate).norm(), tol) << abg.transpose();
    EXPECT_LT((m.rate_map - dw_drate).norm(), tol);    // ∂ω/∂ψ̇ = E
    EXPECT_LT((m.rate_map - dwdot_dacc).norm(), tol);  // ∂ω̇/∂ψ̈ = E
    EXPECT_TRUE(m.domega_dangles.col(2).isZero(0.0));  // nothing depends on γ
    EXPECT_TRUE(m.domega_dot_dangles.col(2).isZero(0.0));
  }
}

}  // namespace
}  // namespace flexplan
