#include "dynamics/hybrid_serial_parallel/hybrid_serial_parallel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr double kDeg = std::numbers::pi / 180.0;

Matrix3d rotationExp(const Vector3d& w) {
  return w.norm() == 0.0 ? Matrix3d::Identity()
                         : Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
}

struct Configuration {
  VectorXd carriage_q;
  RigidPose platform;
};

/// Carriage joints over their ranges, platform a few cm off centre and up to ~10° tilted.
std::vector<Configuration> samples(int count = 6) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Configuration> out;
  for (int k = 0; k < count; ++k) {
    Configuration c;
    c.carriage_q.resize(4);
    c.carriage_q << 0.8 * u(rng), 0.5 * u(rng), std::numbers::pi * u(rng),
        (20 + 70 * u(rng)) * kDeg;
    const Vector3d w(0.3 * u(rng) - 0.15, 0.3 * u(rng) - 0.15, 0.4 * u(rng) - 0.2);
    c.platform = {Vector3d(0.1 * u(rng) - 0.05, 0.1 * u(rng) - 0.05, 0.45 + 0.1 * u(rng)),
                  rotationExp(w)};
    out.push_back(c);
  }
  return out;
}

/// The error magnitudes of the IWR study (reconstructed): 0.1 mm on legs, joint coordinates, a
/// and d; 0.01° on θ and α.
HybridErrors iwrMagnitudes(const HybridModel& model) {
  HybridErrors e = HybridErrors::zero(model);
  e.dh << VectorXd::Constant(4, 0.01 * kDeg), VectorXd::Constant(4, 1e-4),
      VectorXd::Constant(4, 1e-4), VectorXd::Constant(4, 0.01 * kDeg);
  e.legs.setConstant(1e-4);
  e.joints.setConstant(1e-4);
  return e;
}

HybridErrors randomErrors(const HybridModel& model, const HybridErrors& sigma, std::mt19937& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  HybridErrors e = sigma;
  for (auto& v : e.dh) v *= n01(rng);
  for (auto& v : e.legs) v *= n01(rng);
  for (auto& v : e.joints) v *= n01(rng);
  (void)model;
  return e;
}

HybridErrors scaled(HybridErrors e, double s) {
  e.dh *= s;
  e.legs *= s;
  e.joints *= s;
  return e;
}

HybridParams iwrWithTorch() {
  HybridParams p = HybridParams::iwr();
  p.tool_point = Vector3d(0.02, -0.03, 0.25);
  return p;
}

TEST(HybridSerialParallel, ForwardAndRedundantInverseKinematicsRoundTrip) {
  const HybridModel model(iwrWithTorch());
  HybridData data(model);
  for (const Configuration& c : samples()) {
    VectorXd q(10);
    q << c.carriage_q, hybridLegLengths(model, data, c.platform);
    const HybridPoses fk = hybridForwardKinematics(model, data, q, model.params().hexapod_home);
    ASSERT_TRUE(fk.converged);
    const RigidPose platform = hybridPlatformPose(model, data, c.carriage_q, fk.tool);
    EXPECT_LT((platform.position - c.platform.position).norm(), 1e-12);
    EXPECT_LT((platform.rotation - c.platform.rotation).norm(), 1e-12);
    EXPECT_LT((hybridLegLengths(model, data, platform) - q.tail<6>()).norm(), 1e-12);
    // The tool is the carriage frame carrying the platform and the torch point.
    const Vector3d expected =
        fk.carriage.position +
        fk.carriage.rotation *
            (c.platform.position + c.platform.rotation * model.params().tool_point);
    EXPECT_LT((fk.tool.position - expected).norm(), 1e-12);
  }
}

