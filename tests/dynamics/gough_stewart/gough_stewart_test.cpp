#include "dynamics/gough_stewart/gough_stewart.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "integrators/cvodes_integrator.hpp"
#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

GoughStewartParams reconstruction() { return GoughStewartParams::palidaReconstruction(); }

/// A smooth test motion: pose coordinates s(t) = s0 + A sin(ω t + φ) per coordinate.
struct Motion {
  Vector6d home = (Vector6d() << 0.0, 0.0, 0.60, 0.0, 0.0, 0.0).finished();
  Vector6d amplitude = (Vector6d() << 0.05, -0.04, 0.03, 0.15, 0.12, -0.10).finished();
  Vector6d frequency = (Vector6d() << 5.0, 6.0, 7.0, 4.5, 5.5, 6.5).finished();
  Vector6d phase = (Vector6d() << 0.3, 1.1, -0.4, 0.7, -1.2, 0.2).finished();

  Vector6d pose(double t) const {
    return home + amplitude.cwiseProduct((frequency * t + phase).array().sin().matrix());
  }
  Vector6d rate(double t) const {
    return amplitude.cwiseProduct(frequency).cwiseProduct(
        (frequency * t + phase).array().cos().matrix());
  }
  Vector6d acceleration(double t) const {
    return -amplitude.cwiseProduct(frequency.cwiseAbs2())
                .cwiseProduct((frequency * t + phase).array().sin().matrix());
  }
  /// Twist (v, ω) and its rate in the base frame.
  void twist(double t, Vector6d& twist, Vector6d& twist_rate) const {
    const Vector6d s = pose(t), sd = rate(t), sdd = acceleration(t);
    const ZyxAngularMotion w = zyxAngularMotion(s.tail<3>(), sd.tail<3>(), sdd.tail<3>());
    twist << sd.head<3>(), w.omega;
    twist_rate << sdd.head<3>(), w.omega_dot;
  }
};

Matrix3d rotationOf(const Vector6d& s) { return goughStewartRotation(s); }

Vector6d legLengths(const GoughStewartModel& model, GoughStewartData& data, const Vector6d& s) {
  evaluateKinematics(model, data, s.head<3>(), rotationOf(s));
  Vector6d l;
  for (int j = 0; j < kGoughStewartLegs; ++j) l(j) = data.legs[static_cast<std::size_t>(j)].q(2);
  return l;
}

Vector6d randomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector6d s;
  s << 0.05 * u(rng), 0.05 * u(rng), 0.60 + 0.05 * u(rng), 0.2 * u(rng), 0.15 * u(rng),
      0.15 * u(rng);
  return s;
}

Vector6d randomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector6d v;
  for (int k = 0; k < 6; ++k) v(k) = u(rng);
  return v;
}

GoughStewartBodyParams randomBody(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), positive(0.1, 1.0);
  GoughStewartBodyParams b;
  b.mass = 5.0 * positive(rng);
  b.com = Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng));
  const double a = positive(rng), c = positive(rng), d = positive(rng);
  b.inertia = {0.05 * (a + c), 0.05 * (c + d), 0.05 * (a + d),
               0.01 * u(rng),  0.01 * u(rng),  0.01 * u(rng)};
  return b;
}

