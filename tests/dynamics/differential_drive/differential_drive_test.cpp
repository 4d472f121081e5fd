#include "dynamics/differential_drive/differential_drive.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace flexplan {
namespace {

using Vector2 = DifferentialDriveModel::Vector2;
using Pose = DifferentialDriveModel::Pose;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// A second, deliberately unlike robot: heavy wheels and a wide body make J12 negative, so the
// tests do not only pass for one sign of the coupling.
DifferentialDriveParams heavyWheelRobot() {
  DifferentialDriveParams p;
  p.body_mass = 4.0;
  p.body_radius = 0.35;
  p.wheel_mass = 1.5;
  p.wheel_radius = 0.10;
  p.wheel_separation = 0.40;
  p.viscous_friction = 0.02;
  p.rolling_resistance = 0.05;
  p.rolling_smoothing = 0.1;
  return p;
}

std::vector<DifferentialDriveParams> robots() {
  DifferentialDriveParams exact = DifferentialDriveParams::turtlebot3Burger();
  exact.rolling_smoothing = 0.0;
  return {DifferentialDriveParams::turtlebot3Burger(), heavyWheelRobot(), exact};
}

Vector2 randomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vector2(u(rng), u(rng));
}

// Kinetic energy written directly from the body and wheel velocities (Kardoš's kinetic energy of
// body and wheels), sharing no code with the model: ½ m_C v_C² + ½ m (v1² + v2²) + ½ J_C ω² + ½ J (q̇1² + q̇2²).
double kineticEnergyFromVelocities(const DifferentialDriveParams& p, const Vector2& qd) {
  const double v1 = p.wheel_radius * qd(0);
  const double v2 = p.wheel_radius * qd(1);
  const double vc = 0.5 * (v1 + v2);
  const double omega = (v1 - v2) / p.wheel_separation;
  const double body_yaw = 0.5 * p.body_mass * p.body_radius * p.body_radius;
  const double wheel_spin = 0.5 * p.wheel_mass * p.wheel_radius * p.wheel_radius;
  return 0.5 * p.body_mass * vc * vc + 0.5 * p.wheel_mass * (v1 * v1 + v2 * v2) +
         0.5 * body_yaw * omega * omega + 0.5 * wheel_spin * qd.squaredNorm();
}

// Classic fixed-step RK4 (the dynamics layer has no integrator; the tests bring their own).
template <int N>
using State = Eigen::Matrix<double, N, 1>;

