// The tangents of the prescribed-motion equations and the endpoint Jacobians against central
// differences of the value functions they differentiate (flexible_chain.hpp), which are verified
// on their own in flexible_chain_test.cpp.
#include "dynamics/flexible_chain/flexible_chain_derivatives.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>

#include "support/flexible_chain_arms.hpp"

namespace flexplan {
namespace {

using testing::aluminiumStrip;
using testing::modal;
using testing::seedArm;

// Unequal links, element counts and rotary inertias, so index or ordering slips cannot cancel.
FlexibleChainParams irregularArm() {
  FlexibleChainParams p;
  p.hub_inertia = {1.5e-3, 0.0, 0.7e-3};
  p.links = {aluminiumStrip(0.3, 2), aluminiumStrip(0.2, 3), aluminiumStrip(0.15, 1)};
  p.links[0].tip_mass = 0.2;
  p.links[0].tip_inertia = 3e-4;
  p.links[1].tip_mass = 0.05;
  p.payload_mass = 0.08;
  p.payload_inertia = 1e-4;
  return p;
}

Eigen::MatrixXd randomMatrix(int rows, int cols, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) m(i, j) = u(rng);
  }
  return m;
}

// A state with realistic elastic coordinates (mm, mrad) and all rates non-zero.
struct State {
  Eigen::VectorXd q, qd, qdd, phi, phid;
};
State randomState(const FlexibleChainModel& model, std::mt19937& rng) {
  const int n = model.nq(), nf = model.nf();
  return {randomMatrix(n, 1, rng, 2.0), randomMatrix(n, 1, rng, 3.0), randomMatrix(n, 1, rng, 20.0),
          randomMatrix(nf, 1, rng, 1e-3), randomMatrix(nf, 1, rng, 0.5)};
}

struct Directions {
  Eigen::MatrixXd dq, dqd, dqdd, dphi, dphid;
  Directions col(int j) const {
    return {dq.col(j), dqd.col(j), dqdd.col(j), dphi.col(j), dphid.col(j)};
  }
};
Directions randomDirections(const FlexibleChainModel& model, int d, std::mt19937& rng) {
  const int n = model.nq(), nf = model.nf();
  return {randomMatrix(n, d, rng, 1.0), randomMatrix(n, d, rng, 1.0), randomMatrix(n, d, rng, 10.0),
          randomMatrix(nf, d, rng, 1e-3), randomMatrix(nf, d, rng, 0.5)};
}

struct Tangents {
  Eigen::VectorXd phidd, tau;
  Eigen::MatrixXd dphidd, dtau;
};
Tangents tangents(const FlexibleChainModel& model, FlexibleChainData& data,
                  FlexibleChainTangentData& tangent, const State& s, const Directions& v,
                  bool with_tau = true) {
  const int n = model.nq(), nf = model.nf();
  const auto d = v.dq.cols();
  Tangents out{Eigen::VectorXd(nf), Eigen::VectorXd(with_tau ? n : 0), Eigen::MatrixXd(nf, d),
               Eigen::MatrixXd(n, with_tau ? d : 0)};
  prescribedMotionTangent(model, data, tangent, s.q, s.qd, s.qdd, s.phi, s.phid, v.dq, v.dqd,
                          v.dqdd, v.dphi, v.dphid, out.phidd, out.tau, out.dphidd, out.dtau);
  return out;
}

// [Φ̈; τ] at the state moved by `step` along direction column j.
Eigen::VectorXd valueAlong(const FlexibleChainModel& model, FlexibleChainData& data, const State& s,
                           const Directions& v, int j, double step) {
  const int n = model.nq(), nf = model.nf();
  Eigen::VectorXd phidd(nf), tau(n);
  prescribedMotion(model, data, s.q + step * v.dq.col(j), s.qd + step * v.dqd.col(j),
                   s.qdd + step * v.dqdd.col(j), s.phi + step * v.dphi.col(j),
                   s.phid + step * v.dphid.col(j), phidd, tau);
  Eigen::VectorXd out(nf + n);
  out << phidd, tau;
  return out;
}

double relativeError(const Eigen::VectorXd& actual, const Eigen::VectorXd& expected) {
  return (actual - expected).norm() / expected.norm();
}

