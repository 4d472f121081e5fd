#include "dynamics/serial_chain/serial_chain_derivatives.hpp"

#include <gtest/gtest.h>

#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

// serial_chain_test.cpp replaces malloc for the dynamics test program; this file only counts.
#define FLEXPLAN_ALLOCATION_HOOKS_ELSEWHERE
#include "support/allocation_counter.hpp"
#include "support/serial_chain_kdl.hpp"

namespace flexplan {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using Convention = SerialChainParams::Convention;
using JointType = SerialJointParams::Type;
using std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Robots

/// The robot section of problems/puma-point-to-point.yaml (the dynamics tests do not read problem
/// files): the PUMA 560 table, viscous friction 0.5 on joints 1–3 and 0.05 on joints 4–6, no
/// Coulomb friction, the tool 10 cm beyond the flange, gravity down.
SerialChainParams pumaPointToPoint() {
  SerialChainParams params = SerialChainParams::puma560();
  for (std::size_t i = 0; i < params.joints.size(); ++i) {
    params.joints[i].viscous = i < 3 ? 0.5 : 0.05;
  }
  params.tool_position = Vector3d(0.0, 0.0, 0.1);
  return params;
}

/// The same robot with smoothed Coulomb friction (ε large enough that tanh is curved over the
/// sampled velocities) and gravity off the z axis, so that every term of the derivatives counts.
SerialChainParams pumaWithCoulombAndTiltedGravity() {
  SerialChainParams params = pumaPointToPoint();
  for (std::size_t i = 0; i < params.joints.size(); ++i) {
    params.joints[i].coulomb = 2.0 - 0.25 * static_cast<double>(i);
  }
  params.coulomb_smoothing = 0.5;
  params.gravity = Vector3d(1.3, -2.1, -9.5);
  return params;
}

SerialChainParams withoutFriction(SerialChainParams params) {
  for (SerialJointParams& row : params.joints) row.viscous = row.coulomb = 0.0;
  return params;
}

/// A random positive definite inertia tensor (ixx, iyy, izz, ixy, ixz, iyz): random principal
/// moments in a random orientation.
std::array<double, 6> randomInertia(std::mt19937& rng) {
  std::uniform_real_distribution<double> moment(0.01, 0.2), unit(-1.0, 1.0);
  const Eigen::Quaterniond orientation =
      Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng)).normalized();
  const Eigen::Matrix3d axes = orientation.toRotationMatrix();
  const Eigen::Matrix3d tensor =
      axes * Vector3d(moment(rng), moment(rng), moment(rng)).asDiagonal() * axes.transpose();
  return {tensor(0, 0), tensor(1, 1), tensor(2, 2), tensor(0, 1), tensor(0, 2), tensor(1, 2)};
}

/// 7 joints R P R R P R R with random DH rows, mass properties and friction, random gravity.
SerialChainParams randomSevenJointChain(unsigned seed, Convention convention) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), positive(0.0, 1.0);
  const JointType types[] = {JointType::Revolute, JointType::Prismatic, JointType::Revolute,
                             JointType::Revolute, JointType::Prismatic, JointType::Revolute,
                             JointType::Revolute};
  SerialChainParams params;
  params.convention = convention;
  for (const JointType type : types) {
    SerialJointParams row;
    row.type = type;
    row.a = 0.4 * unit(rng);
    row.alpha = pi * unit(rng);
    row.d = 0.3 * unit(rng);
    row.theta = pi * unit(rng);
    row.mass = 0.5 + 4.5 * positive(rng);
    row.com = 0.2 * Vector3d(unit(rng), unit(rng), unit(rng));
    row.inertia = randomInertia(rng);
    row.viscous = positive(rng);
    row.coulomb = positive(rng);
    params.joints.push_back(row);
  }
  params.coulomb_smoothing = 0.3;
  params.gravity = Vector3d(2.0 * unit(rng), 2.0 * unit(rng), -9.81);
  params.tool_position = 0.1 * Vector3d(unit(rng), unit(rng), unit(rng));
  return params;
}

// ---------------------------------------------------------------------------------------------
// States, derivatives and finite differences

struct State {
  VectorXd q, qd, qdd;
};

std::vector<State> randomStates(const SerialChainParams& params, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<State> states;
  const int n = params.jointCount();
  for (int k = 0; k < count; ++k) {
    State s{VectorXd(n), VectorXd(n), VectorXd(n)};
    for (int i = 0; i < n; ++i) {
      const bool revolute = params.joints[static_cast<std::size_t>(i)].type == JointType::Revolute;
      s.q[i] = (revolute ? pi : 0.4) * unit(rng);
      s.qd[i] = (revolute ? 2.0 : 0.5) * unit(rng);
      s.qdd[i] = (revolute ? 5.0 : 1.5) * unit(rng);
    }
    states.push_back(s);
  }
  return states;
}