/// Random identical, axisymmetric-style legs and a platform that satisfy the base-parameter
/// assumptions (diagonal inertias, COMs on the axes), on the reconstructed geometry.
GoughStewartParams randomSymmetricParams(std::mt19937& rng) {
  std::uniform_real_distribution<double> positive(0.1, 1.0), u(-1.0, 1.0);
  auto diagonal = [&](double scale) {
    return std::array<double, 6>{
        scale * positive(rng), scale * positive(rng), scale * positive(rng), 0.0, 0.0, 0.0};
  };
  GoughStewartParams p = reconstruction();
  p.platform = {3.0 * positive(rng), Vector3d(0.0, 0.0, 0.05 * u(rng)), diagonal(0.1)};
  const GoughStewartBodyParams ring{positive(rng), Vector3d(0.0, 0.0, 0.02 * u(rng)), diagonal(0.01)};
  const GoughStewartBodyParams stator{5.0 * positive(rng), Vector3d(0.0, 0.2 * positive(rng), 0.0),
                                 diagonal(0.05)};
  const GoughStewartBodyParams slider{2.0 * positive(rng), Vector3d(0.0, 0.0, -0.2 * positive(rng)),
                                 diagonal(0.03)};
  const double alpha_dry = positive(rng), beta_dry = positive(rng);
  for (GoughStewartLegParams& leg : p.legs) {
    leg.ring = ring;
    leg.stator = stator;
    leg.slider = slider;
    leg.friction = {30.0 * positive(rng), 80.0 * positive(rng), alpha_dry, beta_dry};
  }
  p.coulomb_smoothing = 0.01;
  return p;
}

// --- Inverse kinematics --------------------------------------------------------------------

TEST(GoughStewartKinematics, ClosedFormMatchesTheMdhStrutChain) {
  const GoughStewartModel model(reconstruction());
  GoughStewartData data(model);
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector6d s = randomPose(rng);
    evaluateKinematics(model, data, s.head<3>(), rotationOf(s));
    for (int j = 0; j < kGoughStewartLegs; ++j) {
      const GoughStewartLegState& leg = data.legs[static_cast<std::size_t>(j)];
      const auto frames = strutChainFrames(model, j, leg.q);
      const Vector3d b = s.head<3>() + rotationOf(s) * model.leg(j).platform_point;
      EXPECT_LT((frames[2].translation() - b).norm(), 1e-15);
      EXPECT_LT((frames[2].linear().col(2) - leg.u).norm(), 1e-15);
      EXPECT_LT((frames[1].linear().col(1) - leg.u).norm(), 1e-15);  // y₂ = z₃
      EXPECT_LT((frames[0].linear() - leg.ring_rotation).norm(), 1e-15);
      EXPECT_LT((frames[1].linear().col(2) + leg.e_alpha).norm(), 1e-15);
      EXPECT_LT((frames[2].linear().col(0) + leg.e_beta).norm(), 1e-15);
      EXPECT_LT((frames[0].translation() - model.leg(j).base_point).norm(), 1e-15);
    }
  }
}

TEST(GoughStewartKinematics, HomePoseIsSymmetricAndLeg1MatchesItsStrutVector) {
  const GoughStewartModel model(reconstruction());
  GoughStewartData data(model);
  const Vector6d lengths = legLengths(model, data, Motion{}.home);
  for (int j = 1; j < 6; ++j) EXPECT_NEAR(lengths(j), lengths(0), 1e-14);
  // Leg 1: r_AB in the base frame, then in its leg frame Rz(−15°).
  const Vector3d strut = data.legs[0].strut;
  EXPECT_NEAR(strut.z(), 0.60, 1e-15);
  const double alpha = std::atan2(data.legs[0].local.x(), data.legs[0].local.z());
  EXPECT_NEAR(data.legs[0].q(0), alpha, 1e-15);
  // Mirror-image legs 1 and 2: same α, opposite β.
  EXPECT_NEAR(data.legs[1].q(0), data.legs[0].q(0), 1e-14);
  EXPECT_NEAR(data.legs[1].q(1), -data.legs[0].q(1), 1e-14);
}

