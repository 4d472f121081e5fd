// The flexible chain integrated by CVODES: the rigid limit, the torque round trip over time,
// the work–energy balance of a prescribed motion, and energy conservation of free motion.
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <utility>
#include <vector>

namespace flexplan {
namespace {

FlexibleChainParams seedArm(double stiffness_scale = 1.0, int elements = 4) {
  FlexibleChainParams p;
  p.hub_inertia = {2.0e-3, 1.0e-3, 0.5e-3};
  for (int i = 0; i < 3; ++i) {
    FlexibleLinkParams link;
    link.length = 0.25;
    link.elements = elements;
    link.youngs_modulus = 7.1e10 * stiffness_scale;
    link.density = 2700;
    link.setRectangle(0.004, 0.012);
    p.links.push_back(link);
  }
  p.links[0].tip_mass = 0.14;
  p.links[1].tip_mass = 0.14;
  p.payload_mass = 0.10;
  return p;
}

// Rest-to-rest quintic q0 → qf in T, written here independently of the planning trajectories.
JointMotionFn quintic(Eigen::VectorXd q0, Eigen::VectorXd qf, double T) {
  return [=](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
             Eigen::Ref<Eigen::VectorXd> qdd) {
    const double s = std::clamp(t / T, 0.0, 1.0);
    const double p = 10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5);
    const double dp = (30 * s * s - 60 * s * s * s + 30 * std::pow(s, 4)) / T;
    const double ddp = (60 * s - 180 * s * s + 120 * s * s * s) / (T * T);
    q = q0 + (qf - q0) * p;
    qd = (qf - q0) * dp;
    qdd = (qf - q0) * ddp;
  };
}

const Eigen::Vector3d kStart(0.2, 0.8, 0.6);
const Eigen::Vector3d kGoal(2.0, 0.9, 0.1);

// BDF2: A-stable on the undamped high-frequency modes (see IntegratorOptions::max_order).
IntegratorOptions tight(double rtol = 1e-8) {
  IntegratorOptions o;
  o.rtol = rtol;
  o.atol = rtol * 1e-3;
  o.max_order = 2;
  return o;
}

// Independent rigid inverse dynamics by moment balance (rods, point masses, hub inertias).
Eigen::Vector3d rigidTorque(const FlexibleChainParams& p, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd) {
  std::vector<std::tuple<int, double, Eigen::Vector2d, Eigen::Vector2d>> masses;
  Eigen::Vector2d joint[4] = {Eigen::Vector2d::Zero()};
  Eigen::Vector2d a_joint = Eigen::Vector2d::Zero();
  double angle = 0, rate = 0, acc = 0, alpha[3], rotary[3];
  const int samples = 300;
  for (int i = 0; i < 3; ++i) {
    angle += q[i];
    rate += qd[i];
    acc += qdd[i];
    alpha[i] = acc;
    const Eigen::Vector2d e(std::cos(angle), std::sin(angle)), en(-e.y(), e.x());
    const double L = p.links[i].length, dm = p.links[i].massPerLength() * L / samples;
    auto acc_at = [&](double x) {
      return Eigen::Vector2d(a_joint + x * (acc * en - rate * rate * e));
    };
    for (int s = 0; s < samples; ++s) {
      const double x = (s + 0.5) * L / samples;
      masses.emplace_back(i, dm, joint[i] + x * e, acc_at(x));
    }
    const double mt = p.links[i].tip_mass + (i == 2 ? p.payload_mass : 0.0);
    joint[i + 1] = joint[i] + L * e;
    masses.emplace_back(i, mt, joint[i + 1], acc_at(L));
    a_joint = acc_at(L);
    rotary[i] = p.hub_inertia[i];
  }
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (const auto& [body, m, r, a] : masses) {
      if (body < i) continue;
      const Eigen::Vector2d arm = r - joint[i];
      tau[i] += m * (arm.x() * a.y() - arm.y() * a.x());
    }
    for (int j = i; j < 3; ++j) tau[i] += rotary[j] * alpha[j];
  }
  return tau;
}

