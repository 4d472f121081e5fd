#include "planning/trajectory/task_space_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Elementary rotations written out, independent of the library.
Eigen::Matrix3d rotZ(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}
Eigen::Matrix3d rotY(double b) {
  Eigen::Matrix3d r;
  r << std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b);
  return r;
}
Eigen::Matrix3d rotX(double g) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(g), -std::sin(g), 0, std::sin(g), std::cos(g);
  return r;
}

// The axial vector of the skew part of m: vee(m) for m = [w]×.
Eigen::Vector3d vee(const Eigen::Matrix3d& m) {
  return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

// Rotation vector (axis · angle) of a rotation matrix.
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

double scaled(double reference) { return std::max(1.0, std::abs(reference)); }

// Largest error seen in a test, recorded as a test property (visible in --gtest_output=xml).
class WorstError {
 public:
  explicit WorstError(std::string name) : name_(std::move(name)) {}
  ~WorstError() {
    std::ostringstream out;
    out << std::scientific << std::setprecision(2) << worst_;
    ::testing::Test::RecordProperty(name_, out.str());
  }
  double operator()(double error) {
    worst_ = std::max(worst_, error);
    return error;
  }

 private:
  std::string name_;
  double worst_ = 0.0;
};

// Random task-space data: positions in ±0.5 m, yaw and roll in ±π, pitch in ±1.2 rad (any
// value would do for the forward map; this keeps the FD comparisons well scaled).
TrajectoryParameters randomTaskParams(int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-0.5, 0.5), ang(-kPi, kPi), pitch(-1.2, 1.2),
      rate(-1.0, 1.0), dur(0.5, 2.0);
  auto pose = [&] {
    PoseCoordinates s;
    s << pos(rng), pos(rng), pos(rng), ang(rng), pitch(rng), ang(rng);
    return s;
  };
  TrajectoryParameters p;
  p.q0 = pose();
  p.via_q.resize(6, m);
  p.via_qd.resize(6, m);
  for (int k = 0; k < m; ++k) {
    p.via_q.col(k) = pose();
    for (int c = 0; c < 6; ++c) p.via_qd(c, k) = rate(rng);
  }
  p.q_goal = pose();
  p.durations.resize(m + 1);
  for (int k = 0; k <= m; ++k) p.durations(k) = dur(rng);
  return p;
}

TaskSpaceState stateAt(const TaskSpaceTrajectory& traj, double t) {
  TaskSpaceState s;
  traj.evaluate(t, s);
  return s;
}

// The six physical quantities side by side: position, rotation, v, ω, a, ω̇.
using PhysicalBlock = Eigen::Matrix<double, 3, 6>;
constexpr const char* kPhysicalNames[6] = {
    "position", "rotation", "velocity", "angular velocity", "acceleration", "angular acceleration"};

PhysicalBlock exactColumn(const TaskSpaceStateDerivatives& d, int i) {
  PhysicalBlock b;
  b << d.dposition_dp.col(i), d.drotation_dp.col(i), d.dvelocity_dp.col(i),
      d.dangular_velocity_dp.col(i), d.dacceleration_dp.col(i), d.dangular_acceleration_dp.col(i);
  return b;
}

// Central difference D(h) w.r.t. p_i at time t; the rotation column is the rotation vector of
// R(p+h) R(p-h)ᵀ over 2h. D(h) is even in h, so (4 D(h) - D(2h)) / 3 leaves an O(h⁴) error: the
// plain difference needs h so small that the trajectory's own round-off (~1e-13) shows through.
PhysicalBlock centralDifference(const TaskSpaceTrajectory& traj, const Eigen::VectorXd& p, int i,
                                double h, double t) {
  Eigen::VectorXd pp = p, pm = p;
  pp(i) += h;
  pm(i) -= h;
  const Eigen::VectorXd& q0 = traj.coordinates().parameters().q0;
  const TaskSpaceState a = stateAt(TaskSpaceTrajectory(traj.layout().unpack(pp, q0)), t);
  const TaskSpaceState b = stateAt(TaskSpaceTrajectory(traj.layout().unpack(pm, q0)), t);
  PhysicalBlock fd;
  fd << a.position - b.position, rotationVector(a.rotation * b.rotation.transpose()),
      a.velocity - b.velocity, a.angular_velocity - b.angular_velocity,
      a.acceleration - b.acceleration, a.angular_acceleration - b.angular_acceleration;
  return fd / (2 * h);
}

