// Verification of the flexible chain against references no one here wrote: Euler–Bernoulli
// cantilever frequencies and static deflection, the Lagrangian identities for h and Q_g, an
// independent rigid-arm moment balance, and the computed-torque → forward-dynamics round trip.
#include "dynamics/flexible_chain/flexible_chain.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>

#include "support/flexible_chain_arms.hpp"

namespace flexplan {
namespace {

using testing::aluminiumStrip;
using testing::modal;
using testing::seedArm;

// The arm as given (finite elements) and on its first k modes per link: the identities below
// hold for both parametrizations.
std::vector<FlexibleChainParams> finiteElementAndModal(const FlexibleChainParams& p, int k = 3) {
  return {p, modal(p, k)};
}
const char* modelName(const FlexibleChainParams& p) {
  return p.model == ElasticModel::Modal ? "modal" : "finite elements";
}

FlexibleChainParams singleLink(int elements) {
  FlexibleChainParams p;
  p.hub_inertia = {0.0};
  p.links.push_back(aluminiumStrip(0.5, elements));
  return p;
}

double cantileverHz(const FlexibleLinkParams& link, double beta_l) {
  const double L = link.length;
  return beta_l * beta_l *
         std::sqrt(link.bendingStiffness() / (link.massPerLength() * std::pow(L, 4))) /
         (2.0 * std::numbers::pi);
}

constexpr double kBetaL[3] = {1.875104, 4.694091, 7.854757};

Eigen::VectorXd randomVector(int n, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

// A state with small, realistic elastic coordinates (m and rad) and moderate rates.
void randomState(const FlexibleChainModel& model, std::mt19937& rng, Eigen::VectorXd& z,
                 Eigen::VectorXd& zd) {
  z = randomVector(model.nz(), rng, 0.001);
  zd = randomVector(model.nz(), rng, 0.5);
  z.head(model.nq()) = randomVector(model.nq(), rng, 2.0);
  zd.head(model.nq()) = randomVector(model.nq(), rng, 3.0);
}

// verification.md expects the first three within 0.5 % at 4 elements. The textbook consistent-
// mass Hermite cantilever (Przemieniecki's 420-matrix, assembled independently) gives +0.003 %,
// +0.117 % and +0.774 % at 4 elements: the third mode needs 5 elements for 0.5 %. We assert the
// textbook values themselves, so the model is checked against them to 1e-4.
TEST(FlexibleChain, CantileverFrequenciesMatchHermiteTheory) {
  const double textbook_ratio_4[3] = {1.00003278, 1.00116526, 1.00774241};
  const FlexibleChainModel model(singleLink(4));
  const auto hz =
      naturalFrequencies(model, Eigen::VectorXd::Constant(1, 0.3), JointCondition::Locked);
  ASSERT_EQ(hz.size(), 8u);
  for (int k = 0; k < 3; ++k) {
    const double exact = cantileverHz(model.params().links[0], kBetaL[k]);
    EXPECT_NEAR(hz[k] / exact, textbook_ratio_4[k], 1e-6) << "mode " << k + 1;
    if (k < 2) {
      EXPECT_NEAR(hz[k] / exact, 1.0, 0.005) << "mode " << k + 1;
    }
  }
  const FlexibleChainModel finer(singleLink(5));
  const auto hz5 = naturalFrequencies(finer, Eigen::VectorXd::Zero(1), JointCondition::Locked);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(hz5[k] / cantileverHz(finer.params().links[0], kBetaL[k]), 1.0, 0.005);
  }
}

TEST(FlexibleChain, CantileverFrequencyErrorFallsWithElements) {
  double previous_error[3] = {1e9, 1e9, 1e9};
  for (int elements : {2, 4, 8, 16}) {
    const FlexibleChainModel model(singleLink(elements));
    const auto hz = naturalFrequencies(model, Eigen::VectorXd::Zero(1), JointCondition::Locked);
    for (int k = 0; k < 3; ++k) {
      if (2 * elements < k + 1) continue;
      const double error = std::abs(hz[k] / cantileverHz(model.params().links[0], kBetaL[k]) - 1);
      EXPECT_LT(error, previous_error[k]) << elements << " elements, mode " << k + 1;
      previous_error[k] = error;
    }
  }
  EXPECT_LT(previous_error[2], 1e-4);
}

TEST(FlexibleChain, StaticTipDeflectionIsExact) {
  const FlexibleChainModel model(singleLink(3));
  const double P = 0.7;
  Eigen::VectorXd force = Eigen::VectorXd::Zero(model.nf());
  force[model.tipDisplacementIndex(0)] = P;
  const Eigen::VectorXd phi = model.stiffness().ldlt().solve(force);
  const auto& link = model.params().links[0];
  const double exact = P * std::pow(link.length, 3) / (3 * link.bendingStiffness());
  EXPECT_NEAR(phi[model.tipDisplacementIndex(0)] / exact, 1.0, 1e-10);
}

TEST(FlexibleChain, LockedJointBetweenTwoHalvesIsOneContinuousBeam) {
  // Slope-following frames make two half-links with a massless locked joint one cantilever.
  FlexibleChainParams p;
  p.hub_inertia = {0.0, 0.0};
  p.links = {aluminiumStrip(0.25, 4), aluminiumStrip(0.25, 4)};
  const FlexibleChainModel two(p);
  const FlexibleChainModel one(singleLink(8));
  const auto hz_two = naturalFrequencies(two, Eigen::Vector2d(0.4, -0.0), JointCondition::Locked);
  const auto hz_one =
      naturalFrequencies(one, Eigen::VectorXd::Constant(1, 0.4), JointCondition::Locked);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(hz_two[k] / hz_one[k], 1.0, 1e-9) << "mode " << k;
}

TEST(FlexibleChain, FreeJointsGiveOneZeroModePerJoint) {
  const FlexibleChainModel model(seedArm());
  const auto hz = naturalFrequencies(model, Eigen::Vector3d(0.2, 0.8, 0.6), JointCondition::Free);
  ASSERT_EQ(hz.size(), static_cast<std::size_t>(model.nz()));
  for (int k = 0; k < 3; ++k) EXPECT_LT(hz[k], 1e-5);
  EXPECT_GT(hz[3], 0.1);
  const auto locked =
      naturalFrequencies(model, Eigen::Vector3d(0.2, 0.8, 0.6), JointCondition::Locked);
  EXPECT_EQ(locked.size(), static_cast<std::size_t>(model.nf()));
  EXPECT_GT(locked[0], 0.5);
}

TEST(FlexibleChain, SeedArmFirstLockedModeNearReconstruction) {
  // The seed-case reconstruction quotes ≈ 2.4 Hz for the first locked mode at the start posture.
  const FlexibleChainModel model(seedArm());
  const auto hz = naturalFrequencies(model, Eigen::Vector3d(0.2, 0.8, 0.6), JointCondition::Locked);
  EXPECT_NEAR(hz[0], 2.4, 0.3);
}

TEST(FlexibleChain, MassMatrixSymmetricPositiveDefinite) {
  for (const FlexibleChainParams& variant : finiteElementAndModal(seedArm(), 3)) {
    SCOPED_TRACE(modelName(variant));
    const FlexibleChainModel model(variant);
    FlexibleChainData data(model);
    std::mt19937 rng(3);
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd z, zd;
      randomState(model, rng, z, zd);
      computeDynamicsTerms(model, data, z, zd);
      EXPECT_LT((data.M - data.M.transpose()).norm(), 1e-14 * data.M.norm());
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(data.M);
      EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    }
  }
}

// Lagrange's form of the velocity terms, h = Ṁż − ½ ∂(żᵀMż)/∂z, by central differences of M:
// an identity the virtual-power assembly must satisfy.
TEST(FlexibleChain, VelocityTermsMatchLagrangianIdentity) {
  FlexibleChainParams p = seedArm(3);
  for (const FlexibleChainParams& variant : finiteElementAndModal(p, 3)) {
    SCOPED_TRACE(modelName(variant));
    const FlexibleChainModel model(variant);
    FlexibleChainData data(model);
    std::mt19937 rng(11);
    Eigen::VectorXd z, zd;
    randomState(model, rng, z, zd);
    computeDynamicsTerms(model, data, z, zd);
    const Eigen::VectorXd h = data.h;
    const double eps = 1e-6;
    auto massAt = [&](const Eigen::VectorXd& zz) {
      computeDynamicsTerms(model, data, zz, zd);
      return Eigen::MatrixXd(data.M);
    };
    const Eigen::MatrixXd Mdot = (massAt(z + eps * zd) - massAt(z - eps * zd)) / (2 * eps);
    Eigen::VectorXd expected = Mdot * zd;
    for (int k = 0; k < model.nz(); ++k) {
      Eigen::VectorXd dz = Eigen::VectorXd::Zero(model.nz());
      dz[k] = eps;
      const double dT = 0.5 * zd.dot((massAt(z + dz) - massAt(z - dz)) * zd) / (2 * eps);
      expected[k] -= dT;
    }
    EXPECT_LT((h - expected).norm(), 1e-6 * (1.0 + expected.norm()));
  }
}

TEST(FlexibleChain, GravityForceIsMinusPotentialGradient) {
  FlexibleChainParams p = seedArm(2);
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  for (const FlexibleChainParams& variant : finiteElementAndModal(p, 3)) {
    SCOPED_TRACE(modelName(variant));
    const FlexibleChainModel model(variant);
    FlexibleChainData data(model);
    std::mt19937 rng(5);
    Eigen::VectorXd z, zd;
    randomState(model, rng, z, zd);
    computeDynamicsTerms(model, data, z, zd);
    const Eigen::VectorXd qg = data.gravity_force;
    const double eps = 1e-6;
    for (int k = 0; k < model.nz(); ++k) {
      Eigen::VectorXd zp = z, zm = z;
      zp[k] += eps;
      zm[k] -= eps;
      computeDynamicsTerms(model, data, zp, zd);
      const double vp = data.potential_energy;
      computeDynamicsTerms(model, data, zm, zd);
      const double vm = data.potential_energy;
      EXPECT_NEAR(qg[k], -(vp - vm) / (2 * eps), 1e-7 * (1 + std::abs(qg[k])))
          << "coordinate " << k;
    }
  }
}

// Independent rigid-arm inverse dynamics: the joint-i torque is the moment about joint i of the
// inertial (minus gravity) forces of every mass outboard of it, plus their rotary inertias.
Eigen::VectorXd rigidMomentBalance(const FlexibleChainParams& p, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
  const int n = p.joints();
  struct Mass {
    int body;
    double m;
    Eigen::Vector2d r, a;
  };
  std::vector<Mass> masses;
  std::vector<double> rotary(n, 0.0), alpha(n), psi(n);
  std::vector<Eigen::Vector2d> joint(n + 1, Eigen::Vector2d::Zero());
  Eigen::Vector2d a_joint = Eigen::Vector2d::Zero();
  double angle = 0, rate = 0, acc = 0;
  const int samples = 400;  // midpoint rule over each rod, converges to the exact rod
  for (int i = 0; i < n; ++i) {
    angle += q[i];
    rate += qd[i];
    acc += qdd[i];
    psi[i] = angle;
    alpha[i] = acc;
    const Eigen::Vector2d e(std::cos(angle), std::sin(angle));
    const Eigen::Vector2d en(-e.y(), e.x());
    const auto& link = p.links[i];
    auto point = [&](double x) {
      return std::pair{joint[i] + x * e,
                       Eigen::Vector2d(a_joint + x * (acc * en - rate * rate * e))};
    };
    const double dm = link.massPerLength() * link.length / samples;
    for (int s = 0; s < samples; ++s) {
      auto [r, a] = point((s + 0.5) * link.length / samples);
      masses.push_back({i, dm, r, a});
    }
    auto [rt, at] = point(link.length);
    double mt = link.tip_mass + (i + 1 == n ? p.payload_mass : 0.0);
    masses.push_back({i, mt, rt, at});
    rotary[i] = p.hub_inertia[i] + link.tip_inertia + (i + 1 == n ? p.payload_inertia : 0.0);
    joint[i + 1] = rt;
    a_joint = at;
  }
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    for (const auto& mass : masses) {
      if (mass.body < i) continue;
      const Eigen::Vector2d f = mass.m * (mass.a - p.gravity);
      const Eigen::Vector2d arm = mass.r - joint[i];
      tau[i] += arm.x() * f.y() - arm.y() * f.x();
    }
    for (int j = i; j < n; ++j) tau[i] += rotary[j] * alpha[j];
  }
  return tau;
}