// Four directions: everything, the joints only, the rates only, the elastic positions only. The
// stiffness term K δΦ dominates a full direction's δΦ̈, so the partial ones are what expose the
// inertial, gyroscopic, gravity and damping terms.
Directions structuredDirections(const FlexibleChainModel& model, std::mt19937& rng) {
  Directions v = randomDirections(model, 4, rng);
  v.dphi.col(1).setZero();
  v.dphid.col(1).setZero();
  v.dq.col(2).setZero();
  v.dqdd.col(2).setZero();
  v.dphi.col(2).setZero();
  v.dq.col(3).setZero();
  v.dqd.col(3).setZero();
  v.dqdd.col(3).setZero();
  v.dphid.col(3).setZero();
  return v;
}

// Every direction's tangent against the five-point central difference of prescribedMotion()
// (error O(h⁴)). The steps are large because Φ̈'s stiff part, ~1e7 here, brings round-off ε|Φ̈|/h
// into tangents much smaller than Φ̈. Along the rates alone the equations are exactly quadratic,
// so the stencil is exact for any step. Measured worst: 8e-8 relative (τ along the rates).
void expectTangentsMatchDifferences(const FlexibleChainParams& params, unsigned seed) {
  const FlexibleChainModel model(params);
  FlexibleChainData data(model);
  FlexibleChainTangentData tangent(model, 4);
  std::mt19937 rng(seed);
  const int nf = model.nf();
  for (int trial = 0; trial < 3; ++trial) {
    const State s = randomState(model, rng);
    const Directions v = structuredDirections(model, rng);
    const Tangents t = tangents(model, data, tangent, s, v);
    for (int j = 0; j < 4; ++j) {
      const double h = j == 2 ? 1.0 : 1e-3;
      auto f = [&](double step) { return valueAlong(model, data, s, v, j, step); };
      const Eigen::VectorXd fd = (8.0 * (f(h) - f(-h)) - (f(2 * h) - f(-2 * h))) / (12 * h);
      EXPECT_LT(relativeError(t.dphidd.col(j), fd.head(nf)), 1e-6)
          << "trial " << trial << " dir " << j;
      EXPECT_LT(relativeError(t.dtau.col(j), fd.tail(model.nq())), 1e-6)
          << "trial " << trial << " dir " << j;
    }
  }
}

TEST(FlexibleChainDerivatives, TangentsMatchDifferencesDampedWithGravity) {
  FlexibleChainParams p = seedArm();
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  p.damping_alpha = 0.5;
  p.damping_beta = 1e-3;
  expectTangentsMatchDifferences(p, 1);
}

TEST(FlexibleChainDerivatives, TangentsMatchDifferencesSeedArmWithoutGravity) {
  expectTangentsMatchDifferences(seedArm(), 2);
}

TEST(FlexibleChainDerivatives, TangentsMatchDifferencesIrregularArm) {
  FlexibleChainParams p = irregularArm();
  p.gravity = Eigen::Vector2d(2.0, -9.81);
  p.damping_alpha = 2.0;
  p.damping_beta = 5e-4;
  expectTangentsMatchDifferences(p, 3);
  p.gravity.setZero();
  p.damping_alpha = 0.0;
  expectTangentsMatchDifferences(p, 4);
}

// The modal model's tangents: the same code on rows over the mode shapes (dense in each link's
// block), checked like the FE model's.
TEST(FlexibleChainDerivatives, TangentsMatchDifferencesModal) {
  FlexibleChainParams p = irregularArm();
  p.gravity = Eigen::Vector2d(2.0, -9.81);
  p.damping_alpha = 2.0;
  p.damping_beta = 5e-4;
  expectTangentsMatchDifferences(modal(p, 2), 13);
  expectTangentsMatchDifferences(modal(seedArm(), 3), 14);
}