FlexibleChainParams modal(FlexibleChainParams p, int k) {
  p.model = ElasticModel::Modal;
  p.modes_per_link = k;
  return p;
}

TEST(PlanarFlexibleChainSimulation, StiffLinksApproachRigidArmTorques) {
  for (const int modes : {0, 2}) {  // finite elements, then 2 modes per link
    double previous = 1e9;
    for (double scale : {1.0, 1e2, 1e4}) {
      const FlexibleChainParams p = seedArm(scale, 2);
      const FlexibleChainModel model(modes == 0 ? p : modal(p, modes));
      const auto motion = quintic(kStart, kGoal, 1.0);
      const PlanarFlexibleChainResponse r =
          simulatePrescribedMotion(model, motion, uniformTimes(1.0, 0.01), tight());
      ASSERT_TRUE(r.ok()) << r.integration.message;
      double worst = 0, peak = 0;
      for (std::size_t k = 0; k < r.times.size(); ++k) {
        const Eigen::Vector3d rigid = rigidTorque(p, r.q.col(k), r.qd.col(k), r.qdd.col(k));
        worst = std::max(worst, (r.tau.col(k) - rigid).cwiseAbs().maxCoeff());
        peak = std::max(peak, rigid.cwiseAbs().maxCoeff());
      }
      EXPECT_LT(worst, previous) << "stiffness x" << scale;
      previous = worst;
      if (scale == 1e4) {
        EXPECT_LT(worst, 0.01 * peak);
      }
    }
  }
}

// Work done by the joint torques equals the change of kinetic + elastic energy (no damping,
// no gravity): the virtual-power identity τᵀq̇ = dE/dt integrated over the motion.
TEST(PlanarFlexibleChainSimulation, TorqueWorkEqualsEnergyChange) {
  for (const int modes : {0, 3}) {  // finite elements, then 3 modes per link
    SCOPED_TRACE(modes);
    const FlexibleChainModel model(modes == 0 ? seedArm() : modal(seedArm(), modes));
    const auto motion = quintic(kStart, kGoal, 1.0);
    const auto times = uniformTimes(1.5, 5e-4);
    const PlanarFlexibleChainResponse r = simulatePrescribedMotion(model, motion, times, tight());
    ASSERT_TRUE(r.ok()) << r.integration.message;
    FlexibleChainData data(model);
    double work = 0.0;
    std::vector<double> power(times.size());
    for (std::size_t k = 0; k < times.size(); ++k) power[k] = r.tau.col(k).dot(r.qd.col(k));
    for (std::size_t k = 1; k < times.size(); ++k) {
      work += 0.5 * (power[k] + power[k - 1]) * (times[k] - times[k - 1]);
    }
    const std::size_t last = times.size() - 1;
    Eigen::VectorXd z(model.nz()), zd(model.nz());
    z << r.q.col(last), r.phi.col(last);
    zd << r.qd.col(last), r.phid.col(last);
    const ChainEnergy e = energy(model, data, z, zd);
    EXPECT_GT(e.total(), 1e-6);  // the arm is left vibrating
    EXPECT_NEAR(work, e.total(), 2e-3 * e.total() + 1e-7);
  }
}