TEST(FlexibleChain, UndeformedJointEquationsAreTheRigidArm) {
  FlexibleChainParams p = seedArm();
  p.gravity = Eigen::Vector2d(0.3, -9.81);
  p.links[2].tip_inertia = 1e-4;
  p.payload_inertia = 2e-4;
  for (const FlexibleChainParams& variant : finiteElementAndModal(p, 3)) {
    SCOPED_TRACE(modelName(variant));
    const FlexibleChainModel model(variant);
    FlexibleChainData data(model);
    const Eigen::Vector3d q(0.2, 0.8, -0.6), qd(1.0, -2.0, 3.0), qdd(4.0, 5.0, -6.0);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(model.nz()), zd = Eigen::VectorXd::Zero(model.nz());
    z.head(3) = q;
    zd.head(3) = qd;
    computeDynamicsTerms(model, data, z, zd);
    const Eigen::VectorXd tau =
        data.M.topLeftCorner(3, 3) * qdd + data.h.head(3) - data.gravity_force.head(3);
    const Eigen::VectorXd expected = rigidMomentBalance(p, q, qd, qdd);
    EXPECT_LT((tau - expected).norm(), 1e-5 * expected.norm()) << tau.transpose() << "\n"
                                                               << expected.transpose();
  }
}

TEST(FlexibleChain, ComputedTorqueRoundTripsThroughForwardDynamics) {
  FlexibleChainParams p = seedArm();
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  p.damping_alpha = 0.5;
  p.damping_beta = 1e-3;
  for (const FlexibleChainParams& variant : finiteElementAndModal(p, 3)) {
    SCOPED_TRACE(modelName(variant));
    const FlexibleChainModel model(variant);
    FlexibleChainData data(model);
    std::mt19937 rng(7);
    Eigen::VectorXd z, zd;
    randomState(model, rng, z, zd);
    const int n = model.nq(), nf = model.nf();
    const Eigen::VectorXd qdd = randomVector(n, rng, 20.0);
    Eigen::VectorXd phidd(nf), tau(n), zdd(model.nz());
    prescribedMotion(model, data, z.head(n), zd.head(n), qdd, z.tail(nf), zd.tail(nf), phidd, tau);
    forwardDynamics(model, data, z, zd, tau, zdd);
    // M is ill-conditioned (cond ~1e7 at 4 elements: slope dofs carry tiny inertia), so the
    // round trip holds to round-off amplified by it (measured 1e-7 relative), not to eps.
    EXPECT_LT((zdd.head(n) - qdd).norm(), 1e-6 * qdd.norm());
    EXPECT_LT((zdd.tail(nf) - phidd).norm(), 1e-6 * phidd.norm());
  }
}