TEST(HybridSerialParallel, ToolJacobianMatchesFiniteDifferencesOfTheForwardKinematics) {
  const HybridModel model(iwrWithTorch());
  HybridData data(model);
  const double h = 1e-6;
  for (const Configuration& c : samples()) {
    VectorXd q(10);
    q << c.carriage_q, hybridLegLengths(model, data, c.platform);
    MatrixXd J(6, 10);
    hybridToolJacobian(model, data, c.carriage_q, c.platform, J);
    const RigidPose tool = hybridForwardKinematics(model, data, q, c.platform).tool;
    for (int k = 0; k < 10; ++k) {
      VectorXd qp = q, qm = q;
      qp(k) += h;
      qm(k) -= h;
      const RigidPose tp = hybridForwardKinematics(model, data, qp, c.platform).tool;
      const RigidPose tm = hybridForwardKinematics(model, data, qm, c.platform).tool;
      const Vector6d fd = (poseDifference(tool.position, tool.rotation, tp.position, tp.rotation) -
                           poseDifference(tool.position, tool.rotation, tm.position, tm.rotation)) /
                          (2 * h);
      EXPECT_LT((fd - J.col(k)).norm(), 1e-7) << "joint " << k;
    }
  }
}

TEST(HybridSerialParallel, ErrorMapsMatchThePerturbedHybridKinematicsForEachError) {
  const HybridModel model(iwrWithTorch());
  HybridData data(model);
  HybridErrorMaps maps;
  const double h = 1e-5;
  for (const Configuration& c : samples(3)) {
    hybridErrorMaps(model, data, c.carriage_q, c.platform, maps);
    const int m = model.dhErrors();
    for (int k = 0; k < m + 6 + 36; ++k) {
      HybridErrors e = HybridErrors::zero(model);
      if (k < m)
        e.dh(k) = h;
      else if (k < m + 6)
        e.legs(k - m) = h;
      else
        e.joints(k - m - 6) = h;
      const HybridPoseErrors first = firstOrderErrors(maps, e);
      const Vector6d fd = (exactErrors(model, c.carriage_q, c.platform, e).tool -
                           exactErrors(model, c.carriage_q, c.platform, scaled(e, -1.0)).tool) /
                          2;
      EXPECT_LT((fd - first.tool).norm(), 1e-6 * h) << "error source " << k;
    }
  }
}

TEST(HybridSerialParallel, CarriageErrorsAloneAreMovedByTheLeverArm) {
  const HybridModel model(iwrWithTorch());
  HybridData data(model);
  HybridErrorMaps maps;
  std::mt19937 rng(2);
  for (const Configuration& c : samples()) {
    hybridErrorMaps(model, data, c.carriage_q, c.platform, maps);
    HybridErrors e = randomErrors(model, iwrMagnitudes(model), rng);
    e.legs.setZero();
    e.joints.setZero();
    const HybridPoseErrors first = firstOrderErrors(maps, e);
    const HybridPoses poses = hybridPoses(model, data, c.carriage_q, c.platform);
    const Vector3d r = poses.tool.position - poses.carriage.position;
    EXPECT_LT(
        (first.tool.head<3>() - (first.carriage.head<3>() + first.carriage.tail<3>().cross(r)))
            .norm(),
        1e-18);
    EXPECT_LT((first.tool.tail<3>() - first.carriage.tail<3>()).norm(), 1e-18);
    EXPECT_LT(first.hexapod.norm(), 1e-20);
    const HybridPoseErrors exact = exactErrors(model, c.carriage_q, c.platform, e);
    EXPECT_LT((exact.tool - first.tool).norm(), 1e-3 * first.tool.norm());
  }
}