TEST(PlanarFlexibleChainSimulation, ComputedTorqueReplayedByForwardDynamicsGivesMotionBack) {
  const FlexibleChainModel model(seedArm(1.0, 2));
  const auto motion = quintic(kStart, kGoal, 0.8);
  const auto times = uniformTimes(0.8, 2e-4);
  const PlanarFlexibleChainResponse r = simulatePrescribedMotion(model, motion, times, tight());
  ASSERT_TRUE(r.ok()) << r.integration.message;
  // Replay τ(t), linearly interpolated between the dense samples.
  const JointTorqueFn torque = [&](double t, Eigen::Ref<Eigen::VectorXd> tau) {
    const double dt = times[1] - times[0];
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(t / dt), times.size() - 2);
    const double w = std::clamp((t - times[k]) / dt, 0.0, 1.0);
    tau = (1 - w) * r.tau.col(k) + w * r.tau.col(k + 1);
  };
  Eigen::VectorXd z0 = Eigen::VectorXd::Zero(model.nz()), zd0 = Eigen::VectorXd::Zero(model.nz());
  z0.head(3) = kStart;
  const std::vector<double> check = uniformTimes(0.8, 0.1);
  const IntegrationResult fwd = simulateForwardDynamics(model, torque, z0, zd0, check, tight());
  ASSERT_TRUE(fwd.ok()) << fwd.message;
  Eigen::VectorXd q(3), qd(3), qdd(3);
  for (std::size_t k = 0; k < check.size(); ++k) {
    motion(check[k], q, qd, qdd);
    EXPECT_LT((fwd.states.col(k).head(3) - q).cwiseAbs().maxCoeff(), 1e-4) << "t = " << check[k];
  }
}

TEST(PlanarFlexibleChainSimulation, FreeUndampedMotionConservesEnergyWithGravity) {
  FlexibleChainParams p = seedArm(1.0, 2);
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  const FlexibleChainModel model(p);
  FlexibleChainData data(model);
  Eigen::VectorXd z0 = Eigen::VectorXd::Zero(model.nz()), zd0 = Eigen::VectorXd::Zero(model.nz());
  z0.head(3) = kStart;
  zd0.head(3) << 1.0, -0.5, 2.0;
  const JointTorqueFn zero = [](double, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); };
  const auto times = uniformTimes(0.2, 0.05);
  const IntegrationResult fwd = simulateForwardDynamics(model, zero, z0, zd0, times, tight(1e-7));
  ASSERT_TRUE(fwd.ok()) << fwd.message;
  const int nz = model.nz();
  const double e0 = energy(model, data, z0, zd0).total();
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double e =
        energy(model, data, fwd.states.col(k).head(nz), fwd.states.col(k).tail(nz)).total();
    EXPECT_NEAR(e, e0, 1e-4 * std::abs(e0)) << "t = " << times[k];
  }
}

// After arrival the joints are still: the undamped arm keeps its vibration energy, Rayleigh
// damping dissipates it.
TEST(PlanarFlexibleChainSimulation, ResidualVibrationEnergyIsKeptUndampedAndDissipatedDamped) {
  FlexibleChainParams p = seedArm(1.0, 2);
  const auto motion = quintic(kStart, kGoal, 0.6);
  const auto times = uniformTimes(2.0, 0.1);
  auto residualEnergy = [&](const FlexibleChainParams& params) {
    const FlexibleChainModel model(params);
    const PlanarFlexibleChainResponse r = simulatePrescribedMotion(model, motion, times, tight(1e-8));
    EXPECT_TRUE(r.ok()) << r.integration.message;
    FlexibleChainData data(model);
    std::vector<double> e;
    for (std::size_t k = 0; k < times.size(); ++k) {
      if (times[k] < 0.6) continue;
      Eigen::VectorXd z(model.nz()), zd(model.nz());
      z << r.q.col(k), r.phi.col(k);
      zd << r.qd.col(k), r.phid.col(k);
      e.push_back(energy(model, data, z, zd).total());
    }
    return e;
  };
  const auto undamped = residualEnergy(p);
  p.damping_beta = 2e-3;
  const auto damped = residualEnergy(p);
  ASSERT_GT(undamped.front(), 1e-6);
  for (double e : undamped) EXPECT_NEAR(e, undamped.front(), 1e-3 * undamped.front());
  for (std::size_t k = 1; k < damped.size(); ++k) EXPECT_LT(damped[k], damped[k - 1]);
  EXPECT_LT(damped.back(), 0.9 * damped.front());
}

