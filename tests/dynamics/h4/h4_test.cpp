#include "dynamics/h4/h4.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace flexplan {
namespace {

using std::numbers::pi;

H4Vector pose(double x, double y, double z, double theta) { return H4Vector(x, y, z, theta); }

// Poses of the accuracy grid's corners and centre (m, rad).
std::vector<H4Vector> samplePoses() {
  std::vector<H4Vector> poses;
  for (double x : {-0.1, 0.1})
    for (double y : {-0.1, 0.1})
      for (double z : {-0.6, -0.4})
        for (double th : {-pi / 12, pi / 12}) poses.push_back(pose(x, y, z, th));
  poses.push_back(pose(0, 0, -0.5, 0));
  return poses;
}

double wrap(double a) { return std::remainder(a, 2.0 * pi); }

H4Params withBranches(int s) {
  H4Params p = H4Params::reconstructed();
  p.branch = {s, s, s, s};
  return p;
}

TEST(H4, InverseKinematicsResidualsAtMachinePrecisionOnBothBranches) {
  for (int s : {1, -1}) {
    const H4Model model(withBranches(s));
    for (const H4Vector& X : samplePoses()) {
      H4Vector q, qh;
      ASSERT_EQ(model.inverseKinematics(X, q), H4Status::Ok);
      EXPECT_LT(model.rodResiduals(q, X).cwiseAbs().maxCoeff(), 1e-13);
      ASSERT_EQ(model.inverseKinematicsHalfAngle(X, qh), H4Status::Ok);
      for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(wrap(q[i] - qh[i]), 0.0, 1e-12) << "branch " << s << " arm " << i;
    }
  }
}

TEST(H4, BranchesGiveDifferentElbows) {
  const H4Model up(withBranches(1)), down(withBranches(-1));
  H4Vector q1, q2;
  ASSERT_EQ(up.inverseKinematics(pose(0, 0, -0.5, 0), q1), H4Status::Ok);
  ASSERT_EQ(down.inverseKinematics(pose(0, 0, -0.5, 0), q2), H4Status::Ok);
  EXPECT_GT((q1 - q2).cwiseAbs().minCoeff(), 0.5);
}

TEST(H4, OutsideTheWorkspaceIsReported) {
  const H4Model model(H4Params::reconstructed());
  H4Vector q;
  EXPECT_EQ(model.inverseKinematics(pose(0, 0, -1.0, 0), q), H4Status::OutsideWorkspace);
  EXPECT_EQ(model.inverseKinematicsHalfAngle(pose(0, 0, -1.0, 0), q), H4Status::OutsideWorkspace);
}

TEST(H4, HalfAngleFormReportsGPlusMZero) {
  // Bisect z on arm 1 for G + M = 0 (it changes sign between a low and a high pose).
  const H4Model model(H4Params::reconstructed());
  auto gm = [&](double z) {
    const Eigen::Vector3d c = model.ikCoefficients(pose(-0.25, 0, z, 0), 0);
    return c[2] + c[0];
  };
  double lo = -0.05, hi = -0.6;
  ASSERT_LT(gm(lo) * gm(hi), 0.0);
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (gm(mid) * gm(lo) > 0.0 ? lo : hi) = mid;
  }
  ASSERT_LT(std::abs(gm(lo)), 1e-12);
  H4Vector q;
  const H4Status robust = model.inverseKinematics(pose(-0.25, 0, lo, 0), q);
  EXPECT_EQ(model.inverseKinematicsHalfAngle(pose(-0.25, 0, lo, 0), q),
            robust == H4Status::Ok ? H4Status::HalfAngleSingular : H4Status::OutsideWorkspace);
}