TEST(HybridSerialParallel, GoughStewartErrorsAloneAreRotatedIntoTheBaseFrame) {
  HybridParams params = HybridParams::iwr();  // tool at the platform origin
  const HybridModel model(params);
  HybridData data(model);
  HybridErrorMaps maps;
  std::mt19937 rng(4);
  for (const Configuration& c : samples()) {
    hybridErrorMaps(model, data, c.carriage_q, c.platform, maps);
    HybridErrors e = randomErrors(model, iwrMagnitudes(model), rng);
    e.dh.setZero();
    GoughStewartData hexapod_data(model.hexapod());
    evaluateKinematics(model.hexapod(), hexapod_data, c.platform.position, c.platform.rotation);
    Vector6d dXH;
    ASSERT_TRUE(geometryPoseError(hexapod_data, e.legs, e.joints, dXH));
    const Matrix3d R_C = hybridPoses(model, data, c.carriage_q, c.platform).carriage.rotation;
    const HybridPoseErrors first = firstOrderErrors(maps, e);
    EXPECT_LT((first.tool.head<3>() - R_C * dXH.head<3>()).norm(), 1e-18);
    EXPECT_LT((first.tool.tail<3>() - R_C * dXH.tail<3>()).norm(), 1e-18);
    // Second-order terms: the platform tilts by ~1e-3 rad over ~0.5 m legs.
    const HybridPoseErrors exact = exactErrors(model, c.carriage_q, c.platform, e);
    EXPECT_LT((exact.tool - first.tool).norm(), 5e-3 * first.tool.norm());
  }
}

TEST(HybridSerialParallel, ToolErrorIsNotTheSumOfCarriageAndGoughStewartErrors) {
  const HybridModel model(iwrWithTorch());
  HybridData data(model);
  HybridErrorMaps maps;
  std::mt19937 rng(8);
  const Configuration c = samples(1)[0];
  hybridErrorMaps(model, data, c.carriage_q, c.platform, maps);
  const HybridPoseErrors first =
      firstOrderErrors(maps, randomErrors(model, iwrMagnitudes(model), rng));
  EXPECT_LT((first.tool - first.carriage_at_tool - first.hexapod).norm(), 1e-18);
  // The difference from a plain sum is the carriage's rotation error acting on the lever arm.
  EXPECT_GT((first.tool - first.carriage - first.hexapod).head<3>().norm(), 1e-5);
}

TEST(HybridSerialParallel, WholeModelEqualsThePerturbedKinematicsToSecondOrder) {
  const HybridModel model(iwrWithTorch());
  HybridData data(model);
  HybridErrorMaps maps;
  std::mt19937 rng(13);
  for (const Configuration& c : samples()) {
    hybridErrorMaps(model, data, c.carriage_q, c.platform, maps);
    const HybridErrors e = randomErrors(model, scaled(iwrMagnitudes(model), 20.0), rng);
    const auto residual = [&](double s) {
      const HybridErrors es = scaled(e, s);
      return (exactErrors(model, c.carriage_q, c.platform, es).tool -
              firstOrderErrors(maps, es).tool)
          .norm();
    };
    const double ratio = residual(1.0) / residual(0.5);
    EXPECT_GT(ratio, 3.5);
    EXPECT_LT(ratio, 4.5);
  }
}

TEST(HybridSerialParallel, PropagatedCovarianceMatchesMonteCarloOnTheExactKinematics) {
  const HybridModel model(iwrWithTorch());
  HybridData data(model);
  HybridErrorMaps maps;
  const Configuration c = samples(2)[1];
  hybridErrorMaps(model, data, c.carriage_q, c.platform, maps);
  const HybridErrors sigma = iwrMagnitudes(model);
  const HybridCovariance cov = propagateCovariance(maps, sigma);
  std::mt19937 rng(17);
  const int n = 3000;
  Matrix6d sample = Matrix6d::Zero();
  for (int k = 0; k < n; ++k) {
    const Vector6d e =
        exactErrors(model, c.carriage_q, c.platform, randomErrors(model, sigma, rng)).tool;
    sample += e * e.transpose();
  }
  sample /= n;
  for (int i = 0; i < 6; ++i) {
    // 3000 samples: the standard deviation's sampling error is about 1.3 %.
    EXPECT_NEAR(std::sqrt(sample(i, i)), std::sqrt(cov.tool(i, i)),
                0.06 * std::sqrt(cov.tool(i, i)))
        << "component " << i;
  }
  EXPECT_LT((cov.tool - cov.carriage_at_tool - cov.hexapod).norm(), 1e-20);
}