// The modal model converges to the FE model as modes are added: the peak tip deflection of a
// seed-like motion (the seed arm, 4 elements per link, its start posture, 1 s) and the whole tip
// history, relative to the FE peak; with all 8 modes it is the FE model again (a change of basis).
TEST(PlanarFlexibleChainSimulation, ModalTipDeflectionConvergesToTheFiniteElementModel) {
  const auto motion = quintic(kStart, kGoal, 1.0);
  const auto times = uniformTimes(1.2, 0.001);
  auto tip = [&](const FlexibleChainParams& p) {
    const PlanarFlexibleChainResponse r =
        simulatePrescribedMotion(FlexibleChainModel(p), motion, times, tight(1e-8));
    EXPECT_TRUE(r.ok()) << r.integration.message;
    return Eigen::Matrix2Xd(r.tip_deflection);
  };
  const Eigen::Matrix2Xd fe = tip(seedArm());
  const double fe_peak = fe.colwise().norm().maxCoeff();
  ASSERT_GT(fe_peak, 1e-3);
  std::vector<double> peak_error, history_error;
  for (int k : {1, 2, 3, 8}) {
    const Eigen::Matrix2Xd reduced = tip(modal(seedArm(), k));
    peak_error.push_back(std::abs(reduced.colwise().norm().maxCoeff() - fe_peak) / fe_peak);
    history_error.push_back((reduced - fe).colwise().norm().maxCoeff() / fe_peak);
    std::cout << "k = " << k << ": peak error " << peak_error.back() << ", history error "
              << history_error.back() << "\n";
  }
  EXPECT_GT(history_error[0], history_error[1]);
  EXPECT_GT(history_error[1], history_error[2]);
  // Measured (rtol 1e-9): k = 1 1e-3 (history 1e-2), k = 2 6e-7 (3e-6), k = 3 4e-9 (2e-7).
  EXPECT_LT(peak_error[1], 0.01);     // k = 2
  EXPECT_LT(peak_error[2], 0.01);     // k = 3
  EXPECT_LT(history_error[1], 1e-3);
  EXPECT_LT(history_error[3], 1e-5);  // k = 8: the FE model
}

// The trapezoidal rule (Adams order 2) does not damp the resolved vibration numerically as BDF2
// does: at the same loose tolerances its tip history is closer to a tight reference. Measured
// on this motion: BDF2 9.8e-5 m, the trapezoid 2.5e-5 m.
TEST(PlanarFlexibleChainSimulation, TrapezoidalRuleTracksTheTipCloserThanBdf2) {
  const auto motion = quintic(kStart, kGoal, 1.0);
  const auto times = uniformTimes(1.5, 0.001);
  const FlexibleChainModel model(modal(seedArm(), 2));
  auto tip = [&](const IntegratorOptions& o) {
    const PlanarFlexibleChainResponse r = simulatePrescribedMotion(model, motion, times, o);
    EXPECT_TRUE(r.ok()) << r.integration.message;
    return Eigen::Matrix2Xd(r.tip_deflection);
  };
  const Eigen::Matrix2Xd reference = tip(tight(1e-10));
  IntegratorOptions loose = tight(1e-4);
  loose.atol = 2e-7;
  const double bdf = (tip(loose) - reference).colwise().norm().maxCoeff();
  loose.method = MultistepMethod::Adams;
  const double trapezoid = (tip(loose) - reference).colwise().norm().maxCoeff();
  std::cout << "tip error at rtol 1e-4: BDF2 " << bdf << " m, trapezoid " << trapezoid << " m\n";
  EXPECT_LT(trapezoid, 0.5 * bdf);
  EXPECT_LT(trapezoid, 5e-5);
}

TEST(PlanarFlexibleChainSimulation, IntegrationFailureIsAReportedStatus) {
  const FlexibleChainModel model(seedArm());
  IntegratorOptions o;
  o.max_steps = 5;
  const PlanarFlexibleChainResponse r =
      simulatePrescribedMotion(model, quintic(kStart, kGoal, 1.0), uniformTimes(1.0, 0.5), o);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.integration.flag_name, "CV_TOO_MUCH_WORK");
  EXPECT_EQ(r.q.cols(), static_cast<Eigen::Index>(r.times.size()));
}