// The fast path (elastic rows, link-by-link blocks) and the full mass matrix give the same Φ̈ and τ,
// on an arm whose links differ in length, elements and rotary inertias, with gravity and damping.
TEST(FlexibleChain, ElasticRowsPathEqualsFullMassMatrixPath) {
  for (const FlexibleChainParams& variant : finiteElementAndModal(testing::unequalArm(), 2)) {
    SCOPED_TRACE(modelName(variant));
    const FlexibleChainModel model(variant);
    FlexibleChainData fast(model), full(model);
    std::mt19937 rng(11);
    const int n = model.nq(), nf = model.nf();
    for (int trial = 0; trial < 3; ++trial) {
      Eigen::VectorXd z, zd;
      randomState(model, rng, z, zd);
      const Eigen::VectorXd qdd = randomVector(n, rng, 20.0);
      Eigen::VectorXd phidd_fast(nf), tau_fast(n), phidd_full(nf), tau_full(n);
      prescribedMotion(model, fast, z.head(n), zd.head(n), qdd, z.tail(nf), zd.tail(nf), phidd_fast,
                       tau_fast, MotionTerms::ElasticRows);
      prescribedMotion(model, full, z.head(n), zd.head(n), qdd, z.tail(nf), zd.tail(nf), phidd_full,
                       tau_full, MotionTerms::Full);
      EXPECT_LT((phidd_fast - phidd_full).norm(), 1e-10 * phidd_full.norm()) << "trial " << trial;
      EXPECT_LT((tau_fast - tau_full).norm(), 1e-10 * tau_full.norm()) << "trial " << trial;
      EXPECT_LT((fast.M_ff - full.M_ff).norm(), 1e-12 * full.M_ff.norm()) << "trial " << trial;
    }
  }
}