// Times strictly inside every segment (margin 5% of its duration), several per segment, so the
// last segment is always included and no FD stencil crosses a via point.
std::vector<double> interiorTimes(const TaskSpaceTrajectory& traj, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  std::vector<double> times;
  for (int k = 0; k < traj.segments(); ++k) {
    const double t0 = traj.segmentStart(k);
    const double T = traj.segmentStart(k + 1) - t0;
    for (int i = 0; i < 3; ++i) times.push_back(t0 + u(rng) * T);
  }
  return times;
}

// ------------------------------------------------------------------ pose helpers

TEST(Pose, RotationFromZYXIsTheProductOfElementaryRotationsAndRoundTrips) {
  WorstError product("worst_product_error"), angles("worst_angle_round_trip_error");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(-kPi, kPi), pitch(-1.4, 1.4);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d abg(ang(rng), pitch(rng), ang(rng));
    const Eigen::Matrix3d r = rotationFromZYX(abg);
    const Eigen::Matrix3d expected = rotZ(abg(0)) * rotY(abg(1)) * rotX(abg(2));
    EXPECT_LT(product((r - expected).cwiseAbs().maxCoeff()), 1e-15);
    EXPECT_LT(angles((zyxFromRotation(r) - abg).cwiseAbs().maxCoeff()), 1e-12) << abg.transpose();
  }
}

TEST(Pose, AnglesOfArbitraryRotationsReproduceThem) {
  WorstError err("worst_rotation_round_trip_error");
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    const Eigen::Matrix3d r = q.toRotationMatrix();
    const Eigen::Vector3d abg = zyxFromRotation(r);
    EXPECT_LE(std::abs(abg(1)), kPi / 2);
    EXPECT_LT(err((rotationFromZYX(abg) - r).cwiseAbs().maxCoeff()), 1e-14);

    const Pose pose{Eigen::Vector3d(g(rng), g(rng), g(rng)), r};
    const Pose back = poseFromCoordinates(coordinatesFromPose(pose));
    EXPECT_EQ(back.position, pose.position);
    EXPECT_LT((back.rotation - r).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(Pose, GimbalLockPutsTheWholeYawIntoAlpha) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-kPi, kPi);
  for (const double beta : {kPi / 2, -kPi / 2}) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Matrix3d r = rotationFromZYX(Eigen::Vector3d(ang(rng), beta, ang(rng)));
      const Eigen::Vector3d abg = zyxFromRotation(r);
      EXPECT_EQ(abg(2), 0.0);
      EXPECT_NEAR(abg(1), beta, 1e-15);
      EXPECT_LT((rotationFromZYX(abg) - r).cwiseAbs().maxCoeff(), 1e-14);
    }
  }
}

TEST(Pose, AngularMotionPartialsMatchCentralDifferences) {
  WorstError err("worst_angular_partial_error");
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ang(-kPi, kPi), u(-2.0, 2.0);
  const double h = 1e-6;
  for (int i = 0; i < 50; ++i) {
    Eigen::Vector3d x[3] = {
        {ang(rng), ang(rng), ang(rng)}, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}};
    const ZyxAngularMotion m = zyxAngularMotion(x[0], x[1], x[2]);
    EXPECT_LT((m.rate_map - zyxRateMap(x[0])).norm(), 1e-15);
    EXPECT_LT((m.rate_map_derivative - zyxRateMapDerivative(x[0], x[1])).norm(), 1e-15);
    // Expected ∂(ω, ω̇)/∂(ψ, ψ̇, ψ̈) blocks: row = quantity, column = argument.
    const Eigen::Matrix3d zero = Eigen::Matrix3d::Zero();
    const Eigen::Matrix3d* jac[2][3] = {{&m.domega_dangles, &m.rate_map, &zero},
                                        {&m.domega_dot_dangles, &m.domega_dot_drates, &m.rate_map}};
    for (int arg = 0; arg < 3; ++arg) {
      for (int c = 0; c < 3; ++c) {
        Eigen::Vector3d xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
        xp[arg](c) += h;
        xm[arg](c) -= h;
        const ZyxAngularMotion mp = zyxAngularMotion(xp[0], xp[1], xp[2]);
        const ZyxAngularMotion mm = zyxAngularMotion(xm[0], xm[1], xm[2]);
        const Eigen::Vector3d fd_w = (mp.omega - mm.omega) / (2 * h);
        const Eigen::Vector3d fd_wd = (mp.omega_dot - mm.omega_dot) / (2 * h);
        EXPECT_LT(err((jac[0][arg]->col(c) - fd_w).norm() / scaled(fd_w.norm())), 1e-8);
        EXPECT_LT(err((jac[1][arg]->col(c) - fd_wd).norm() / scaled(fd_wd.norm())), 1e-8);
      }
    }
  }
}