// The Newton Jacobian [∂Φ̈/∂Φ, ∂Φ̈/∂Φ̇], column by column, against five-point differences of
// prescribedMotion() along each unit direction of (Φ, Φ̇), the joints held fixed.
void expectStateJacobianMatchesDifferences(const FlexibleChainParams& params, unsigned seed) {
  const FlexibleChainModel model(params);
  FlexibleChainData data(model);
  PrescribedMotionJacobianData work(model);
  std::mt19937 rng(seed);
  const int n = model.nq(), nf = model.nf();
  const State s = randomState(model, rng);
  Eigen::MatrixXd J(nf, 2 * nf);
  prescribedMotionStateJacobian(model, data, work, s.q, s.qd, s.qdd, s.phi, s.phid, J);
  Directions unit{Eigen::MatrixXd::Zero(n, 2 * nf), Eigen::MatrixXd::Zero(n, 2 * nf),
                  Eigen::MatrixXd::Zero(n, 2 * nf), Eigen::MatrixXd::Zero(nf, 2 * nf),
                  Eigen::MatrixXd::Zero(nf, 2 * nf)};
  unit.dphi.leftCols(nf).setIdentity();
  unit.dphid.rightCols(nf).setIdentity();
  Eigen::MatrixXd fd(nf, 2 * nf);
  for (int j = 0; j < 2 * nf; ++j) {
    const double h = j < nf ? 1e-5 : 1e-2;
    auto f = [&](double step) -> Eigen::VectorXd {
      return valueAlong(model, data, s, unit, j, step).head(nf);
    };
    fd.col(j) = (8.0 * (f(h) - f(-h)) - (f(2 * h) - f(-2 * h))) / (12 * h);
  }
  // Undamped, many ∂Φ̈/∂Φ̇ columns vanish (only the gyroscopic terms remain), so each column is
  // held to 1e-6 of its block's largest column: [∂Φ̈/∂Φ] and [∂Φ̈/∂Φ̇] separately.
  for (int block = 0; block < 2; ++block) {
    const double scale = fd.middleCols(block * nf, nf).colwise().norm().maxCoeff();
    ASSERT_GT(scale, 0.0);
    for (int j = block * nf; j < (block + 1) * nf; ++j) {
      EXPECT_LT((J.col(j) - fd.col(j)).norm(), 1e-6 * scale) << "column " << j;
    }
  }
}

TEST(FlexibleChainDerivatives, StateJacobianMatchesDifferences) {
  FlexibleChainParams p = irregularArm();
  p.gravity = Eigen::Vector2d(2.0, -9.81);
  p.damping_alpha = 2.0;
  p.damping_beta = 5e-4;
  expectStateJacobianMatchesDifferences(p, 5);
  expectStateJacobianMatchesDifferences(seedArm(), 6);
  expectStateJacobianMatchesDifferences(modal(p, 2), 15);
  expectStateJacobianMatchesDifferences(modal(seedArm(), 3), 16);
}

TEST(FlexibleChainDerivatives, ValuesEqualPrescribedMotion) {
  FlexibleChainParams p = seedArm();
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  p.damping_alpha = 0.5;
  const FlexibleChainModel model(p);
  FlexibleChainData data(model);
  FlexibleChainTangentData tangent(model);
  std::mt19937 rng(5);
  const State s = randomState(model, rng);
  Eigen::VectorXd phidd(model.nf()), tau(model.nq());
  // The tangents' value pass is the full-mass-matrix path (the fast path agrees to round-off:
  // flexible_chain_test.cpp), so the values must match it bit for bit up to 1e-14.
  prescribedMotion(model, data, s.q, s.qd, s.qdd, s.phi, s.phid, phidd, tau, MotionTerms::Full);
  for (int d : {0, 3}) {
    const Tangents t = tangents(model, data, tangent, s, randomDirections(model, d, rng));
    EXPECT_LE((t.phidd - phidd).norm(), 1e-14 * phidd.norm()) << d << " directions";
    EXPECT_LE((t.tau - tau).norm(), 1e-14 * tau.norm()) << d << " directions";
    EXPECT_EQ(t.dphidd.cols(), d);
  }
}