// The seed file's tolerances (rtol 1e-5, atol 1e-7, BDF2) while the links stiffen towards rigid:
// every run succeeds, the peak tip deflection falls like 1/E (quasi-static response), and the
// torques approach the rigid arm's. At E x 1e6 the deflections (~1e-8 m) are below atol itself.
TEST(PlanarFlexibleChainSimulation, NearRigidLinksIntegrateAtTheSeedTolerances) {
  IntegratorOptions o;
  o.rtol = 1e-5;
  o.atol = 1e-7;
  o.max_order = 2;
  double previous_peak = 0.0;
  // Stiffness ratios 100 apart. Between about x3e5 and x1e6 whether BDF2 gets through the
  // motion's end is decided by round-off: the Newton matrix's stiff block (~1e17) leaves the
  // corrector near the error test's floor, and a 1e-12 relative change of an exact Jacobian flips
  // the outcome either way (measured with both the point-by-point and the link-moment paths).
  for (double scale : {1.0, 1e1, 1e3, 1e5, 1e7}) {
    const FlexibleChainParams p = seedArm(scale);
    const FlexibleChainModel model(p);
    const PlanarFlexibleChainResponse r =
        simulatePrescribedMotion(model, quintic(kStart, kGoal, 1.0), uniformTimes(1.0, 0.001), o);
    ASSERT_TRUE(r.ok()) << "stiffness x" << scale << ": " << r.integration.message;
    const double peak = r.tip_deflection_norm.maxCoeff();
    if (scale >= 1e5) {
      // Quasi-static: 100 x stiffer, 100 x smaller (within 10 %).
      EXPECT_NEAR(previous_peak / peak, 100.0, 10.0) << "stiffness x" << scale;
    }
    previous_peak = peak;
    if (scale == 1e7) {
      double worst = 0.0, biggest = 0.0;
      for (std::size_t k = 0; k < r.times.size(); k += 10) {
        const Eigen::Vector3d rigid = rigidTorque(p, r.q.col(k), r.qd.col(k), r.qdd.col(k));
        worst = std::max(worst, (r.tau.col(k) - rigid).cwiseAbs().maxCoeff());
        biggest = std::max(biggest, rigid.cwiseAbs().maxCoeff());
      }
      EXPECT_LT(worst, 1e-2 * biggest);  // the bound of StiffLinksApproachRigidArmTorques
    }
  }
}

// The quintic to kGoal + σ0 e_0 + σ1 e_2 (σ = 0 simulated): exact derivatives for the
// sensitivities, and the motion at any σ for central differences.
ParametricJointMotion quinticToMovedGoal(double T) {
  ParametricJointMotion m;
  m.parameters = 2;
  m.values = quintic(kStart, kGoal, T);
  m.with_derivatives = [T](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                           Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::MatrixXd> dq,
                           Eigen::Ref<Eigen::MatrixXd> dqd, Eigen::Ref<Eigen::MatrixXd> dqdd) {
    quintic(kStart, kGoal, T)(t, q, qd, qdd);
    const Eigen::Vector3d unit = Eigen::Vector3d::Ones();
    Eigen::VectorXd p(3), dp(3), ddp(3);
    quintic(Eigen::Vector3d::Zero(), unit, T)(t, p, dp, ddp);  // the shape and its rates
    dq.setZero();
    dqd.setZero();
    dqdd.setZero();
    for (const auto& [column, joint] : {std::pair{0, 0}, {1, 2}}) {
      dq(joint, column) = p[joint];
      dqd(joint, column) = dp[joint];
      dqdd(joint, column) = ddp[joint];
    }
  };
  return m;
}