TEST(Pose, RateMapDerivativeIsTheTimeDerivativeOfE) {
  // ψ(t) = ψ0 + ψ̇0 t: Ė at t = 0 against the central difference of E.
  const Eigen::Vector3d psi(0.3, -0.7, 1.1), rate(-0.4, 0.9, 0.25);
  const double h = 1e-6;
  const Eigen::Matrix3d fd = (zyxRateMap(psi + h * rate) - zyxRateMap(psi - h * rate)) / (2 * h);
  EXPECT_LT((zyxRateMapDerivative(psi, rate) - fd).norm(), 1e-9);
}

TEST(Pose, RateFromAngularVelocityInvertsE) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> ang(-kPi, kPi), pitch(-1.5, 1.5), u(-2.0, 2.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d abg(ang(rng), pitch(rng), ang(rng)), omega(u(rng), u(rng), u(rng));
    const Eigen::Vector3d rate = zyxRateFromAngularVelocity(abg, omega);
    EXPECT_LT((zyxRateMap(abg) * rate - omega).norm(), 1e-13);
  }
  EXPECT_THROW(
      zyxRateFromAngularVelocity(Eigen::Vector3d(0.2, kPi / 2, 0.1), Eigen::Vector3d(1, 0, 0)),
      std::invalid_argument);
}

// ------------------------------------------------------------------ the trajectory

class TaskSpaceByViaCount : public ::testing::TestWithParam<int> {};

TEST_P(TaskSpaceByViaCount, RestAtBothEndsAndViaPosesHitWithTheirRates) {
  // Round-off of evaluating the segment polynomials at τ = T_k, as in the joint-space tests.
  constexpr double kRoundOff = 1e-11;
  WorstError err("worst_boundary_error");
  const int m = GetParam();
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const TrajectoryParameters p = randomTaskParams(m, 100 * seed + m);
    const TaskSpaceTrajectory traj(p);
    ASSERT_EQ(traj.parameterCount(), 13 * m + 7);

    struct End {
      double t;
      PoseCoordinates s;
    };
    for (const End& end : {End{-1.0, p.q0}, End{0.0, p.q0}, End{traj.duration(), p.q_goal},
                           End{traj.duration() + 1.0, p.q_goal}}) {
      const TaskSpaceState st = stateAt(traj, end.t);
      EXPECT_LT(err((st.s - end.s).norm()), kRoundOff) << "t = " << end.t;
      EXPECT_LT(err((st.position - end.s.head<3>()).norm()), kRoundOff);
      EXPECT_LT(err((st.rotation - rotationFromZYX(end.s.tail<3>())).norm()), kRoundOff);
      EXPECT_LT(err(st.velocity.norm() + st.angular_velocity.norm()), kRoundOff) << "t = " << end.t;
      EXPECT_LT(err(st.acceleration.norm() + st.angular_acceleration.norm()), kRoundOff)
          << "t = " << end.t;
    }

    for (int k = 0; k < m; ++k) {
      const PoseCoordinates via = p.via_q.col(k), rate = p.via_qd.col(k);
      const Eigen::Vector3d omega = zyxRateMap(via.tail<3>()) * rate.tail<3>();
      const double tk = traj.segmentStart(k + 1);
      // The departing segment exactly at t_k, the arriving one a rounding step before it.
      for (const double t : {tk, std::nextafter(tk, 0.0)}) {
        const TaskSpaceState st = stateAt(traj, t);
        EXPECT_LT(err((st.s - via).norm()), kRoundOff) << "via " << k;
        EXPECT_LT(err((st.sd - rate).norm()), kRoundOff) << "via " << k;
        EXPECT_LT(err((st.position - via.head<3>()).norm()), kRoundOff);
        EXPECT_LT(err((st.rotation - rotationFromZYX(via.tail<3>())).norm()), kRoundOff);
        EXPECT_LT(err((st.velocity - rate.head<3>()).norm()), kRoundOff);
        EXPECT_LT(err((st.angular_velocity - omega).norm()), kRoundOff);
      }
    }
  }
}