TEST(H4, ForwardKinematicsRoundTrip) {
  const H4Model model(H4Params::reconstructed());
  H4Data data;
  for (const H4Vector& X : samplePoses()) {
    H4Vector q;
    ASSERT_EQ(model.inverseKinematics(X, q), H4Status::Ok);
    H4Vector Xfk = pose(0, 0, -0.5, 0);
    ASSERT_EQ(model.forwardKinematics(q, Xfk, data), H4Status::Ok);
    EXPECT_LT((Xfk - X).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(data.fk_iterations, 10);
  }
}

TEST(H4, ForwardKinematicsReportsNonConvergence) {
  const H4Model model(H4Params::reconstructed());
  H4Data data;
  H4Vector X = pose(0, 0, -0.5, 0);
  const H4Status status = model.forwardKinematics(H4Vector::Constant(-3.0), X, data, 1e-14, 3);
  EXPECT_NE(status, H4Status::Ok);
}

TEST(H4, JacobianMatchesFiniteDifferencesOfForwardKinematics) {
  const H4Model model(H4Params::reconstructed());
  H4Data data;
  for (const H4Vector& X : samplePoses()) {
    H4Vector q;
    ASSERT_EQ(model.inverseKinematics(X, q), H4Status::Ok);
    model.jacobians(q, X, data);
    const H4Matrix J = data.J;
    H4Matrix Jfd;
    const double h = 1e-6;
    for (int k = 0; k < 4; ++k) {
      H4Vector qp = q, qm = q, Xp = X, Xm = X;
      qp[k] += h;
      qm[k] -= h;
      ASSERT_EQ(model.forwardKinematics(qp, Xp, data), H4Status::Ok);
      ASSERT_EQ(model.forwardKinematics(qm, Xm, data), H4Status::Ok);
      Jfd.col(k) = (Xp - Xm) / (2 * h);
    }
    EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-7 * (1 + J.cwiseAbs().maxCoeff())) << J << "\n\n"
                                                                                     << Jfd;
  }
}

TEST(H4, ConvectiveTermMatchesSecondDifferences) {
  const H4Model model(H4Params::reconstructed());
  H4Data data;
  H4Vector q0;
  const H4Vector X0 = pose(0.03, -0.04, -0.48, 0.1);
  ASSERT_EQ(model.inverseKinematics(X0, q0), H4Status::Ok);
  const H4Vector qd(0.7, -0.4, 1.1, -0.9), qdd(2.0, -1.0, 0.5, 3.0);
  auto Xat = [&](double t) {
    H4Vector X = X0;
    EXPECT_EQ(model.forwardKinematics(q0 + qd * t + 0.5 * qdd * t * t, X, data), H4Status::Ok);
    return X;
  };
  const double h = 1e-4;
  const H4Vector Xdd_fd = (Xat(h) - 2 * X0 + Xat(-h)) / (h * h);
  model.jacobians(q0, X0, data);
  const H4Vector Xd = data.J * qd;
  const H4Vector Xdd = data.Jx.partialPivLu().solve(data.Jq * qdd - model.convective(data, qd, Xd));
  EXPECT_LT((Xdd - Xdd_fd).cwiseAbs().maxCoeff(), 1e-5 * (1 + Xdd.cwiseAbs().maxCoeff()));
}

TEST(H4, PseudoInverseClosedFormEqualsEigens) {
  const H4Model model(H4Params::reconstructed());
  H4Data data;
  H4Vector q;
  const H4Vector X = pose(0.05, 0.1, -0.45, -0.2);
  ASSERT_EQ(model.inverseKinematics(X, q), H4Status::Ok);
  model.jacobians(q, X, data);
  const Eigen::Matrix<double, 1, 4> j = data.J.row(3);
  Eigen::Matrix<double, 5, 4> M;
  M << H4Matrix::Identity(), j;
  const Eigen::Matrix<double, 4, 5> Mplus = M.completeOrthogonalDecomposition().pseudoInverse();
  const H4Vector dq(1e-3, -2e-3, 0.5e-3, 3e-3);
  const double dtheta = -4e-3;
  Eigen::Matrix<double, 5, 1> e;
  e << dq, dtheta;
  EXPECT_LT((redundantCorrection(j, dq, dtheta) - Mplus * e).cwiseAbs().maxCoeff(), 1e-15);
  // A consistent extended error (Δθ = j Δq) passes unchanged.
  EXPECT_LT((redundantCorrection(j, dq, (j * dq)(0)) - dq).cwiseAbs().maxCoeff(), 1e-18);
  // A pure θ error b maps to jᵀ b / (1 + ‖j‖²), which changes θ by ‖j‖² b / (1 + ‖j‖²).
  const H4Vector pure = redundantCorrection(j, H4Vector::Zero(), dtheta);
  EXPECT_NEAR((j * pure)(0), j.squaredNorm() / (1 + j.squaredNorm()) * dtheta, 1e-15);
}