TEST(GoughStewartKinematics, InverseJacobianMatchesFiniteDifferencesOfLegLengths) {
  const GoughStewartModel model(reconstruction());
  GoughStewartData data(model);
  std::mt19937 rng(2);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector6d s = randomPose(rng);
    evaluateKinematics(model, data, s.head<3>(), rotationOf(s));
    Matrix6d analytic = data.inverse_jacobian;
    analytic.rightCols<3>() = data.inverse_jacobian.rightCols<3>() * zyxRateMap(s.tail<3>());
    Matrix6d numeric;
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
      const Vector6d step = h * Vector6d::Unit(k);
      numeric.col(k) =
          (legLengths(model, data, s + step) - legLengths(model, data, s - step)) / (2.0 * h);
    }
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(GoughStewartKinematics, JointRatesAccelerationsAndJacobianRateMatchFiniteDifferences) {
  const GoughStewartModel model(reconstruction());
  GoughStewartData data(model);
  const Motion motion;
  const double h = 1e-5;
  for (double t : {0.05, 0.31, 0.77}) {
    auto joints = [&](double time) {
      const Vector6d s = motion.pose(time);
      evaluateKinematics(model, data, s.head<3>(), rotationOf(s));
      Eigen::Matrix<double, 18, 1> q;
      for (int j = 0; j < 6; ++j) q.segment<3>(3 * j) = data.legs[static_cast<std::size_t>(j)].q;
      return q;
    };
    auto inverseJacobian = [&](double time) {
      const Vector6d s = motion.pose(time);
      evaluateKinematics(model, data, s.head<3>(), rotationOf(s));
      return Matrix6d(data.inverse_jacobian);
    };
    const Eigen::Matrix<double, 18, 1> qd_fd = (joints(t + h) - joints(t - h)) / (2.0 * h);
    const Eigen::Matrix<double, 18, 1> qdd_fd =
        (joints(t + h) - 2.0 * joints(t) + joints(t - h)) / (h * h);
    const Matrix6d jd_fd = (inverseJacobian(t + h) - inverseJacobian(t - h)) / (2.0 * h);
    Vector6d twist, rate;
    motion.twist(t, twist, rate);
    const Vector6d s = motion.pose(t);
    evaluateKinematics(model, data, s.head<3>(), rotationOf(s));
    evaluateRates(model, data, twist, rate);
    for (int j = 0; j < 6; ++j) {
      const GoughStewartLegState& leg = data.legs[static_cast<std::size_t>(j)];
      EXPECT_LT((leg.qd - qd_fd.segment<3>(3 * j)).cwiseAbs().maxCoeff(), 1e-7);
      EXPECT_LT((leg.qdd - qdd_fd.segment<3>(3 * j)).cwiseAbs().maxCoeff(), 2e-3);
    }
    EXPECT_LT((data.inverse_jacobian_rate - jd_fd).cwiseAbs().maxCoeff(), 1e-7);
    // l̈ = J⁻¹ θ̈ + J̇⁻¹ θ̇.
    const Vector6d lengths_acc = data.inverse_jacobian * rate + data.inverse_jacobian_rate * twist;
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(lengths_acc(j), data.legs[static_cast<std::size_t>(j)].qdd(2), 1e-11);
    }
  }
}

TEST(GoughStewartKinematics, ForwardKinematicsRecoversThePoseAndReportsFailure) {
  const GoughStewartModel model(reconstruction());
  GoughStewartData data(model);
  std::mt19937 rng(3);
  const Vector6d home = Motion{}.home;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector6d s = randomPose(rng);
    const Vector6d lengths = legLengths(model, data, s);
    const GoughStewartFkResult fk = forwardKinematics(model, data, lengths, home);
    ASSERT_EQ(fk.status, GoughStewartFkStatus::Converged) << toString(fk.status);
    EXPECT_LT((fk.pose - s).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE(fk.residual, 1e-12);
  }
  const Vector6d too_long = Vector6d::Constant(5.0) + Vector6d::Unit(0) * 3.0;
  const GoughStewartFkResult bad = forwardKinematics(model, data, too_long, home, {8, 1e-12});
  EXPECT_NE(bad.status, GoughStewartFkStatus::Converged);
  EXPECT_GT(bad.residual, 1e-6);
  EXPECT_EQ(forwardKinematics(model, data, -too_long, home).status, GoughStewartFkStatus::InvalidInput);
  EXPECT_THROW(forwardKinematics(model, data, too_long, home, {0, 1e-12}), std::invalid_argument);
}

// --- Inverse dynamics: closed-form cases ---------------------------------------------------