// Central time differences D(h) at t of position, R, v and ω, as 3-vectors: the rotation one is
// the axial vector of Ṙ Rᵀ with Ṙ = (R(t+h) - R(t-h)) / 2h. Even in h, like centralDifference().
Eigen::Matrix<double, 3, 4> timeDifference(const TaskSpaceTrajectory& traj, double t, double h) {
  const TaskSpaceState st = stateAt(traj, t), a = stateAt(traj, t + h), b = stateAt(traj, t - h);
  Eigen::Matrix<double, 3, 4> fd;
  fd << a.position - b.position, vee((a.rotation - b.rotation) * st.rotation.transpose()),
      a.velocity - b.velocity, a.angular_velocity - b.angular_velocity;
  return fd / (2 * h);
}

TEST_P(TaskSpaceByViaCount, PhysicalRatesMatchTimeDifferences) {
  WorstError err("worst_time_fd_relative_error");
  constexpr const char* kNames[4] = {"velocity", "angular velocity", "acceleration",
                                     "angular acceleration"};
  const int m = GetParam();
  const double h = 1e-4;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const TaskSpaceTrajectory traj(randomTaskParams(m, 200 * seed + m));
    for (const double t : interiorTimes(traj, seed)) {
      const TaskSpaceState st = stateAt(traj, t);
      const Eigen::Matrix<double, 3, 4> fd =
          (4.0 * timeDifference(traj, t, h) - timeDifference(traj, t, 2 * h)) / 3.0;
      Eigen::Matrix<double, 3, 4> exact;
      exact << st.velocity, st.angular_velocity, st.acceleration, st.angular_acceleration;
      for (int q = 0; q < 4; ++q) {
        EXPECT_LT(err((exact.col(q) - fd.col(q)).norm() / scaled(fd.col(q).norm())), 1e-7)
            << kNames[q] << ", t = " << t << ", m = " << m;
      }
    }
  }
}

TEST_P(TaskSpaceByViaCount, ParameterDerivativesMatchCentralDifferences) {
  WorstError err("worst_parameter_fd_relative_error");
  const int m = GetParam();
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const TrajectoryParameters params = randomTaskParams(m, 300 * seed + m);
    const TaskSpaceTrajectory traj(params);
    const Eigen::VectorXd p = traj.layout().pack(params);
    const int np = traj.parameterCount();
    for (const double t : interiorTimes(traj, seed + 50)) {
      TaskSpaceState st;
      TaskSpaceStateDerivatives d(np);
      traj.evaluateWithDerivatives(t, st, d);
      const TaskSpaceState plain = stateAt(traj, t);
      EXPECT_EQ(st.angular_acceleration, plain.angular_acceleration);
      EXPECT_LT((st.rotation - plain.rotation).norm(), 1e-15);

      for (int i = 0; i < np; ++i) {
        const double h = 1e-4 * scaled(p(i));
        const PhysicalBlock fd =
            (4.0 * centralDifference(traj, p, i, h, t) - centralDifference(traj, p, i, 2 * h, t)) /
            3.0;
        const PhysicalBlock exact = exactColumn(d, i);
        for (int q = 0; q < 6; ++q) {
          EXPECT_LT(err((exact.col(q) - fd.col(q)).norm() / scaled(fd.col(q).norm())), 1e-7)
              << kPhysicalNames[q] << ", parameter " << i << ", t = " << t << ", m = " << m;
        }
      }
    }
  }
}

TEST_P(TaskSpaceByViaCount, CoordinateViewIsTheInnerTrajectory) {
  const int m = GetParam();
  const TrajectoryParameters params = randomTaskParams(m, 400 + m);
  const TaskSpaceTrajectory traj(params);
  const QuarticQuinticTrajectory inner(params);
  const int np = traj.parameterCount();
  Eigen::VectorXd q(6), qd(6), qdd(6);
  Eigen::MatrixXd dq(6, np), dqd(6, np), dqdd(6, np);
  for (const double t : interiorTimes(traj, 9)) {
    TaskSpaceState st;
    TaskSpaceStateDerivatives d(np);
    traj.evaluateWithDerivatives(t, st, d);
    inner.evaluateWithDerivatives(t, q, qd, qdd, dq, dqd, dqdd);
    EXPECT_EQ(Eigen::VectorXd(st.s), q);
    EXPECT_EQ(Eigen::VectorXd(st.sdd), qdd);
    EXPECT_EQ(Eigen::MatrixXd(d.dsd_dp), dqd);
    EXPECT_EQ(Eigen::MatrixXd(d.dsdd_dp), dqdd);
  }
}