// Undamped, torque-free forward dynamics conserves total energy: checked with a small-step RK4.
TEST(FlexibleChain, ForwardDynamicsConservesEnergy) {
  FlexibleChainParams p = seedArm(2);
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  for (const FlexibleChainParams& variant : finiteElementAndModal(p, 3)) {
    SCOPED_TRACE(modelName(variant));
    const FlexibleChainModel model(variant);
    FlexibleChainData data(model);
    const int nz = model.nz();
    Eigen::VectorXd y = Eigen::VectorXd::Zero(2 * nz);
    y.head(3) << 0.2, 0.8, 0.6;
    y.segment(nz, 3) << 1.0, -1.0, 2.0;
    y[3] = 0.002;  // an initial bend of link 1
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(3);
    auto f = [&](const Eigen::VectorXd& s) {
      Eigen::VectorXd ds(2 * nz), zdd(nz);
      forwardDynamics(model, data, s.head(nz), s.tail(nz), tau, zdd);
      ds << s.tail(nz), zdd;
      return ds;
    };
    const double e0 = energy(model, data, y.head(nz), y.tail(nz)).total();
    // The stiffest mode is ~15 000 rad/s; RK4's energy error falls as h^5 (measured: 1e-3 at
    // h = 2e-5, 3e-5 at 1e-5), so a 5 µs step isolates the model's own conservation.
    const double h = 5e-6;
    double worst = 0;
    for (int step = 0; step < 8000; ++step) {
      const Eigen::VectorXd k1 = f(y), k2 = f(y + 0.5 * h * k1), k3 = f(y + 0.5 * h * k2),
                            k4 = f(y + h * k3);
      y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      const double e = energy(model, data, y.head(nz), y.tail(nz)).total();
      worst = std::max(worst, std::abs(e - e0));
    }
    const ChainEnergy end = energy(model, data, y.head(nz), y.tail(nz));
    EXPECT_GT(end.elastic, 0.0);
    EXPECT_LT(worst, 1e-6 * std::abs(e0) + 1e-9) << "e0 " << e0;
  }
}