struct Derivatives {
  VectorXd tau;
  MatrixXd dq, dqd, dqdd;
};

Derivatives analytical(const SerialChainModel& model, SerialChainDerivativeData& data,
                       const State& s) {
  const int n = model.joints();
  Derivatives d{VectorXd(n), MatrixXd(n, n), MatrixXd(n, n), MatrixXd(n, n)};
  inverseDynamicsDerivatives(model, data, s.q, s.qd, s.qdd, d.tau, d.dq, d.dqd, d.dqdd);
  return d;
}

/// τ(q, q̇, q̈) of some inverse dynamics (ours or KDL's).
using Torque = std::function<VectorXd(const VectorXd&, const VectorXd&, const VectorXd&)>;

/// Central differences of `torque` at s in q, q̇ and q̈, step h: error O(h²) + O(ε|τ|/h).
Derivatives centralDifferences(const Torque& torque, const State& s, double h = 1e-6) {
  const int n = static_cast<int>(s.q.size());
  Derivatives d{torque(s.q, s.qd, s.qdd), MatrixXd(n, n), MatrixXd(n, n), MatrixXd(n, n)};
  for (int j = 0; j < n; ++j) {
    const VectorXd e = h * VectorXd::Unit(n, j);
    d.dq.col(j) = (torque(s.q + e, s.qd, s.qdd) - torque(s.q - e, s.qd, s.qdd)) / (2 * h);
    d.dqd.col(j) = (torque(s.q, s.qd + e, s.qdd) - torque(s.q, s.qd - e, s.qdd)) / (2 * h);
    d.dqdd.col(j) = (torque(s.q, s.qd, s.qdd + e) - torque(s.q, s.qd, s.qdd - e)) / (2 * h);
  }
  return d;
}

Torque oursRnea(const SerialChainModel& model, SerialChainData& data) {
  return [&model, &data](const VectorXd& q, const VectorXd& qd, const VectorXd& qdd) {
    VectorXd tau(model.joints());
    inverseDynamics(model, data, q, qd, qdd, tau);
    return tau;
  };
}

double maxAbs(const MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

/// max |a − b| over the largest entry of b: the error relative to the matrix's scale.
double relativeError(const MatrixXd& a, const MatrixXd& b) {
  return maxAbs(a - b) / std::max(maxAbs(b), 1e-300);
}

struct Worst {
  double dq = 0.0, dqd = 0.0, dqdd = 0.0;
  void take(const Derivatives& ours, const Derivatives& reference) {
    dq = std::max(dq, relativeError(ours.dq, reference.dq));
    dqd = std::max(dqd, relativeError(ours.dqd, reference.dqd));
    dqdd = std::max(dqdd, relativeError(ours.dqdd, reference.dqdd));
  }
};

/// The worst relative deviation of the analytical derivatives from central differences of our
/// own inverseDynamics over `count` random states.
Worst againstOurDifferences(const SerialChainParams& params, int count, unsigned seed) {
  const SerialChainModel model(params);
  SerialChainDerivativeData data(model);
  SerialChainData rnea_data(model);
  Worst worst;
  for (const State& s : randomStates(params, count, seed)) {
    worst.take(analytical(model, data, s), centralDifferences(oursRnea(model, rnea_data), s));
  }
  return worst;
}

void expectWithin(const Worst& worst, double tolerance, const std::string& label) {
  std::cout << label << ": max relative |analytical - central differences| dtau/dq " << worst.dq
            << ", dtau/dqd " << worst.dqd << ", dtau/dqdd " << worst.dqdd << "\n";
  EXPECT_LE(worst.dq, tolerance) << label;
  EXPECT_LE(worst.dqd, tolerance) << label;
  EXPECT_LE(worst.dqdd, tolerance) << label;
}

// ---------------------------------------------------------------------------------------------
// Against finite differences of our RNEA

TEST(SerialChainDerivatives, MatchCentralDifferencesOnThePumaProblem) {
  expectWithin(againstOurDifferences(pumaPointToPoint(), 25, 21), 1e-6, "puma-point-to-point");
  expectWithin(againstOurDifferences(pumaWithCoulombAndTiltedGravity(), 25, 22), 1e-6,
               "PUMA with Coulomb friction, tilted gravity");
}

TEST(SerialChainDerivatives, MatchCentralDifferencesOnRandomSevenJointChains) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    for (const Convention convention : {Convention::Standard, Convention::Modified}) {
      const std::string label = "7 joints RPRRPRR, seed " + std::to_string(seed) +
                                (convention == Convention::Standard ? ", standard" : ", modified");
      expectWithin(againstOurDifferences(randomSevenJointChain(seed, convention), 15, 30 + seed),
                   1e-6, label);
    }
  }
}