TEST(FlexibleChainDerivatives, ManyDirectionsAtOnceEqualOneAtATime) {
  FlexibleChainParams p = irregularArm();
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  p.damping_alpha = 0.8;
  p.damping_beta = 2e-4;
  const FlexibleChainModel model(p);
  FlexibleChainData data(model);
  FlexibleChainTangentData tangent(model);  // no capacity: the first call grows it
  std::mt19937 rng(6);
  const State s = randomState(model, rng);
  const Directions v = randomDirections(model, 9, rng);
  const Tangents all = tangents(model, data, tangent, s, v);
  const Tangents skipped = tangents(model, data, tangent, s, v, /*with_tau=*/false);
  EXPECT_EQ(skipped.tau.size(), 0);
  EXPECT_LE((skipped.dphidd - all.dphidd).norm(), 1e-13 * all.dphidd.norm());
  for (int j = 0; j < 9; ++j) {
    const Tangents one = tangents(model, data, tangent, s, v.col(j));
    EXPECT_LE((one.dphidd - all.dphidd.col(j)).norm(), 1e-13 * all.dphidd.col(j).norm()) << j;
    EXPECT_LE((one.dtau - all.dtau.col(j)).norm(), 1e-13 * all.dtau.col(j).norm()) << j;
  }
}

// ValuePass::Reuse at the point of the previous call gives the directions exactly as a fresh
// call, and refuses to give τ (which it does not keep).
TEST(FlexibleChainDerivatives, ReusedValuePassGivesTheSameTangents) {
  FlexibleChainParams p = irregularArm();
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  p.damping_alpha = 0.8;
  for (const FlexibleChainParams& variant : {p, modal(p, 2)}) {
    const FlexibleChainModel model(variant);
    FlexibleChainData data(model);
    FlexibleChainTangentData tangent(model, 3);
    std::mt19937 rng(12);
    const State s = randomState(model, rng);
    const Directions first = randomDirections(model, 3, rng),
                     second = randomDirections(model, 3, rng);
    const int nf = model.nf();
    Eigen::VectorXd phidd(nf), reused_phidd(nf), no_tau(0);
    Eigen::MatrixXd dphidd(nf, 3), reused(nf, 3), no_dtau(model.nq(), 0);
    auto call = [&](const Directions& v, Eigen::VectorXd& out_phidd, Eigen::MatrixXd& out,
                    ValuePass pass) {
      prescribedMotionTangent(model, data, tangent, s.q, s.qd, s.qdd, s.phi, s.phid, v.dq, v.dqd,
                              v.dqdd, v.dphi, v.dphid, out_phidd, no_tau, out, no_dtau, pass);
    };
    call(second, phidd, dphidd, ValuePass::Compute);  // the reference for the second directions
    call(first, reused_phidd, reused, ValuePass::Compute);
    call(second, reused_phidd, reused, ValuePass::Reuse);
    EXPECT_LE((reused - dphidd).norm(), 1e-14 * dphidd.norm());
    EXPECT_LE((reused_phidd - phidd).norm(), 1e-14 * phidd.norm());
    Eigen::VectorXd tau(model.nq());
    EXPECT_THROW(
        prescribedMotionTangent(model, data, tangent, s.q, s.qd, s.qdd, s.phi, s.phid, second.dq,
                                second.dqd, second.dqdd, second.dphi, second.dphid, phidd, tau,
                                dphidd, no_dtau, ValuePass::Reuse),
        std::invalid_argument);
  }
}

TEST(FlexibleChainDerivatives, TangentsAreLinearInTheDirection) {
  const FlexibleChainModel model(seedArm());
  FlexibleChainData data(model);
  FlexibleChainTangentData tangent(model, 3);
  std::mt19937 rng(8);
  const State s = randomState(model, rng);
  Directions v = randomDirections(model, 3, rng);
  v.dq.col(2) = 2.0 * v.dq.col(0) - 3.0 * v.dq.col(1);
  v.dqd.col(2) = 2.0 * v.dqd.col(0) - 3.0 * v.dqd.col(1);
  v.dqdd.col(2) = 2.0 * v.dqdd.col(0) - 3.0 * v.dqdd.col(1);
  v.dphi.col(2) = 2.0 * v.dphi.col(0) - 3.0 * v.dphi.col(1);
  v.dphid.col(2) = 2.0 * v.dphid.col(0) - 3.0 * v.dphid.col(1);
  const Tangents t = tangents(model, data, tangent, s, v);
  const Eigen::VectorXd combined = 2.0 * t.dphidd.col(0) - 3.0 * t.dphidd.col(1);
  EXPECT_LE((t.dphidd.col(2) - combined).norm(), 1e-12 * combined.norm());
}