TEST(H4, SingularityMeasuresAreFiniteInsideTheGrid) {
  const H4Model model(H4Params::reconstructed());
  H4Data data;
  for (const H4Vector& X : samplePoses()) {
    H4Vector q;
    ASSERT_EQ(model.inverseKinematics(X, q), H4Status::Ok);
    model.jacobians(q, X, data);
    const H4Singularity s = singularityMeasures(data);
    EXPECT_GT(s.det_jx, 1e-6);
    EXPECT_GT(s.det_jq, 1e-6);
    EXPECT_LT(s.condition, 1000.0);
    EXPECT_GE(s.condition, 1.0);
  }
}

class H4Dynamics : public ::testing::Test {
 protected:
  H4Model model{H4Params::reconstructed()};
  H4Data data;
  H4Vector q, X = pose(0.04, -0.03, -0.52, 0.12);
  void SetUp() override { ASSERT_EQ(model.inverseKinematics(X, q), H4Status::Ok); }
};

TEST_F(H4Dynamics, InverseThenForwardDynamicsRoundTrip) {
  const H4Vector qd(0.5, -1.0, 0.8, -0.3), qdd(10.0, -5.0, 3.0, 7.0);
  H4Vector tau, back;
  model.inverseDynamics(q, X, qd, qdd, data, tau);
  model.forwardDynamics(q, X, qd, tau, data, back);
  EXPECT_LT((back - qdd).cwiseAbs().maxCoeff(), 1e-10 * qdd.cwiseAbs().maxCoeff());
}

TEST_F(H4Dynamics, GravityTorqueIsTheGradientOfThePotential) {
  H4Vector tau;
  model.inverseDynamics(q, X, H4Vector::Zero(), H4Vector::Zero(), data, tau);
  const double h = 1e-6;
  for (int k = 0; k < 4; ++k) {
    H4Vector qp = q, qm = q, Xp = X, Xm = X;
    qp[k] += h;
    qm[k] -= h;
    ASSERT_EQ(model.forwardKinematics(qp, Xp, data), H4Status::Ok);
    ASSERT_EQ(model.forwardKinematics(qm, Xm, data), H4Status::Ok);
    const double dV = (model.energy(qp, Xp, H4Vector::Zero(), data) -
                       model.energy(qm, Xm, H4Vector::Zero(), data)) /
                      (2 * h);
    EXPECT_NEAR(tau[k], dV, 1e-6 * (1 + std::abs(dV)));
  }
}

// The power balance dE/dt = τᵀq̇ along a free-running RK4 motion under constant torques.
TEST_F(H4Dynamics, EnergyBalanceAlongASimulatedMotion) {
  const H4Vector tau(0.5, -0.3, 0.2, 0.1);
  H4Vector qs = q, qd = H4Vector(0.2, -0.1, 0.3, 0.0), Xs = X;
  auto accel = [&](const H4Vector& qq, const H4Vector& vv) {
    H4Vector Xg = Xs, a;
    EXPECT_EQ(model.forwardKinematics(qq, Xg, data), H4Status::Ok);
    model.forwardDynamics(qq, Xg, vv, tau, data, a);
    return a;
  };
  const double E0 = model.energy(qs, Xs, qd, data);
  const double dt = 1e-4;
  double work = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const H4Vector k1q = qd, k1v = accel(qs, qd);
    const H4Vector k2q = qd + 0.5 * dt * k1v, k2v = accel(qs + 0.5 * dt * k1q, k2q);
    const H4Vector k3q = qd + 0.5 * dt * k2v, k3v = accel(qs + 0.5 * dt * k2q, k3q);
    const H4Vector k4q = qd + dt * k3v, k4v = accel(qs + dt * k3q, k4q);
    // The work of constant τ is τᵀ Δq exactly.
    const H4Vector dq = dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    work += tau.dot(dq);
    qs += dq;
    qd += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    ASSERT_EQ(model.forwardKinematics(qs, Xs, data), H4Status::Ok);
  }
  const double E1 = model.energy(qs, Xs, qd, data);
  EXPECT_GT(std::abs(E1 - E0), 1e-3) << "the motion must exchange energy for the check to bite";
  EXPECT_NEAR(E1 - E0, work, 1e-8 * (1 + std::abs(work)));
}

TEST(H4, ValidationNamesTheField) {
  H4Params p = H4Params::reconstructed();
  p.arm_length[2] = -1;
  try {
    H4Model model(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("arm_length[2]"), std::string::npos) << e.what();
  }
  p = H4Params::reconstructed();
  p.branch[1] = 0;
  EXPECT_THROW(H4Model{p}, std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