// The comparison is worth something only if a wrong derivative fails it: the same check with the
// gravity term of ∂τ/∂q dropped (gravity switched off in the analytical model) must fail.
TEST(SerialChainDerivatives, DifferencesCatchAMissingGravityTerm) {
  const SerialChainParams params = pumaPointToPoint();
  SerialChainParams weightless = params;
  weightless.gravity = Vector3d::Zero();
  const SerialChainModel model(params), weightless_model(weightless);
  SerialChainDerivativeData weightless_data(weightless_model);
  SerialChainData rnea_data(model);
  const State s = randomStates(params, 1, 23).front();
  const Derivatives wrong = analytical(weightless_model, weightless_data, s);
  const Derivatives numeric = centralDifferences(oursRnea(model, rnea_data), s);
  EXPECT_GT(relativeError(wrong.dq, numeric.dq), 1e-2);
  EXPECT_LT(relativeError(wrong.dqd, numeric.dqd), 1e-6) << "gravity does not enter dtau/dqd";
}

// ---------------------------------------------------------------------------------------------
// Against KDL

Torque kdlRnea(KDL::ChainIdSolver_RNE& solver, unsigned joints, unsigned segments) {
  return [&solver, joints, segments](const VectorXd& q, const VectorXd& qd, const VectorXd& qdd) {
    const KDL::Wrenches no_wrenches(segments, KDL::Wrench::Zero());
    KDL::JntArray tau(joints);
    EXPECT_EQ(solver.CartToJnt(toKdl(q), toKdl(qd), toKdl(qdd), no_wrenches, tau), 0);
    return VectorXd(tau.data);
  };
}

/// Our analytical derivatives against central differences of KDL's ChainIdSolver_RNE on the
/// same chain (frictionless: KDL models none).
Worst againstKdlDifferences(const SerialChainParams& params, int count, unsigned seed) {
  const SerialChainModel model(params);
  SerialChainDerivativeData data(model);
  const KDL::Chain chain = kdlChain(params);
  const Vector3d& g = params.gravity;
  KDL::ChainIdSolver_RNE solver(chain, KDL::Vector(g.x(), g.y(), g.z()));
  const Torque kdl = kdlRnea(solver, chain.getNrOfJoints(), chain.getNrOfSegments());
  Worst worst;
  for (const State& s : randomStates(params, count, seed)) {
    const Derivatives ours = analytical(model, data, s);
    const Derivatives reference = centralDifferences(kdl, s);
    EXPECT_LT(maxAbs(ours.tau - reference.tau), 1e-10) << "the same robot in both";
    worst.take(ours, reference);
  }
  return worst;
}

TEST(SerialChainDerivatives, AgreeWithCentralDifferencesOfKdl) {
  expectWithin(againstKdlDifferences(withoutFriction(pumaPointToPoint()), 20, 41), 1e-6,
               "KDL, PUMA (frictionless)");
  SerialChainParams tilted = withoutFriction(pumaPointToPoint());
  tilted.gravity = Vector3d(1.3, -2.1, -9.5);
  expectWithin(againstKdlDifferences(tilted, 20, 42), 1e-6, "KDL, PUMA tilted gravity");
  for (const Convention convention : {Convention::Standard, Convention::Modified}) {
    expectWithin(
        againstKdlDifferences(withoutFriction(randomSevenJointChain(4, convention)), 15, 43),
        1e-6, convention == Convention::Standard ? "KDL, 7 joints standard" : "KDL, 7 joints modified");
  }
}

// ---------------------------------------------------------------------------------------------
// Identities

TEST(SerialChainDerivatives, TorqueIsInverseDynamicsAndAccelerationDerivativeIsTheMassMatrix) {
  for (const SerialChainParams& params :
       {pumaWithCoulombAndTiltedGravity(), randomSevenJointChain(5, Convention::Modified)}) {
    const SerialChainModel model(params);
    SerialChainDerivativeData data(model);
    SerialChainData reference(model);
    const int n = model.joints();
    for (const State& s : randomStates(params, 10, 51)) {
      const Derivatives d = analytical(model, data, s);
      VectorXd tau(n);
      inverseDynamics(model, reference, s.q, s.qd, s.qdd, tau);
      EXPECT_LT(maxAbs(d.tau - tau), 1e-12 * (1.0 + maxAbs(tau)));
      MatrixXd mass(n, n);
      massMatrix(model, reference, s.q, mass);
      // Built from the derivatives' own composites: the same M as the mass matrix's algorithm.
      EXPECT_LT(maxAbs(d.dqdd - mass), 1e-12 * maxAbs(mass));
      EXPECT_EQ(maxAbs(d.dqdd - d.dqdd.transpose()), 0.0);
    }
  }
}