TEST(FlexibleChain, RigidEndpointIsPlanarForwardKinematics) {
  const FlexibleChainModel model(seedArm());
  const Eigen::Vector3d q(0.2, 0.8, 0.6);
  const Eigen::Vector2d tip = rigidEndpointPosition(model, q);
  EXPECT_NEAR(tip.x(), 0.25 * (std::cos(0.2) + std::cos(1.0) + std::cos(1.6)), 1e-14);
  EXPECT_NEAR(tip.y(), 0.25 * (std::sin(0.2) + std::sin(1.0) + std::sin(1.6)), 1e-14);
  EXPECT_NEAR(tip.x(), 0.373, 1e-3);
  EXPECT_NEAR(tip.y(), 0.510, 1e-3);
  const Eigen::Matrix2Xd shape = armShape(model, q, Eigen::VectorXd::Zero(model.nf()));
  EXPECT_LT((shape.rightCols(1) - tip).norm(), 1e-14);
}

TEST(FlexibleChain, DeflectedEndpointFollowsTipSlope) {
  const FlexibleChainModel model(seedArm());
  Eigen::VectorXd phi = Eigen::VectorXd::Zero(model.nf());
  phi[model.tipSlopeIndex(0)] = 0.01;  // link 1's tip slope rotates links 2 and 3 rigidly
  const Eigen::Vector3d q(0.0, 0.0, 0.0);
  const Eigen::Vector2d tip = endpointPosition(model, q, phi);
  EXPECT_NEAR(tip.x(), 0.25 + 0.5 * std::cos(0.01), 1e-14);
  EXPECT_NEAR(tip.y(), 0.5 * std::sin(0.01), 1e-14);
}

// With every mode kept (k = 2 e) the modal coordinates are a change of basis, Φ_FE = T Φ: the same
// model, so Φ̈, τ, the endpoint, the arm's shape and the energy agree with the FE model's.
TEST(FlexibleChain, ModalWithEveryModeIsTheFiniteElementModel) {
  FlexibleChainParams p = seedArm(2);
  p.gravity = Eigen::Vector2d(0.4, -9.81);
  p.damping_alpha = 0.5;
  p.damping_beta = 1e-3;
  const FlexibleChainModel fe(p), reduced(modal(p, 4));
  ASSERT_EQ(reduced.nf(), fe.nf());
  FlexibleChainData fe_data(fe), reduced_data(reduced);
  std::mt19937 rng(21);
  const int n = fe.nq(), nf = fe.nf();
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd z, zd;
    randomState(reduced, rng, z, zd);
    const Eigen::VectorXd qdd = randomVector(n, rng, 20.0);
    Eigen::VectorXd z_fe(fe.nz()), zd_fe(fe.nz());
    z_fe << z.head(n), reduced.elementCoordinates(z.tail(nf));
    zd_fe << zd.head(n), reduced.elementCoordinates(zd.tail(nf));
    Eigen::VectorXd phidd(nf), tau(n), phidd_fe(nf), tau_fe(n);
    prescribedMotion(reduced, reduced_data, z.head(n), zd.head(n), qdd, z.tail(nf), zd.tail(nf),
                     phidd, tau);
    prescribedMotion(fe, fe_data, z.head(n), zd.head(n), qdd, z_fe.tail(nf), zd_fe.tail(nf),
                     phidd_fe, tau_fe);
    EXPECT_LT((reduced.elementCoordinates(phidd) - phidd_fe).norm(), 1e-8 * phidd_fe.norm());
    EXPECT_LT((tau - tau_fe).norm(), 1e-10 * tau_fe.norm());
    EXPECT_LT((endpointPosition(reduced, z.head(n), z.tail(nf)) -
               endpointPosition(fe, z.head(n), z_fe.tail(nf)))
                  .norm(),
              1e-14);
    EXPECT_LT(
        (armShape(reduced, z.head(n), z.tail(nf)) - armShape(fe, z.head(n), z_fe.tail(nf))).norm(),
        1e-13);
    const ChainEnergy e = energy(reduced, reduced_data, z, zd);
    const ChainEnergy e_fe = energy(fe, fe_data, z_fe, zd_fe);
    EXPECT_NEAR(e.kinetic, e_fe.kinetic, 1e-12 * e_fe.kinetic);
    EXPECT_NEAR(e.elastic, e_fe.elastic, 1e-10 * e_fe.elastic);
    EXPECT_NEAR(e.potential, e_fe.potential, 1e-12 * std::abs(e_fe.potential));
  }
}