TEST(FlexibleChainDerivatives, EndpointJacobiansMatchDifferences) {
  for (const FlexibleChainParams& variant : {irregularArm(), modal(irregularArm(), 2)}) {
    const FlexibleChainModel model(variant);
    std::mt19937 rng(9);
    const int n = model.nq(), nf = model.nf();
    const double h = 1e-6;
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd q = randomMatrix(n, 1, rng, 2.0);
      const Eigen::VectorXd phi = randomMatrix(nf, 1, rng, 0.02);
      Eigen::Matrix2Xd J(2, model.nz()), Jr(2, n);
      endpointJacobian(model, q, phi, J);
      rigidEndpointJacobian(model, q, Jr);
      for (int k = 0; k < model.nz(); ++k) {
        Eigen::VectorXd dq = Eigen::VectorXd::Zero(n), dphi = Eigen::VectorXd::Zero(nf);
        (k < n ? dq[k] : dphi[k - n]) = h;
        const Eigen::Vector2d fd = (endpointPosition(model, q + dq, phi + dphi) -
                                    endpointPosition(model, q - dq, phi - dphi)) /
                                   (2 * h);
        EXPECT_LT((J.col(k) - fd).norm(), 1e-7) << "coordinate " << k;
        if (k >= n) continue;
        const Eigen::Vector2d fd_rigid =
            (rigidEndpointPosition(model, q + dq) - rigidEndpointPosition(model, q - dq)) / (2 * h);
        EXPECT_LT((Jr.col(k) - fd_rigid).norm(), 1e-7) << "joint " << k;
      }
    }
  }
}

// Runs `call` and expects std::invalid_argument whose message names `argument`.
template <class Call>
void expectRejects(const std::string& argument, Call&& call) {
  try {
    call();
    ADD_FAILURE() << "no exception for " << argument;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(argument), std::string::npos) << e.what();
  }
}

TEST(FlexibleChainDerivatives, RejectsDimensionMismatches) {
  const FlexibleChainModel model(seedArm());
  const FlexibleChainModel other(irregularArm());
  FlexibleChainData data(model);
  FlexibleChainTangentData tangent(model, 2);
  FlexibleChainTangentData wrong_tangent(other, 2);
  std::mt19937 rng(10);
  const State s = randomState(model, rng);
  const Directions v = randomDirections(model, 2, rng);
  const int n = model.nq(), nf = model.nf();
  auto call = [&](FlexibleChainTangentData& t, const Directions& dirs, int phidd_rows,
                  int dphidd_cols, int dtau_rows) {
    Eigen::VectorXd phidd(phidd_rows), tau(n);
    Eigen::MatrixXd dphidd(nf, dphidd_cols), dtau(dtau_rows, 2);
    prescribedMotionTangent(model, data, t, s.q, s.qd, s.qdd, s.phi, s.phid, dirs.dq, dirs.dqd,
                            dirs.dqdd, dirs.dphi, dirs.dphid, phidd, tau, dphidd, dtau);
  };
  Directions bad = v;
  bad.dq = Eigen::MatrixXd::Zero(n + 1, 2);
  expectRejects("dq", [&] { call(tangent, bad, nf, 2, n); });
  bad = v;
  bad.dphid = Eigen::MatrixXd::Zero(nf, 3);
  expectRejects("dphid", [&] { call(tangent, bad, nf, 2, n); });
  expectRejects("dphidd", [&] { call(tangent, v, nf, 1, n); });
  expectRejects("dtau", [&] { call(tangent, v, nf, 2, n + 2); });
  expectRejects("phidd", [&] { call(tangent, v, nf - 1, 2, n); });
  expectRejects("tangent", [&] { call(wrong_tangent, v, nf, 2, n); });
  Eigen::Matrix2Xd J(2, model.nz() - 1);
  expectRejects("J", [&] { endpointJacobian(model, s.q, s.phi, J); });
  expectRejects("phi", [&] { endpointJacobian(model, s.q, s.phi.head(3), J); });
  expectRejects("J", [&] { rigidEndpointJacobian(model, s.q, J); });
}

}  // namespace
}  // namespace flexplan