TEST(SerialChainDerivatives, VelocityDerivativeIsTheFrictionSlopeAtRest) {
  const SerialChainParams params = pumaWithCoulombAndTiltedGravity();
  const int n = params.jointCount();
  const SerialChainModel frictionless(withoutFriction(params)), model(params);
  SerialChainDerivativeData frictionless_data(frictionless), data(model);
  for (State s : randomStates(params, 10, 61)) {
    s.qd.setZero();
    // No velocity, no Coriolis or centrifugal torque to vary: exactly zero.
    EXPECT_EQ(maxAbs(analytical(frictionless, frictionless_data, s).dqd), 0.0);
    // With friction only the slope of each joint's own law at q̇ = 0: viscous + coulomb / ε.
    MatrixXd slope = MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      const SerialJointParams& row = params.joints[static_cast<std::size_t>(i)];
      slope(i, i) = row.viscous + row.coulomb / params.coulomb_smoothing;
    }
    EXPECT_LT(maxAbs(analytical(model, data, s).dqd - slope), 1e-14);
  }
}

TEST(SerialChainDerivatives, ExactCoulombSignContributesNoSlope) {
  SerialChainParams params = pumaWithCoulombAndTiltedGravity();
  params.coulomb_smoothing = 0.0;
  const SerialChainModel model(params), viscous_only([&] {
    SerialChainParams p = params;
    for (SerialJointParams& row : p.joints) row.coulomb = 0.0;
    return p;
  }());
  SerialChainDerivativeData data(model), viscous_data(viscous_only);
  for (const State& s : randomStates(params, 5, 62)) {
    EXPECT_LT(maxAbs(analytical(model, data, s).dqd - analytical(viscous_only, viscous_data, s).dqd),
              1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Refusals and allocation

TEST(SerialChainDerivatives, RefusesWrongSizesNamingTheArgument) {
  const SerialChainModel model(pumaPointToPoint());
  SerialChainDerivativeData data(model);
  VectorXd tau(6);
  MatrixXd square(6, 6), wrong(5, 6);
  const VectorXd six = VectorXd::Zero(6);
  const auto message = [&](const std::function<void()>& call) -> std::string {
    try {
      call();
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "accepted";
  };
  EXPECT_EQ(message([&] {
              inverseDynamicsDerivatives(model, data, VectorXd::Zero(5), six, six, tau, square,
                                         square, square);
            }),
            "serial chain derivatives: q must have 6 entries, got 5");
  EXPECT_EQ(message([&] {
              inverseDynamicsDerivatives(model, data, six, six, six, tau, square, wrong, square);
            }),
            "serial chain derivatives: dtau_dqd must be 6 x 6, got 5 x 6");
  const SerialChainModel other(randomSevenJointChain(1, Convention::Standard));
  SerialChainDerivativeData other_data(other);
  EXPECT_EQ(message([&] {
              inverseDynamicsDerivatives(model, other_data, six, six, six, tau, square, square,
                                         square);
            }),
            "serial chain derivatives: data must be made for the model's 6 joints, got 7");
}

long allocationsDuring(const std::function<void()>& work) {
#if FLEXPLAN_COUNTS_ALLOCATIONS
  g_allocations = 0;
  g_counting = true;
  work();
  g_counting = false;
  return g_allocations.load();
#else
  work();
  return -1;
#endif
}

TEST(SerialChainDerivatives, DoNotAllocateOnceDataExists) {
  if (!FLEXPLAN_COUNTS_ALLOCATIONS) GTEST_SKIP() << "allocation counting needs glibc";
  // The counter is live in this program (its hooks are in another file): it sees a vector.
  VectorXd sink;
  EXPECT_GE(allocationsDuring([&] { sink = VectorXd::Ones(50); }), 1);
  const SerialChainParams params = randomSevenJointChain(6, Convention::Standard);
  const SerialChainModel model(params);
  SerialChainDerivativeData data(model);
  const std::vector<State> states = randomStates(params, 50, 71);
  VectorXd tau(7);
  MatrixXd dq(7, 7), dqd(7, 7), dqdd(7, 7);
  EXPECT_EQ(allocationsDuring([&] {
              for (const State& s : states) {
                inverseDynamicsDerivatives(model, data, s.q, s.qd, s.qdd, tau, dq, dqd, dqdd);
              }
            }),
            0);
  EXPECT_TRUE(std::isfinite(tau.sum() + dq.sum() + dqd.sum() + dqdd.sum()));
}

}  // namespace
}  // namespace flexplan