TEST(GoughStewartDynamics, PlatformOnlyStaticForcesAreTheTransposedSolveOfItsWeight) {
  GoughStewartParams p = reconstruction();
  for (GoughStewartLegParams& leg : p.legs) leg.ring = leg.stator = leg.slider = GoughStewartBodyParams{};
  const GoughStewartModel model(p);
  GoughStewartData data(model);
  std::mt19937 rng(4);
  const double weight = p.platform.mass * 9.81;
  for (int trial = 0; trial < 5; ++trial) {
    const Vector6d s = randomPose(rng);
    Vector6d forces;
    inverseDynamics(model, data, s.head<3>(), rotationOf(s), Vector6d::Zero(), Vector6d::Zero(),
                    forces);
    const Vector6d expected = data.inverse_jacobian.transpose().lu().solve(
        (Vector6d() << 0.0, 0.0, weight, 0.0, 0.0, 0.0).finished());
    EXPECT_LT((forces - expected).cwiseAbs().maxCoeff(), 1e-11);
  }
  Vector6d forces;
  const Vector6d home = Motion{}.home;
  inverseDynamics(model, data, home.head<3>(), rotationOf(home), Vector6d::Zero(), Vector6d::Zero(),
                  forces);
  const double uz = data.legs[0].u.z();
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(forces(j), weight / (6.0 * uz), 1e-11);
}

/// Virtual power along δz at the home pose, from the energies written independently here:
/// Q = (M_zz a_z + ∂U/∂z) / (6 u_z), every leg alike by symmetry.
double closedFormVerticalForce(const GoughStewartParams& p, const GoughStewartLegState& leg,
                               double vertical_acceleration) {
  const double g = 9.81;
  const double x = leg.local.x(), y = leg.local.y(), z = leg.local.z();
  const double l = std::sqrt(x * x + y * y + z * z), rho2 = x * x + y * y;
  const double alpha = std::atan2(x, z), beta = std::atan2(y, std::hypot(x, z));
  const GoughStewartLegParams& q = p.legs[0];
  const double m3 = q.slider.mass;
  const double s2 = q.stator.mass * q.stator.com.y(), s3 = q.slider.mass * q.slider.com.z();
  // Origin inertias (diagonal, COM on the axis): I_O = I_c + m (|c|² − c_k²) per axis.
  auto origin = [](const GoughStewartBodyParams& b, int k) {
    return b.inertia[static_cast<std::size_t>(k)] +
           b.mass * (b.com.squaredNorm() - b.com(k) * b.com(k));
  };
  const double k_alpha_const = origin(q.ring, 2) + origin(q.stator, 1) + origin(q.slider, 2);
  const double k_alpha_cos =
      origin(q.stator, 0) + origin(q.slider, 0) - origin(q.stator, 1) - origin(q.slider, 2);
  const double k_beta = origin(q.stator, 2) + origin(q.slider, 1);
  // ż = 1: α̇ = −sin α/(l cos β), β̇ = −cos α sin β / l (spherical coordinates of the strut).
  const double ad = -std::sin(alpha) / (l * std::cos(beta));
  const double bd = -std::cos(alpha) * std::sin(beta) / l;
  const double uz = z / l;
  const double mzz =
      p.platform.mass + 6.0 * m3 +
      6.0 * ((k_alpha_const + k_alpha_cos * std::cos(beta) * std::cos(beta)) * ad * ad +
             k_beta * bd * bd + 2.0 * s3 * (1.0 - uz * uz) / l);
  const double du_dz = g * (p.platform.mass + 6.0 * m3 + 6.0 * (s2 + s3) * rho2 / (l * l * l));
  return (mzz * vertical_acceleration + du_dz) / (6.0 * uz);
}

TEST(GoughStewartDynamics, SymmetricStaticAndVerticalAccelerationForcesMatchTheClosedForm) {
  const GoughStewartParams p = reconstruction();
  const GoughStewartModel model(p);
  GoughStewartData data(model);
  const Vector6d home = Motion{}.home;
  for (double az : {0.0, 3.0, -7.5}) {
    Vector6d forces;
    const Vector6d rate = Vector6d::Unit(2) * az;
    inverseDynamics(model, data, home.head<3>(), rotationOf(home), Vector6d::Zero(), rate, forces);
    const double expected = closedFormVerticalForce(p, data.legs[0], az);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(forces(j), expected, 1e-10 * std::abs(expected));
  }
}