TEST(HybridSerialParallel, EqualLegErrorsAtHomeMoveTheToolAlongTheGoughStewartAxis) {
  // The IWR hexapod at its home pose: equal leg errors δl lift the platform by δl·l/h along its
  // own axis, which the carriage turns into the base frame.
  const HybridModel model(HybridParams::iwr());
  HybridData data(model);
  const RigidPose home = model.params().hexapod_home;
  const VectorXd carriage_q = (VectorXd(4) << 0.3, 0.1, 1.2, 1.0).finished();
  HybridErrorMaps maps;
  hybridErrorMaps(model, data, carriage_q, home, maps);
  HybridErrors e = HybridErrors::zero(model);
  e.legs.setConstant(1e-4);
  const double l = hybridLegLengths(model, data, home)(0), h = home.position.z();
  const Matrix3d R_C = hybridPoses(model, data, carriage_q, home).carriage.rotation;
  const Vector6d tool = firstOrderErrors(maps, e).tool;
  EXPECT_LT((tool.head<3>() - R_C.col(2) * 1e-4 * l / h).norm(), 1e-18);
  EXPECT_LT(tool.tail<3>().norm(), 1e-18);
  const Vector6d exact = exactErrors(model, carriage_q, home, e).tool;
  EXPECT_LT((exact - tool).norm(), 5e-3 * tool.norm());
}

/// Regression: the IWR's errors at the start configuration of problems/iwr-accuracy.yaml as the
/// kind's earlier, self-contained hexapod code computed them (first order, exact, propagated
/// standard deviation of the tool; m, rad). The composed gough_stewart model must reproduce them
/// to round-off.
TEST(HybridSerialParallel, ReproducesTheEarlierStandaloneGoughStewartNumbers) {
  const HybridModel model(HybridParams::iwr());
  HybridData data(model);
  VectorXd q(10);
  q << 0.2, 0.2, std::numbers::pi / 2, std::numbers::pi / 2, Vector6d::Constant(0.5274);
  const HybridPoses poses = hybridForwardKinematics(model, data, q, model.params().hexapod_home);
  ASSERT_TRUE(poses.converged);
  HybridErrorMaps maps;
  hybridErrorMaps(model, data, q.head(4), poses.platform, maps);
  const HybridErrors e = iwrMagnitudes(model);
  const Vector6d tool = firstOrderErrors(maps, e).tool;
  const Vector6d exact = exactErrors(model, q.head(4), poses.platform, e).tool;
  const Vector6d tool_std = propagateCovariance(maps, e).tool.diagonal().cwiseSqrt();
  const Vector6d earlier_tool{6.734988335809469e-4, 1.1339836521345173e-4, 1.0103409161848615e-4,
                              5.235987755982988e-4, -3.49065850398866e-4,  5.235987755982986e-4};
  const Vector6d earlier_exact{6.734937089127868e-4, 1.1357612780327209e-4,  1.0107697015201977e-4,
                               5.235987716105533e-4, -3.4902016310245343e-4, 5.235987716107806e-4};
  const Vector6d earlier_std{4.7021576860910476e-4, 3.1701572450766054e-4, 4.8614168720444704e-4,
                             8.953717559787749e-4,  1.792919467977081e-3,  8.95371755978775e-4};
  EXPECT_LT((tool - earlier_tool).norm(), 1e-15);
  EXPECT_LT((exact - earlier_exact).norm(), 1e-14);
  EXPECT_LT((tool_std - earlier_std).norm(), 1e-15);
}

TEST(HybridSerialParallel, ValidateNamesTheSection) {
  HybridParams p = HybridParams::iwr();
  p.hexapod.legs[2].base_point = p.hexapod.legs[0].base_point;
  try {
    HybridModel model(p);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "hexapod.legs[2].base_point: coincides with legs[0].base_point");
  }
  HybridModel model(HybridParams::iwr());
  HybridData data(model);
  EXPECT_THROW(hybridForwardKinematics(model, data, VectorXd::Zero(9), RigidPose{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
