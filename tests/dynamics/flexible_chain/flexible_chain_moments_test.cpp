// The link-moment path (MotionTerms::LinkMoments) against the two point-by-point paths: the same
// Φ̈, τ and M_ff to round-off on arms that exercise every moment (unequal links, tip masses and
// inertias, payload, gravity, damping, large deflections), in finite-element and modal coordinates.
#include "dynamics/flexible_chain/flexible_chain_moments.hpp"

#include <gtest/gtest.h>

#include <random>

#include "dynamics/flexible_chain/flexible_chain_derivatives.hpp"
#include "support/flexible_chain_arms.hpp"

namespace flexplan {
namespace {

using testing::modal;
using testing::seedArm;
using testing::unequalArm;

Eigen::VectorXd uniform(int n, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

struct MotionPoint {
  Eigen::VectorXd q, qd, qdd, phi, phid;
};
// Elastic coordinates up to `deflection` (m, rad): 1e-3 is realistic, 5e-2 makes the
// deflection-dependent moments (Σ m v, Σ m v²) matter.
MotionPoint randomPoint(const FlexibleChainModel& model, std::mt19937& rng, double deflection) {
  const int n = model.nq(), nf = model.nf();
  return {uniform(n, rng, 2.0), uniform(n, rng, 3.0), uniform(n, rng, 20.0),
          uniform(nf, rng, deflection), uniform(nf, rng, 0.5)};
}

struct MotionOut {
  Eigen::VectorXd phidd, tau;
  Eigen::MatrixXd M_ff;
};
MotionOut evaluate(const FlexibleChainModel& model, const MotionPoint& s, MotionTerms terms) {
  FlexibleChainData data(model);
  MotionOut out{Eigen::VectorXd(model.nf()), Eigen::VectorXd(model.nq()), {}};
  prescribedMotion(model, data, s.q, s.qd, s.qdd, s.phi, s.phid, out.phidd, out.tau, terms);
  out.M_ff = data.M_ff;
  return out;
}

void expectSameMotion(const FlexibleChainParams& params) {
  const FlexibleChainModel model(params);
  std::mt19937 rng(5);
  for (const double deflection : {1e-3, 5e-2}) {
    for (int trial = 0; trial < 3; ++trial) {
      SCOPED_TRACE(::testing::Message() << "deflection " << deflection << ", trial " << trial);
      const MotionPoint s = randomPoint(model, rng, deflection);
      const MotionOut moments = evaluate(model, s, MotionTerms::LinkMoments);
      for (const MotionTerms reference : {MotionTerms::ElasticRows, MotionTerms::Full}) {
        const MotionOut r = evaluate(model, s, reference);
        EXPECT_LT((moments.phidd - r.phidd).norm(), 1e-10 * r.phidd.norm());
        EXPECT_LT((moments.tau - r.tau).norm(), 1e-10 * r.tau.norm());
        EXPECT_LT((moments.M_ff - r.M_ff).norm(), 1e-12 * r.M_ff.norm());
      }
    }
  }
}

TEST(FlexibleChainMoments, FiniteElementsMatchThePointByPointPaths) {
  expectSameMotion(unequalArm());
}

TEST(FlexibleChainMoments, ModalCoordinatesMatchThePointByPointPaths) {
  for (const int k : {1, 2}) {  // the last link has 1 element: at most 2 modes
    SCOPED_TRACE(::testing::Message() << "k = " << k);
    expectSameMotion(modal(unequalArm(), k));
  }
}

TEST(FlexibleChainMoments, SeedArmMatchesThePointByPointPaths) {
  expectSameMotion(seedArm(4));
  expectSameMotion(modal(seedArm(4), 2));
}

Eigen::MatrixXd uniformMatrix(int rows, int cols, std::mt19937& rng, double scale) {
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j) m.col(j) = uniform(rows, rng, scale);
  return m;
}

// d random tangent directions (δq, δq̇, δq̈: n x d; δΦ, δΦ̇: nf x d) at the scales of the tests.
struct Directions {
  Eigen::MatrixXd dq, dqd, dqdd, dphi, dphid;
};
Directions randomDirections(const FlexibleChainModel& model, int d, std::mt19937& rng) {
  const int n = model.nq(), nf = model.nf();
  return {uniformMatrix(n, d, rng, 1.0), uniformMatrix(n, d, rng, 1.0),
          uniformMatrix(n, d, rng, 1.0), uniformMatrix(nf, d, rng, 1e-3),
          uniformMatrix(nf, d, rng, 1e-1)};
}

// The moments' tangents (δΦ̈ and δτ) against the point-by-point tangents (flexible_chain_derivatives.hpp, itself
// checked against finite differences) and against central differences of the moments' Φ̈, τ.
// d directions: the batch runs in lanes padded to a multiple of 4 (4 and 8 lanes compiled for
// fixed widths, wider ones not), so d = 1, 4, 7 and 9 reach every path.
void expectSameTangents(const FlexibleChainParams& params, int d) {
  SCOPED_TRACE(::testing::Message() << d << " directions");
  const FlexibleChainModel model(params);
  const int n = model.nq(), nf = model.nf();
  std::mt19937 rng(9);
  for (const double deflection : {1e-3, 5e-2}) {
    SCOPED_TRACE(::testing::Message() << "deflection " << deflection);
    const MotionPoint s = randomPoint(model, rng, deflection);
    const auto [dq, dqd, dqdd, dphi, dphid] = randomDirections(model, d, rng);
    FlexibleChainData data(model);
    Eigen::VectorXd phidd(nf), no_tau(0);
    prescribedMotion(model, data, s.q, s.qd, s.qdd, s.phi, s.phid, phidd, no_tau);
    Eigen::MatrixXd moments(nf, d), moments_dtau(n, d), moments_alone(nf, d), no_dtau(n, 0);
    detail::prescribedMotionTangentFromMoments(model, data, s.qdd, s.phid, phidd, dq, dqd, dqdd,
                                               dphi, dphid, moments, moments_dtau);
    // Asking for δτ leaves δΦ̈ as it is.
    detail::prescribedMotionTangentFromMoments(model, data, s.qdd, s.phid, phidd, dq, dqd, dqdd,
                                               dphi, dphid, moments_alone, no_dtau);
    EXPECT_EQ(moments, moments_alone);
    FlexibleChainData other(model);
    FlexibleChainTangentData tangent(model, d);
    Eigen::VectorXd phidd_ref(nf), tau_ref(n);
    Eigen::MatrixXd reference(nf, d), reference_dtau(n, d);
    prescribedMotionTangent(model, other, tangent, s.q, s.qd, s.qdd, s.phi, s.phid, dq, dqd, dqdd,
                            dphi, dphid, phidd_ref, tau_ref, reference, reference_dtau);
    EXPECT_LT((moments - reference).norm(), 1e-9 * reference.norm());
    EXPECT_LT((moments_dtau - reference_dtau).norm(), 1e-9 * reference_dtau.norm());
    const double h = 1e-6;
    for (int j = 0; j < d; ++j) {
      Eigen::VectorXd plus(nf), minus(nf), tau_plus(n), tau_minus(n);
      auto at = [&](double e, Eigen::VectorXd& out, Eigen::VectorXd& tau) {
        prescribedMotion(model, other, s.q + e * dq.col(j), s.qd + e * dqd.col(j),
                         s.qdd + e * dqdd.col(j), s.phi + e * dphi.col(j), s.phid + e * dphid.col(j),
                         out, tau);
      };
      at(h, plus, tau_plus);
      at(-h, minus, tau_minus);
      const Eigen::VectorXd fd = (plus - minus) / (2.0 * h);
      EXPECT_LT((moments.col(j) - fd).norm(), 1e-6 * fd.norm() + 1e-9) << "direction " << j;
      const Eigen::VectorXd fd_tau = (tau_plus - tau_minus) / (2.0 * h);
      EXPECT_LT((moments_dtau.col(j) - fd_tau).norm(), 1e-6 * fd_tau.norm() + 1e-9)
          << "direction " << j;
    }
  }
}

TEST(FlexibleChainMoments, TangentsMatchPointByPointTangentsAndDifferences) {
  for (const int d : {1, 4, 7, 9}) {
    expectSameTangents(unequalArm(), d);
    expectSameTangents(modal(unequalArm(), 2), d);
    expectSameTangents(seedArm(4), d);
    expectSameTangents(modal(seedArm(4), 2), d);
  }
}

// One workspace serves calls with different numbers of directions (7, then 1: the batch keeps its
// larger buffers), and each direction's tangent does not depend on the others in its batch.
TEST(FlexibleChainMoments, TangentsOfOneDirectionDoNotDependOnTheBatch) {
  const FlexibleChainModel model(modal(seedArm(4), 2));
  const int n = model.nq(), nf = model.nf(), d = 7;
  std::mt19937 rng(5);
  const MotionPoint s = randomPoint(model, rng, 1e-2);
  const auto [dq, dqd, dqdd, dphi, dphid] = randomDirections(model, d, rng);
  FlexibleChainData data(model);
  Eigen::VectorXd phidd(nf), no_tau(0);
  prescribedMotion(model, data, s.q, s.qd, s.qdd, s.phi, s.phid, phidd, no_tau);
  Eigen::MatrixXd all(nf, d), all_dtau(n, d);
  detail::prescribedMotionTangentFromMoments(model, data, s.qdd, s.phid, phidd, dq, dqd, dqdd,
                                             dphi, dphid, all, all_dtau);
  for (int j = 0; j < d; ++j) {
    Eigen::MatrixXd one(nf, 1), one_dtau(n, 1);
    detail::prescribedMotionTangentFromMoments(model, data, s.qdd, s.phid, phidd, dq.col(j),
                                               dqd.col(j), dqdd.col(j), dphi.col(j),
                                               dphid.col(j), one, one_dtau);
    EXPECT_LT((one.col(0) - all.col(j)).norm(), 1e-13 * all.col(j).norm()) << "direction " << j;
    EXPECT_LT((one_dtau.col(0) - all_dtau.col(j)).norm(), 1e-13 * all_dtau.col(j).norm())
        << "direction " << j;
  }
}

TEST(FlexibleChainMoments, TangentRefusesATorqueMatrixOfTheWrongShape) {
  const FlexibleChainModel model(modal(seedArm(4), 2));
  const int n = model.nq(), nf = model.nf(), d = 2;
  std::mt19937 rng(3);
  const MotionPoint s = randomPoint(model, rng, 1e-3);
  FlexibleChainData data(model);
  Eigen::VectorXd phidd(nf), no_tau(0);
  prescribedMotion(model, data, s.q, s.qd, s.qdd, s.phi, s.phid, phidd, no_tau);
  const Eigen::MatrixXd dq = Eigen::MatrixXd::Ones(n, d), dphi = Eigen::MatrixXd::Zero(nf, d);
  Eigen::MatrixXd dphidd(nf, d), dtau(n, d + 1);
  EXPECT_THROW(detail::prescribedMotionTangentFromMoments(model, data, s.qdd, s.phid, phidd, dq, dq,
                                                          dq, dphi, dphi, dphidd, dtau),
               std::invalid_argument);
}

// A link's moments are the sums over its mass points: total mass = ρA L + tip masses.
TEST(FlexibleChainMoments, LinkMassIsDistributedPlusLumped) {
  const FlexibleChainParams p = unequalArm();
  const FlexibleChainModel model(p);
  for (int i = 0; i < model.nq(); ++i) {
    const auto& link = p.links[static_cast<std::size_t>(i)];
    double lumped = link.tip_mass + (i + 1 == model.nq() ? p.payload_mass : 0.0);
    const auto& in = model.linkInertia(i);
    EXPECT_NEAR(in.mass, link.massPerLength() * link.length + lumped, 1e-12);
    EXPECT_NEAR(in.first,
                link.massPerLength() * link.length * link.length / 2.0 + lumped * link.length,
                1e-12);
    EXPECT_EQ(in.shape_shape.rows(), model.elasticCount(i));
    EXPECT_LT((in.shape_shape - in.shape_shape.transpose()).norm(), 1e-15);
  }
}

}  // namespace
}  // namespace flexplan