// --- Friction and energy ---------------------------------------------------------------------

TEST(GoughStewartDynamics, FrictionForcesDeliverThePowerDissipatedInAllStrutJoints) {
  const GoughStewartModel model(reconstruction());
  GoughStewartData data(model);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector6d s = randomPose(rng), twist = randomVector(rng, 0.5);
    const GoughStewartForceSplit split =
        inverseDynamicsSplit(model, data, s.head<3>(), rotationOf(s), twist, Vector6d::Zero());
    Vector6d lengths_rate = data.inverse_jacobian * twist;
    const double power = frictionPower(model, data, s.head<3>(), rotationOf(s), twist);
    EXPECT_GT(power, 0.0);
    EXPECT_NEAR(split.friction.dot(lengths_rate), power, 1e-12 * power);
  }
}

TEST(GoughStewartDynamics, ActuatorPowerEqualsEnergyRatePlusFrictionAlongASmoothMotion) {
  GoughStewartParams p = reconstruction();
  p.coulomb_smoothing = 0.02;
  const GoughStewartModel model(p);
  GoughStewartData data(model);
  const Motion motion;
  auto energy = [&](double t) {
    const Vector6d s = motion.pose(t);
    Vector6d twist, rate;
    motion.twist(t, twist, rate);
    return kineticEnergy(model, data, s.head<3>(), rotationOf(s), twist) +
           potentialEnergy(model, data, s.head<3>(), rotationOf(s));
  };
  const double h = 1e-3;
  std::vector<double> residuals, powers;
  for (double t = 0.0; t < 1.4; t += 0.0137) {
    const Vector6d s = motion.pose(t);
    Vector6d twist, rate, forces;
    motion.twist(t, twist, rate);
    inverseDynamics(model, data, s.head<3>(), rotationOf(s), twist, rate, forces);
    const double actuator_power = forces.dot(data.inverse_jacobian * twist);
    const double friction = frictionPower(model, data, s.head<3>(), rotationOf(s), twist);
    // Sixth-order central difference of T + U.
    const double energy_rate =
        (-energy(t - 3 * h) + 9.0 * energy(t - 2 * h) - 45.0 * energy(t - h) +
         45.0 * energy(t + h) - 9.0 * energy(t + 2 * h) + energy(t + 3 * h)) /
        (60.0 * h);
    residuals.push_back(std::abs(actuator_power - energy_rate - friction));
    powers.push_back(std::abs(actuator_power));
  }
  const double peak = *std::max_element(powers.begin(), powers.end());
  const double worst = *std::max_element(residuals.begin(), residuals.end());
  EXPECT_GT(peak, 10.0);
  EXPECT_LT(worst, 1e-9 * peak) << "peak power " << peak << " W, worst residual " << worst;
  char relative[32];
  std::snprintf(relative, sizeof relative, "%.3e", worst / peak);
  RecordProperty("energy_residual_relative", relative);
}

// --- Parameter-linear form -------------------------------------------------------------------

TEST(GoughStewartRegressor, FullRegressorReproducesTheModelForRandomBodiesAndGeometry) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 5; ++trial) {
    GoughStewartParams p = reconstruction();
    p.platform = randomBody(rng);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (GoughStewartLegParams& leg : p.legs) {
      leg.ring = randomBody(rng);
      leg.stator = randomBody(rng);
      leg.slider = randomBody(rng);
      leg.base_point += Vector3d(0.03 * u(rng), 0.03 * u(rng), 0.02 * u(rng));
      leg.platform_point += Vector3d(0.03 * u(rng), 0.03 * u(rng), 0.02 * u(rng));
      leg.frame_angle += 0.3 * u(rng);
    }
    const GoughStewartModel model(p);
    GoughStewartData data(model);
    const Vector6d s = randomPose(rng), twist = randomVector(rng, 1.0),
                   rate = randomVector(rng, 5.0);
    evaluateKinematics(model, data, s.head<3>(), rotationOf(s));
    evaluateRates(model, data, twist, rate);
    Vector6d wrench;
    platformWrench(model, data, {true, true, false}, wrench);
    Eigen::Matrix<double, 6, kGoughStewartFullParameters> h;
    fullRegressor(model, data, h);
    EXPECT_LT((h * fullParameters(model) - wrench).cwiseAbs().maxCoeff(),
              1e-12 * wrench.cwiseAbs().maxCoeff());
    EXPECT_FALSE(baseParameterAssumptions(model).empty());
  }
}