// A single link clamped at its joint at q = 0 is exactly the system its modes are computed for:
// its k modal frequencies are the FE model's first k. On the seed arm the reduced model is a
// Rayleigh–Ritz restriction of the FE one, so its frequencies bound the FE ones from above
// (interlacing), and its K is diagonal (the modes are K- and M_i-orthogonal).
TEST(FlexibleChain, ModalFrequenciesAreRayleighRitzBoundsOfTheFiniteElementOnes) {
  const FlexibleChainParams link = singleLink(6);
  const auto fe_link = naturalFrequencies(FlexibleChainModel(link), Eigen::VectorXd::Zero(1),
                                          JointCondition::Locked);
  const auto modal_link = naturalFrequencies(FlexibleChainModel(modal(link, 3)),
                                             Eigen::VectorXd::Zero(1), JointCondition::Locked);
  ASSERT_EQ(modal_link.size(), 3u);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(modal_link[j], fe_link[j], 1e-9 * fe_link[j]) << j;
  const Eigen::Vector3d q(0.2, 0.8, 0.6);
  for (int k : {1, 2, 3}) {
    const FlexibleChainModel reduced(modal(seedArm(), k));
    const Eigen::MatrixXd& K = reduced.stiffness();
    EXPECT_LT((K - Eigen::MatrixXd(K.diagonal().asDiagonal())).norm(), 1e-9 * K.norm()) << k;
    const auto fe = naturalFrequencies(FlexibleChainModel(seedArm()), q, JointCondition::Locked);
    const auto r = naturalFrequencies(reduced, q, JointCondition::Locked);
    ASSERT_EQ(r.size(), static_cast<std::size_t>(3 * k));
    for (std::size_t j = 0; j < r.size(); ++j) EXPECT_GE(r[j], fe[j] * (1 - 1e-9)) << k << " " << j;
    // The first locked mode of the arm is carried by the links' first modes: within 1 %.
    EXPECT_NEAR(r[0], fe[0], 0.01 * fe[0]) << k;
  }
}

TEST(FlexibleChain, ModalRejectsModesBeyondTheElementCoordinates) {
  for (int k : {0, 9}) {
    try {
      FlexibleChainModel{modal(seedArm(), k)};
      ADD_FAILURE() << k;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("modes_per_link"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(FlexibleChainModel(modal(seedArm(), 2)).tipSlopeIndex(0), std::logic_error);
}

TEST(FlexibleChain, RejectsBadParametersAndSizes) {
  FlexibleChainParams p = seedArm();
  p.links[1].length = -1;
  EXPECT_THROW(FlexibleChainModel{p}, std::invalid_argument);
  p = seedArm();
  p.hub_inertia.pop_back();
  EXPECT_THROW(FlexibleChainModel{p}, std::invalid_argument);
  const FlexibleChainModel model(seedArm());
  EXPECT_THROW(rigidEndpointPosition(model, Eigen::Vector2d::Zero()), std::invalid_argument);
  try {
    FlexibleChainParams bad = seedArm();
    bad.links[2].elements = 0;
    FlexibleChainModel{bad};
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("links[2].elements"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flexplan