template <int N>
State<N> rk4Step(const std::function<State<N>(double, const State<N>&)>& f, double t,
                 const State<N>& x, double h) {
  const State<N> k1 = f(t, x);
  const State<N> k2 = f(t + h / 2, x + h / 2 * k1);
  const State<N> k3 = f(t + h / 2, x + h / 2 * k2);
  const State<N> k4 = f(t + h, x + h * k3);
  return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// Central finite-difference Jacobian of f: R^N -> R^M.
template <int M, int N, class F>
Eigen::Matrix<double, M, N> centralDifference(F f, const State<N>& x, double h) {
  Eigen::Matrix<double, M, N> jac;
  for (int j = 0; j < N; ++j) {
    State<N> plus = x, minus = x;
    plus(j) += h;
    minus(j) -= h;
    jac.col(j) = (f(plus) - f(minus)) / (2 * h);
  }
  return jac;
}

template <class A, class B>
void expectRelativelyClose(const A& analytic, const B& numeric, double rel) {
  const double scale = std::max(analytic.norm(), 1e-12);
  EXPECT_LE((analytic - numeric).norm(), rel * scale) << "analytic\n"
                                                      << analytic << "\nnumeric\n"
                                                      << numeric;
}

// ---- inertia ---------------------------------------------------------------------------

TEST(DifferentialDriveInertia, QuadraticFormEqualsKineticEnergyOfBodyAndWheels) {
  std::mt19937 rng(4);
  for (const DifferentialDriveParams& p : robots()) {
    const DifferentialDriveModel model(p);
    for (int k = 0; k < 200; ++k) {
      const Vector2 qd = randomVector(rng, 7.0);
      const double expected = kineticEnergyFromVelocities(p, qd);
      EXPECT_NEAR(0.5 * qd.dot(model.inertia() * qd), expected, 1e-12 * expected);
      EXPECT_NEAR(model.kineticEnergy(qd), expected, 1e-12 * expected);
    }
  }
}

TEST(DifferentialDriveInertia, MatchesSeedFormulaAndIsSymmetricPositiveDefinite) {
  const DifferentialDriveParams p = heavyWheelRobot();
  const DifferentialDriveModel model(p);
  const double r = p.wheel_radius, L = p.wheel_separation;
  const double jc = 0.5 * p.body_mass * p.body_radius * p.body_radius;
  const double j = 0.5 * p.wheel_mass * r * r;
  const double j11 = p.body_mass * r * r / 4 + p.wheel_mass * r * r + jc * r * r / (L * L) + j;
  const double j12 = p.body_mass * r * r / 4 - jc * r * r / (L * L);
  EXPECT_NEAR(model.inertia()(0, 0), j11, 1e-15);
  EXPECT_NEAR(model.inertia()(1, 1), j11, 1e-15);
  EXPECT_NEAR(model.inertia()(0, 1), j12, 1e-15);
  EXPECT_NEAR(model.inertia()(1, 0), j12, 1e-15);
  EXPECT_LT(j12, 0.0);  // this robot is chosen to exercise the negative coupling
  EXPECT_GT(model.inertia().determinant(), 0.0);
  expectRelativelyClose(model.inverseInertia() * model.inertia(), Eigen::Matrix2d::Identity(),
                        1e-14);
  EXPECT_NEAR(model.bodyYawInertia(), jc, 1e-15);
  EXPECT_NEAR(model.wheelSpinInertia(), j, 1e-15);
}

TEST(DifferentialDriveInertia, StraightMotionSeesTranslationalInertiaSplitAcrossWheels) {
  for (DifferentialDriveParams p : robots()) {
    p.viscous_friction = p.rolling_resistance = 0.0;  // pure inertia
    const DifferentialDriveModel model(p);
    const double r = p.wheel_radius;
    const double j = 0.5 * p.wheel_mass * r * r;
    // ½ (m_C + 2m) v² + 2 · ½ J q̇² with v = r q̇: the robot's translational inertia seen at the
    // wheel angle, shared equally by the two wheels.
    const double translational = (p.body_mass + 2 * p.wheel_mass) * r * r + 2 * j;
    const Vector2 straight(1.0, 1.0);
    expectRelativelyClose(model.inertia() * straight, translational / 2 * straight, 1e-14);
    // Newton: equal torques τ0 → total push 2τ0/r on an effective mass M + 2J/r².
    const double tau0 = 0.01;
    const Vector2 qdd = model.forwardDynamics(Vector2::Zero(), Vector2(tau0, tau0));
    const double accel = (2 * tau0 / r) / (p.body_mass + 2 * p.wheel_mass + 2 * j / (r * r));
    EXPECT_NEAR(qdd(0), accel / r, 1e-12 * accel / r);
    EXPECT_NEAR(qdd(1), accel / r, 1e-12 * accel / r);
    const double speed = 0.3;
    EXPECT_NEAR(model.kineticEnergy(speed * straight), 0.5 * translational * speed * speed,
                1e-15);
  }
}

TEST(DifferentialDriveInertia, SpinInPlaceSeesRotationalInertia) {
  for (DifferentialDriveParams p : robots()) {
    p.viscous_friction = p.rolling_resistance = 0.0;
    const DifferentialDriveModel model(p);
    const double r = p.wheel_radius, L = p.wheel_separation;
    const double j = 0.5 * p.wheel_mass * r * r;
    // Yaw inertia about C: body cylinder + two wheel masses at ±L/2; seen at the wheel angle
    // through ω = 2 r q̇ / L, plus both wheels' spin.
    const double yaw = 0.5 * p.body_mass * p.body_radius * p.body_radius +
                       2 * p.wheel_mass * (L / 2) * (L / 2);
    const double rotational = yaw * (2 * r / L) * (2 * r / L) + 2 * j;
    const Vector2 spin(1.0, -1.0);
    expectRelativelyClose(model.inertia() * spin, rotational / 2 * spin, 1e-14);
    const Vector2 qdd = model.forwardDynamics(Vector2::Zero(), 0.01 * spin);
    expectRelativelyClose(qdd, 0.02 / rotational * spin, 1e-12);
  }
}

TEST(DifferentialDriveInertia, DecoupledModeDropsOnlyTheCoupling) {
  DifferentialDriveParams p = heavyWheelRobot();
  const DifferentialDriveModel coupled(p);
  p.decoupled = true;
  const DifferentialDriveModel decoupled(p);
  EXPECT_EQ(decoupled.inertia()(0, 1), 0.0);
  EXPECT_EQ(decoupled.inertia()(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(decoupled.inertia()(0, 0), coupled.inertia()(0, 0));
  EXPECT_DOUBLE_EQ(decoupled.inertia()(1, 1), coupled.inertia()(1, 1));
  // A torque on the right wheel alone: the coupled model also moves the left wheel (through
  // J12), the decoupled one does not.
  const Vector2 tau(0.5, 0.0);
  EXPECT_EQ(decoupled.forwardDynamics(Vector2::Zero(), tau)(1), 0.0);
  EXPECT_NE(coupled.forwardDynamics(Vector2::Zero(), tau)(1), 0.0);
  EXPECT_NEAR(decoupled.forwardDynamics(Vector2::Zero(), tau)(0), 0.5 / coupled.inertia()(0, 0),
              1e-12);
}

// ---- dynamics --------------------------------------------------------------------------

TEST(DifferentialDriveDynamics, InverseThenForwardRoundTrips) {
  std::mt19937 rng(7);
  std::vector<DifferentialDriveParams> all = robots();
  DifferentialDriveParams dec = heavyWheelRobot();
  dec.decoupled = true;
  all.push_back(dec);
  for (const DifferentialDriveParams& p : all) {
    const DifferentialDriveModel model(p);
    for (int k = 0; k < 100; ++k) {
      const Vector2 qd = randomVector(rng, 7.0);
      const Vector2 qdd = randomVector(rng, 50.0);
      const Vector2 tau = model.inverseDynamics(qd, qdd);
      expectRelativelyClose(model.forwardDynamics(qd, tau), qdd, 1e-12);
      const Vector2 tau_in = randomVector(rng, 0.5);
      expectRelativelyClose(model.inverseDynamics(qd, model.forwardDynamics(qd, tau_in)), tau_in,
                            1e-12);
    }
  }
}

TEST(DifferentialDriveDynamics, PowerBalanceHoldsAlongSimulatedMotion) {
  std::vector<DifferentialDriveParams> all = {DifferentialDriveParams::turtlebot3Burger(), heavyWheelRobot()};
  DifferentialDriveParams dec = DifferentialDriveParams::turtlebot3Burger();
  dec.decoupled = true;
  all.push_back(dec);
  for (const DifferentialDriveParams& p : all) {
    const DifferentialDriveModel model(p);
    const double scale = p.wheel_radius * p.body_mass;  // torques that give ~1 m/s² accelerations
    auto torque = [&](double t) {
      return Vector2(scale * (std::sin(3 * t) + 0.3), scale * std::cos(2 * t));
    };
    // Augmented state (q̇1, q̇2, input work ∫τᵀq̇, dissipated work ∫τ_Lᵀq̇).
    const std::function<State<4>(double, const State<4>&)> rhs = [&](double t,
                                                                      const State<4>& x) {
      const Vector2 qd = x.head<2>();
      const Vector2 tau = torque(t);
      State<4> dx;
      dx.head<2>() = model.forwardDynamics(qd, tau);
      dx(2) = tau.dot(qd);
      dx(3) = model.loadTorque(qd).dot(qd);
      return dx;
    };
    State<4> x(0.5, -1.0, 0.0, 0.0);
    const double e0 = model.kineticEnergy(x.head<2>());
    const double h = 1e-3;
    double t = 0.0;
    for (int step = 0; step < 3000; ++step) {
      // Pointwise: dE/dt (finite difference of E along q̇ in the direction q̈) = τᵀq̇ − τ_Lᵀq̇.
      const Vector2 qd = x.head<2>();
      const Vector2 qdd = model.forwardDynamics(qd, torque(t));
      const double d = 1e-6;
      const double dE = (model.kineticEnergy(qd + d * qdd) - model.kineticEnergy(qd - d * qdd)) /
                        (2 * d);
      const double net = torque(t).dot(qd) - model.loadTorque(qd).dot(qd);
      ASSERT_NEAR(dE, net, 1e-7 * (std::abs(net) + torque(t).norm() * qd.norm()));
      x = rk4Step<4>(rhs, t, x, h);
      t += h;
    }
    // Integrated: E(T) − E(0) = W_in − W_loss to RK4 accuracy.
    const double gained = model.kineticEnergy(x.head<2>()) - e0;
    EXPECT_NEAR(gained, x(2) - x(3), 1e-9 * (std::abs(x(2)) + std::abs(x(3))));
    EXPECT_GT(x(3), 0.0);  // the loads do dissipate
  }
}

// ---- loads -----------------------------------------------------------------------------

TEST(DifferentialDriveLoads, ViscousPlusRollingResistance) {
  DifferentialDriveParams p = heavyWheelRobot();
  p.rolling_smoothing = 0.0;
  const DifferentialDriveModel model(p);
  const Vector2 tl = model.loadTorque(Vector2(2.0, -3.0));
  EXPECT_DOUBLE_EQ(tl(0), p.viscous_friction * 2.0 + p.rolling_resistance);
  EXPECT_DOUBLE_EQ(tl(1), -p.viscous_friction * 3.0 - p.rolling_resistance);
  EXPECT_EQ(model.loadTorque(Vector2::Zero()), Vector2::Zero());  // sgn(0) = 0
}

TEST(DifferentialDriveLoads, SmoothRollingResistanceTendsToExactSign) {
  DifferentialDriveParams p = heavyWheelRobot();
  p.rolling_smoothing = 0.0;
  const DifferentialDriveModel exact(p);
  const std::vector<double> speeds = {-2.0, -0.3, -0.01, 0.004, 0.05, 1.0};
  double previous = std::numeric_limits<double>::infinity();
  for (double eps : {0.1, 0.03, 0.01, 3e-3, 1e-3, 1e-4}) {
    p.rolling_smoothing = eps;
    const DifferentialDriveModel smooth(p);
    double worst = 0.0;
    for (double s : speeds) {
      const Vector2 qd(s, -s);
      const double err = (smooth.loadTorque(qd) - exact.loadTorque(qd)).cwiseAbs().maxCoeff();
      // |tanh(x) − sgn(x)| = 2/(e^{2|x|}+1) ≤ 2 e^{−2|x|}
      EXPECT_LE(err, 2 * p.rolling_resistance * std::exp(-2 * std::abs(s) / eps) + 1e-17);
      worst = std::max(worst, err);
    }
    EXPECT_LT(worst, previous);
    previous = worst;
    EXPECT_EQ(smooth.loadTorque(Vector2::Zero()), Vector2::Zero());
  }
  EXPECT_LT(previous, 1e-15);
}

// ---- Jacobians vs central differences ---------------------------------------------------

TEST(DifferentialDriveJacobians, LoadTorqueAndForwardDynamicsMatchFiniteDifferences) {
  std::mt19937 rng(11);
  for (const DifferentialDriveParams& p : robots()) {
    const DifferentialDriveModel model(p);
    std::vector<Vector2> points = {Vector2(0.02, -0.01), Vector2(0.0, 0.3)};
    for (int k = 0; k < 20; ++k) points.push_back(randomVector(rng, 7.0));
    for (const Vector2& qd : points) {
      if (p.rolling_smoothing == 0.0 && (qd.cwiseAbs().minCoeff() < 1e-3)) continue;  // jump
      auto load = [&](const Vector2& v) { return model.loadTorque(v); };
      auto accel = [&](const Vector2& v) { return model.forwardDynamics(v, Vector2(0.1, -0.2)); };
      const Eigen::Matrix2d dl = model.loadTorqueJacobian(qd);
      EXPECT_EQ(dl(0, 1), 0.0);
      EXPECT_EQ(dl(1, 0), 0.0);
      expectRelativelyClose(dl, centralDifference<2, 2>(load, qd, 1e-6), 1e-7);
      expectRelativelyClose(model.forwardDynamicsVelocityJacobian(qd),
                            centralDifference<2, 2>(accel, qd, 1e-6), 1e-7);
    }
  }
}

TEST(DifferentialDriveJacobians, PoseRateMatchesFiniteDifferences) {
  std::mt19937 rng(13);
  const DifferentialDriveModel model(heavyWheelRobot());
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int k = 0; k < 50; ++k) {
    const Pose pose(randomVector(rng, 3.0)(0), randomVector(rng, 3.0)(1), angle(rng));
    Vector2 qd = randomVector(rng, 7.0);
    if (k == 0) qd = Vector2(2.0, 2.0);  // straight: only the θ column of ∂ṗ/∂p survives
    auto ofPose = [&](const Pose& x) { return model.poseRate(x, qd); };
    auto ofRates = [&](const Vector2& v) { return model.poseRate(pose, v); };
    expectRelativelyClose(model.poseRateJacobianPose(pose, qd),
                          centralDifference<3, 3>(ofPose, pose, 1e-6), 1e-7);
    expectRelativelyClose(model.poseRateJacobianWheelRates(pose),
                          centralDifference<3, 2>(ofRates, qd, 1e-6), 1e-7);
    expectRelativelyClose(model.bodyVelocityJacobian(),
                          centralDifference<2, 2>(
                              [&](const Vector2& v) { return model.bodyVelocity(v); }, qd, 1e-6),
                          1e-7);
  }
}

// ---- kinematics ------------------------------------------------------------------------

TEST(DifferentialDriveKinematics, BodyVelocityAndTurningRadius) {
  const DifferentialDriveParams p = DifferentialDriveParams::turtlebot3Burger();
  const DifferentialDriveModel model(p);
  const Vector2 body = model.bodyVelocity(Vector2(4.0, 2.0));
  EXPECT_DOUBLE_EQ(body(0), p.wheel_radius * 3.0);
  EXPECT_DOUBLE_EQ(body(1), p.wheel_radius * 2.0 / p.wheel_separation);  // right faster: ω > 0
  EXPECT_DOUBLE_EQ(model.turningRadius(Vector2(4.0, 2.0)), 0.08 * 6.0 / 2.0);
  EXPECT_DOUBLE_EQ(model.turningRadius(Vector2(2.0, 4.0)), -0.08 * 6.0 / 2.0);
  EXPECT_EQ(model.turningRadius(Vector2(3.0, 3.0)), std::numeric_limits<double>::infinity());
  EXPECT_EQ(model.turningRadius(Vector2(3.0, -3.0)), 0.0);
}

TEST(DifferentialDriveKinematics, WheelPositionsFollowTheSideConvention) {
  const DifferentialDriveModel model(DifferentialDriveParams::turtlebot3Burger());
  // Heading +x: the right wheel is at −y, the left at +y.
  const Pose pose(1.0, 2.0, 0.0);
  EXPECT_TRUE(model.wheelPosition(pose, DifferentialDriveWheel::Right).isApprox(Vector2(1.0, 1.92)));
  EXPECT_TRUE(model.wheelPosition(pose, DifferentialDriveWheel::Left).isApprox(Vector2(1.0, 2.08)));
  // Heading +y: the right wheel is at +x.
  const Pose north(0.0, 0.0, kPi / 2);
  EXPECT_NEAR(model.wheelPosition(north, DifferentialDriveWheel::Right)(0), 0.08, 1e-15);
}

TEST(DifferentialDriveKinematics, WheelsRollWithoutSideSlipAtTheirOwnSpeeds) {
  // Moving the pose along ṗ, each contact point must move along the heading at r q̇_i: this
  // ties wheelPosition's side convention to poseRate's sign of ω.
  std::mt19937 rng(17);
  const DifferentialDriveParams p = heavyWheelRobot();
  const DifferentialDriveModel model(p);
  for (int k = 0; k < 20; ++k) {
    const Pose pose(0.3, -0.2, 0.4 * k);
    const Vector2 qd = randomVector(rng, 5.0);
    const Pose rate = model.poseRate(pose, qd);
    const Vector2 heading(std::cos(pose(2)), std::sin(pose(2)));
    for (DifferentialDriveWheel w : {DifferentialDriveWheel::Right, DifferentialDriveWheel::Left}) {
      const double d = 1e-6;
      const Vector2 velocity =
          (model.wheelPosition(pose + d * rate, w) - model.wheelPosition(pose - d * rate, w)) /
          (2 * d);
      const Vector2 expected = p.wheel_radius * qd(static_cast<int>(w)) * heading;
      EXPECT_LE((velocity - expected).norm(), 1e-8 * (1.0 + expected.norm()));
    }
  }
}

TEST(DifferentialDriveKinematics, ConstantWheelSpeedsTraceACircleInTheRightDirection) {
  const DifferentialDriveParams p = DifferentialDriveParams::turtlebot3Burger();
  const DifferentialDriveModel model(p);
  struct Case {
    Vector2 qd;
    double theta0;
  };
  for (const Case& c : {Case{Vector2(6.0, 3.0), 0.0}, Case{Vector2(2.0, 5.0), 0.0},
                        Case{Vector2(-4.0, 1.0), 1.1}, Case{Vector2(5.0, -1.0), -2.5}}) {
    const double radius = 0.5 * p.wheel_separation * (c.qd(0) + c.qd(1)) / (c.qd(0) - c.qd(1));
    EXPECT_DOUBLE_EQ(model.turningRadius(c.qd), radius);
    const Pose start(0.4, -0.7, c.theta0);
    const Vector2 left_normal(-std::sin(c.theta0), std::cos(c.theta0));
    const Vector2 centre = start.head<2>() + radius * left_normal;
    const double omega = model.bodyVelocity(c.qd)(1);
    const double period = 2 * kPi / std::abs(omega);
    const int steps = 4000;
    const double h = period / steps;
    const std::function<State<3>(double, const State<3>&)> rhs =
        [&](double, const State<3>& x) { return State<3>(model.poseRate(x, c.qd)); };
    State<3> x = start;
    for (int k = 1; k <= steps; ++k) {
      x = rk4Step<3>(rhs, (k - 1) * h, x, h);
      ASSERT_NEAR((x.head<2>() - centre).norm(), std::abs(radius), 1e-10) << "step " << k;
      if (k == steps / 4) {
        // After a quarter turn the robot has moved towards the centre's side: to the left when
        // the right wheel is faster (ω > 0, counter-clockwise), to the right otherwise.
        const double lateral = (x.head<2>() - start.head<2>()).dot(left_normal);
        EXPECT_GT(lateral * (c.qd(0) - c.qd(1)) * (c.qd(0) + c.qd(1)), 0.0);
        if (c.theta0 == 0.0 && c.qd(0) > c.qd(1) && c.qd.sum() > 0) {
          EXPECT_GT(x(1), start(1));  // heading +x, right wheel faster: turned left, to +y
        }
      }
    }
    // Right wheel faster ⇒ counter-clockwise: θ grows by 2π over one period.
    EXPECT_NEAR(x(2) - c.theta0, c.qd(0) > c.qd(1) ? 2 * kPi : -2 * kPi, 1e-9);
    EXPECT_LE((x.head<2>() - start.head<2>()).norm(), 1e-9);            // closed circle
  }
}

// ---- parameters ------------------------------------------------------------------------

TEST(DifferentialDriveParameters, TurtleBot3BurgerDefaults) {
  const DifferentialDriveParams p = DifferentialDriveParams::turtlebot3Burger();
  EXPECT_NO_THROW(p.validate());
  EXPECT_DOUBLE_EQ(p.wheel_radius, 0.033);
  EXPECT_DOUBLE_EQ(p.wheel_separation, 0.160);
  EXPECT_NEAR(p.body_mass + 2 * p.wheel_mass, 1.0, 1e-12);
  EXPECT_FALSE(p.decoupled);
  const DifferentialDriveLimits limits = DifferentialDriveLimits::turtlebot3Burger();
  EXPECT_NO_THROW(limits.validate());
  EXPECT_NEAR(limits.max_wheel_speed, 6.6667, 1e-4);
  EXPECT_GE(limits.stall_torque, 1.0);
  EXPECT_LE(limits.stall_torque, 1.5);
  EXPECT_GE(limits.continuous_torque, 0.3);
  EXPECT_LE(limits.continuous_torque, 0.5);
  EXPECT_LT(limits.traction_torque, limits.continuous_torque);
  // Spinning in place at the wheel speed limit stays within the published yaw-rate limit.
  const DifferentialDriveModel model(p);
  EXPECT_LE(model.bodyVelocity(Vector2(limits.max_wheel_speed, -limits.max_wheel_speed))(1),
            limits.max_angular_speed);
  EXPECT_NEAR(model.bodyVelocity(Vector2::Constant(limits.max_wheel_speed))(0),
              limits.max_linear_speed, 1e-12);
}

std::string messageOf(const DifferentialDriveParams& p) {
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(DifferentialDriveParameters, InvalidValuesAreRejectedWithFieldExpectationAndValue) {
  struct Bad {
    std::function<void(DifferentialDriveParams&)> spoil;
    std::string field, expected, actual;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Bad> cases = {
      {[](DifferentialDriveParams& p) { p.body_mass = 0.0; }, "body_mass", "> 0", "got 0"},
      {[](DifferentialDriveParams& p) { p.body_radius = -0.1; }, "body_radius", ">= 0", "got -0.1"},
      {[](DifferentialDriveParams& p) { p.wheel_mass = -1.0; }, "wheel_mass", ">= 0", "got -1"},
      {[&](DifferentialDriveParams& p) { p.wheel_radius = nan; }, "wheel_radius", "> 0", "got nan"},
      {[](DifferentialDriveParams& p) { p.wheel_separation = -0.16; }, "wheel_separation", "> 0",
       "got -0.16"},
      {[](DifferentialDriveParams& p) { p.viscous_friction = -1e-3; }, "viscous_friction", ">= 0",
       "got -0.001"},
      {[](DifferentialDriveParams& p) { p.rolling_resistance = -2.0; }, "rolling_resistance", ">= 0",
       "got -2"},
      {[](DifferentialDriveParams& p) { p.rolling_smoothing = std::numeric_limits<double>::infinity(); },
       "rolling_smoothing", "finite", "got inf"},
      {[](DifferentialDriveParams& p) { p.wheel_mass = p.body_radius = 0.0; }, "wheel_mass or body_radius",
       "> 0", "got wheel_mass = 0 and body_radius = 0"},
  };
  for (const Bad& bad : cases) {
    DifferentialDriveParams p = DifferentialDriveParams::turtlebot3Burger();
    bad.spoil(p);
    const std::string msg = messageOf(p);
    EXPECT_THAT(msg, HasSubstr(bad.field));
    EXPECT_THAT(msg, HasSubstr(bad.expected));
    EXPECT_THAT(msg, HasSubstr(bad.actual));
    EXPECT_THROW(DifferentialDriveModel{p}, std::invalid_argument);  // the model validates too
  }
  // Massless wheels are fine as long as the body has a radius (and vice versa).
  DifferentialDriveParams light = DifferentialDriveParams::turtlebot3Burger();
  light.wheel_mass = 0.0;
  EXPECT_NO_THROW(DifferentialDriveModel{light});
}

TEST(DifferentialDriveParameters, InvalidLimitsAreRejected) {
  DifferentialDriveLimits limits = DifferentialDriveLimits::turtlebot3Burger();
  limits.continuous_torque = 2.0;
  try {
    limits.validate();
    FAIL() << "continuous > stall accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("continuous_torque"));
    EXPECT_THAT(e.what(), HasSubstr("<= stall_torque (1.4)"));
    EXPECT_THAT(e.what(), HasSubstr("got 2"));
  }
  limits = DifferentialDriveLimits::turtlebot3Burger();
  limits.max_wheel_speed = 0.0;
  EXPECT_THROW(limits.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