TEST_P(TaskSpaceByViaCount, CoordinateExtremaBoundTheMotionAndAreAttained) {
  const int m = GetParam();
  const TaskSpaceTrajectory traj(randomTaskParams(m, 500 + m));
  const std::vector<JointExtrema> ex = traj.coordinateExtrema();
  ASSERT_EQ(ex.size(), 6u);
  std::vector<JointExtrema> again(6);
  traj.coordinateExtrema(again);

  const int samples = 4000;
  for (int c = 0; c < 6; ++c) {
    const TrajectoryQuantityExtrema* q[3] = {&ex[c].position, &ex[c].velocity, &ex[c].acceleration};
    for (int r = 0; r < 3; ++r) {
      EXPECT_EQ(q[r]->max.gradient.size(), traj.parameterCount());
      for (int i = 0; i <= samples; ++i) {
        const TaskSpaceState st = stateAt(traj, traj.duration() * i / samples);
        const double v = r == 0 ? st.s(c) : r == 1 ? st.sd(c) : st.sdd(c);
        ASSERT_LE(v, q[r]->max.value + 1e-12) << "coordinate " << c << " derivative " << r;
        ASSERT_GE(v, q[r]->min.value - 1e-12) << "coordinate " << c << " derivative " << r;
      }
      for (const TrajectoryExtremum* x : {&q[r]->max, &q[r]->min}) {
        const TaskSpaceState st = stateAt(traj, x->time);
        const double v = r == 0 ? st.s(c) : r == 1 ? st.sd(c) : st.sdd(c);
        EXPECT_NEAR(v, x->value, 1e-12 * scaled(x->value)) << "coordinate " << c;
      }
    }
    EXPECT_EQ(again[c].velocity.max.value, ex[c].velocity.max.value);
  }
}

INSTANTIATE_TEST_SUITE_P(ViaPoses, TaskSpaceByViaCount, ::testing::Values(0, 1, 2, 3));

TEST(TaskSpaceTrajectory, PlanarVariantKeepsHeightPitchAndRollFixed) {
  TrajectoryParameters p = randomTaskParams(2, 77);
  const double z = 0.3, beta = 0.4, gamma = -0.6;
  for (Eigen::Index k = 0; k < 2; ++k) {
    p.via_q.col(k).tail<4>() << z, p.via_q(3, k), beta, gamma;
    p.via_qd(2, k) = p.via_qd(4, k) = p.via_qd(5, k) = 0.0;
  }
  p.q0.tail<4>() << z, p.q0(3), beta, gamma;
  p.q_goal.tail<4>() << z, p.q_goal(3), beta, gamma;
  const TaskSpaceTrajectory traj(p);
  for (const double t : interiorTimes(traj, 4)) {
    const TaskSpaceState st = stateAt(traj, t);
    EXPECT_EQ(st.s(2), z);
    EXPECT_EQ(st.s(4), beta);
    EXPECT_EQ(st.s(5), gamma);
    EXPECT_LT((st.angular_velocity - Eigen::Vector3d(0, 0, st.sd(3))).norm(), 1e-14);
    EXPECT_LT((st.angular_acceleration - Eigen::Vector3d(0, 0, st.sdd(3))).norm(), 1e-14);
  }
  const std::vector<JointExtrema> ex = traj.coordinateExtrema();
  EXPECT_EQ(ex[TaskSpaceTrajectory::kZ].position.max.value, z);
  EXPECT_EQ(ex[TaskSpaceTrajectory::kZ].position.min.value, z);
}

TEST(TaskSpaceTrajectory, RejectsWrongCoordinateCountAndDerivativeShapes) {
  TrajectoryParameters p = randomTaskParams(1, 1);
  TrajectoryParameters three = p;
  three.q0 = p.q0.head<3>();
  try {
    const TaskSpaceTrajectory traj(three);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("TaskSpaceTrajectory"), std::string::npos) << msg;
    EXPECT_NE(msg.find("expected 6"), std::string::npos) << msg;
    EXPECT_NE(msg.find("got 3"), std::string::npos) << msg;
  }
  p.durations(0) = -1.0;
  EXPECT_THROW(TaskSpaceTrajectory{p}, std::invalid_argument);

  const TaskSpaceTrajectory traj(randomTaskParams(1, 2));
  TaskSpaceState st;
  TaskSpaceStateDerivatives d(traj.parameterCount());
  d.dangular_acceleration_dp.resize(3, 4);
  try {
    traj.evaluateWithDerivatives(0.5, st, d);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("dangular_acceleration_dp expected 3x20"), std::string::npos) << msg;
    EXPECT_NE(msg.find("got 3x4"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace flexplan