TEST(GoughStewartRegressor, BaseParametersGiveTheSameForcesAsTheFull19BodyModel) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 8; ++trial) {
    const GoughStewartModel model(randomSymmetricParams(rng));
    ASSERT_EQ(baseParameterAssumptions(model), "");
    GoughStewartData data(model);
    const Vector6d s = randomPose(rng), twist = randomVector(rng, 1.0),
                   rate = randomVector(rng, 5.0);
    Vector6d forces;
    inverseDynamics(model, data, s.head<3>(), rotationOf(s), twist, rate, forces);
    GoughStewartRegressor y;
    baseRegressor(model, data, y);
    const Vector6d linear =
        y.actuator_rigid * baseParameters(model) + y.actuator_friction * frictionParameters(model);
    EXPECT_LT((linear - forces).cwiseAbs().maxCoeff(), 1e-11 * forces.cwiseAbs().maxCoeff());
    // Platform space: τ = H p_rb + F p_f.
    EXPECT_LT(
        (y.rigid * baseParameters(model) + y.friction * frictionParameters(model) - data.wrench)
            .cwiseAbs()
            .maxCoeff(),
        1e-11 * data.wrench.cwiseAbs().maxCoeff());
  }
}

TEST(GoughStewartRegressor, AssumptionCheckNamesTheFirstViolation) {
  GoughStewartParams p = reconstruction();
  EXPECT_EQ(baseParameterAssumptions(GoughStewartModel(p)), "");
  p.legs[3].stator.mass = 7.0;
  EXPECT_EQ(baseParameterAssumptions(GoughStewartModel(p)),
            "legs[3].stator differs from legs[0].stator");
  p = reconstruction();
  p.platform.com = Vector3d(0.01, 0.0, 0.0);
  EXPECT_EQ(baseParameterAssumptions(GoughStewartModel(p)),
            "platform: centre of mass off the z axis");
}

// --- Split, forward dynamics, integration ------------------------------------------------------

TEST(GoughStewartDynamics, SplitPartsAddUpAndGravityIgnoresTheMotion) {
  const GoughStewartModel model(reconstruction());
  GoughStewartData data(model);
  std::mt19937 rng(8);
  const Vector6d s = randomPose(rng), twist = randomVector(rng, 1.0), rate = randomVector(rng, 5.0);
  const GoughStewartForceSplit split =
      inverseDynamicsSplit(model, data, s.head<3>(), rotationOf(s), twist, rate);
  Vector6d total, at_rest;
  inverseDynamics(model, data, s.head<3>(), rotationOf(s), twist, rate, total);
  EXPECT_LT((split.total - total).cwiseAbs().maxCoeff(), 1e-10);
  inverseDynamics(model, data, s.head<3>(), rotationOf(s), Vector6d::Zero(), Vector6d::Zero(),
                  at_rest);
  EXPECT_LT((split.gravity - at_rest).cwiseAbs().maxCoeff(), 1e-11);
  EXPECT_GT(split.inertial.norm(), 1.0);
  EXPECT_GT(split.friction.norm(), 1.0);
}