// ∂tip and ∂τ chained from CVODES' S against central differences of whole simulations, and the
// chaining restricted to chosen samples: the same numbers there, NaN elsewhere.
TEST(PlanarFlexibleChainSimulation, ChainedSensitivitiesMatchDifferencesAndCanBeRestrictedToSamples) {
  const FlexibleChainModel model(modal(seedArm(), 2));
  const double T = 0.5;
  const std::vector<double> times = uniformTimes(T, 0.01);
  const ParametricJointMotion motion = quinticToMovedGoal(T);
  SensitivityOptions sensitivity;
  sensitivity.error_control = true;
  PlanarFlexibleChainSensitivities full;
  const PlanarFlexibleChainResponse r = simulatePrescribedMotionWithSensitivities(model, motion, times, tight(1e-9),
                                                                  sensitivity, full);
  ASSERT_TRUE(r.ok());
  const Eigen::Index k_tip = 37, k_tau = 30;
  // Large enough that the two integrations' own errors (~1e-10 m over the motion) stay far below
  // the difference; the truncation error is O(h²).
  const double h = 1e-3;
  for (int c = 0; c < 2; ++c) {
    const Eigen::Vector3d e = c == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
    const PlanarFlexibleChainResponse plus =
        simulatePrescribedMotion(model, quintic(kStart, kGoal + h * e, T), times, tight(1e-9));
    const PlanarFlexibleChainResponse minus =
        simulatePrescribedMotion(model, quintic(kStart, kGoal - h * e, T), times, tight(1e-9));
    const Eigen::Vector2d dtip = (plus.tip_deflection.col(k_tip) - minus.tip_deflection.col(k_tip)) / (2 * h);
    const Eigen::Vector3d dtau = (plus.tau.col(k_tau) - minus.tau.col(k_tau)) / (2 * h);
    EXPECT_LT((full.dtip[k_tip].col(c) - dtip).norm(), 1e-5 * dtip.norm()) << "column " << c;
    EXPECT_LT((full.dtau[k_tau].col(c) - dtau).norm(), 1e-5 * dtau.norm()) << "column " << c;
  }

  PlanarFlexibleChainOutputOptions outputs;
  outputs.chained_samples = [&](const PlanarFlexibleChainResponse& response, std::vector<Eigen::Index>& tip,
                                std::vector<Eigen::Index>& torque) {
    EXPECT_EQ(response.times.size(), times.size());
    tip.push_back(k_tip);
    torque.push_back(k_tau);
  };
  PlanarFlexibleChainSensitivities some;
  simulatePrescribedMotionWithSensitivities(model, motion, times, tight(1e-9), sensitivity, some,
                                            outputs);
  EXPECT_EQ(some.dtip[k_tip], full.dtip[k_tip]);
  EXPECT_EQ(some.dtau[k_tau], full.dtau[k_tau]);
  EXPECT_EQ(some.dq[k_tau], full.dq[k_tau]);
  EXPECT_TRUE(some.dtip[k_tau].array().isNaN().all());
  EXPECT_TRUE(some.dtau[k_tip].array().isNaN().all());
  EXPECT_TRUE(some.dq[0].array().isNaN().all());

  outputs.chained_samples = [&](const PlanarFlexibleChainResponse&, std::vector<Eigen::Index>& tip,
                                std::vector<Eigen::Index>&) {
    tip.push_back(static_cast<Eigen::Index>(times.size()));
  };
  EXPECT_THROW(simulatePrescribedMotionWithSensitivities(model, motion, times, tight(1e-9),
                                                         sensitivity, some, outputs),
               std::invalid_argument);
}

TEST(PlanarFlexibleChainSimulation, UniformTimesIncludeTheEnd) {
  const auto t = uniformTimes(0.25, 0.1);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_DOUBLE_EQ(t.back(), 0.25);
  EXPECT_EQ(uniformTimes(2.0, 0.001).size(), 2001u);
  EXPECT_THROW(uniformTimes(1.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