TEST(GoughStewartDynamics, ForwardDynamicsInvertsInverseDynamics) {
  const GoughStewartModel model(reconstruction());
  GoughStewartData data(model);
  std::mt19937 rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector6d s = randomPose(rng), twist = randomVector(rng, 1.0),
                   rate = randomVector(rng, 5.0);
    Vector6d forces, recovered;
    inverseDynamics(model, data, s.head<3>(), rotationOf(s), twist, rate, forces);
    ASSERT_TRUE(forwardDynamics(model, data, s.head<3>(), rotationOf(s), twist, forces, recovered));
    EXPECT_LT((recovered - rate).cwiseAbs().maxCoeff(), 1e-10);
    Matrix6d mass;
    massMatrix(model, data, s.head<3>(), rotationOf(s), mass);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(mass).eigenvalues().minCoeff(), 0.0);
    // 2T = θ̇ᵀ M θ̇.
    EXPECT_NEAR(twist.dot(mass * twist),
                2.0 * kineticEnergy(model, data, s.head<3>(), rotationOf(s), twist), 1e-11);
  }
}

/// Passive platform (no actuator force, no friction) under CVODES: y = (r_E, ψ, v, ω).
class PassiveGoughStewart final : public OdeSystem {
 public:
  explicit PassiveGoughStewart(const GoughStewartModel& model) : model_(model), data_(model) {}
  int size() const override { return 12; }
  void rhs(double /*t*/, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    const Vector6d s = y.head<6>(), twist = y.tail<6>();
    ydot.head<3>() = twist.head<3>();
    ydot.segment<3>(3) = zyxRateFromAngularVelocity(s.tail<3>(), twist.tail<3>());
    Vector6d rate;
    if (!forwardDynamics(model_, data_, s.head<3>(), goughStewartRotation(s), twist, Vector6d::Zero(),
                         rate)) {
      throw std::runtime_error("singular hexapod");
    }
    ydot.tail<6>() = rate;
  }

 private:
  const GoughStewartModel& model_;
  GoughStewartData data_;
};

TEST(GoughStewartDynamics, PassiveMotionUnderCvodesConservesEnergy) {
  GoughStewartParams p = reconstruction();
  for (GoughStewartLegParams& leg : p.legs) leg.friction = {};
  const GoughStewartModel model(p);
  GoughStewartData data(model);
  PassiveGoughStewart system(model);
  Eigen::VectorXd y0(12);
  y0 << Motion{}.home, 0.1, -0.05, 0.2, 0.3, -0.2, 0.1;
  IntegratorOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  const IntegrationResult result = CvodesIntegrator(options).integrate(system, 0.0, y0, {0.1, 0.2});
  ASSERT_EQ(result.status, IntegratorStatus::Success) << result.message;
  auto energy = [&](const Eigen::VectorXd& y) {
    const Vector6d s = y.head<6>(), twist = y.tail<6>();
    return kineticEnergy(model, data, s.head<3>(), goughStewartRotation(s), twist) +
           potentialEnergy(model, data, s.head<3>(), goughStewartRotation(s));
  };
  const double e0 = energy(y0);
  EXPECT_GT((result.states.col(1).head<3>() - y0.head<3>()).norm(), 0.01);  // it did move
  EXPECT_NEAR(energy(result.states.col(1)), e0, 1e-6 * std::abs(e0));
}

TEST(GoughStewartModel, ValidationNamesTheField) {
  GoughStewartParams p = reconstruction();
  p.legs[2].slider.mass = -1.0;
  try {
    GoughStewartModel model(p);
    FAIL() << "accepted a negative mass";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("legs[2].slider.mass"), std::string::npos);
  }
  p = reconstruction();
  p.coulomb_smoothing = -0.1;
  EXPECT_THROW(GoughStewartModel{p}, std::invalid_argument);
}

TEST(GoughStewartModel, SmoothSignIsTanhOrTheExactSign) {
  EXPECT_EQ(smoothSign(0.0, 0.0), 0.0);
  EXPECT_EQ(smoothSign(-2.0, 0.0), -1.0);
  EXPECT_NEAR(smoothSign(0.001, 0.001), std::tanh(1.0), 1e-15);
}

}  // namespace
}  // namespace flexplan
