#include "planning/trajectory/trajectory.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <unsupported/Eigen/Polynomials>

namespace flexplan {
namespace {

// Random but well-conditioned trajectory data: n joints, m via points.
TrajectoryParameters randomParams(int n, int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1.5, 1.5), vel(-1.0, 1.0), dur(0.5, 2.0);
  TrajectoryParameters p;
  p.q0.resize(n);
  p.via_q.resize(n, m);
  p.via_qd.resize(n, m);
  p.q_goal.resize(n);
  p.durations.resize(m + 1);
  for (int j = 0; j < n; ++j) {
    p.q0(j) = pos(rng);
    p.q_goal(j) = pos(rng);
    for (int k = 0; k < m; ++k) {
      p.via_q(j, k) = pos(rng);
      p.via_qd(j, k) = vel(rng);
    }
  }
  for (int k = 0; k <= m; ++k) p.durations(k) = dur(rng);
  return p;
}

// d^r/dτ^r of Σ a_i τ^i, written independently of the library.
double polyDerivative(const QuarticQuinticTrajectory::Coefficients& a, double tau, int r) {
  double v = 0.0;
  for (int i = r; i < 6; ++i) {
    double f = 1.0;
    for (int k = 0; k < r; ++k) f *= i - k;
    v += f * a(i) * std::pow(tau, i - r);
  }
  return v;
}

struct State {
  Eigen::VectorXd q, qd, qdd;
};

State evalAt(const QuarticQuinticTrajectory& traj, double t) {
  State s{Eigen::VectorXd(traj.joints()), Eigen::VectorXd(traj.joints()),
          Eigen::VectorXd(traj.joints())};
  traj.evaluate(t, s.q, s.qd, s.qdd);
  return s;
}

constexpr double kRoundOff = 1e-11;

class TrajectoryByViaCount : public ::testing::TestWithParam<int> {};

TEST_P(TrajectoryByViaCount, BoundaryConditionsHoldToRoundOff) {
  const int m = GetParam();
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const TrajectoryParameters p = randomParams(3, m, seed * 17 + m);
    const QuarticQuinticTrajectory traj(p);
    ASSERT_EQ(traj.segments(), m + 1);
    EXPECT_NEAR(traj.duration(), p.durations.sum(), kRoundOff);

    // Start at rest, evaluate() and the coefficients agree.
    const State s0 = evalAt(traj, 0.0);
    EXPECT_LT((s0.q - p.q0).norm(), kRoundOff);
    EXPECT_LT(s0.qd.norm(), kRoundOff);
    EXPECT_LT(s0.qdd.norm(), kRoundOff);
    for (int j = 0; j < 3; ++j) {
      const auto a = traj.coefficients(0, j);
      EXPECT_NEAR(polyDerivative(a, 0.0, 0), p.q0(j), kRoundOff);
      EXPECT_NEAR(polyDerivative(a, 0.0, 1), 0.0, kRoundOff);
      EXPECT_NEAR(polyDerivative(a, 0.0, 2), 0.0, kRoundOff);
    }
    // Via points: position and velocity from both sides, acceleration continuous.
    for (int k = 0; k < m; ++k) {
      const double T = p.durations(k);
      EXPECT_NEAR(traj.segmentStart(k + 1) - traj.segmentStart(k), T, kRoundOff);
      for (int j = 0; j < 3; ++j) {
        const auto left = traj.coefficients(k, j);
        const auto right = traj.coefficients(k + 1, j);
        EXPECT_EQ(left(5), 0.0) << "quartic segment " << k;
        EXPECT_NEAR(polyDerivative(left, T, 0), p.via_q(j, k), kRoundOff);
        EXPECT_NEAR(polyDerivative(left, T, 1), p.via_qd(j, k), kRoundOff);
        EXPECT_NEAR(polyDerivative(right, 0.0, 0), p.via_q(j, k), kRoundOff);
        EXPECT_NEAR(polyDerivative(right, 0.0, 1), p.via_qd(j, k), kRoundOff);
        EXPECT_NEAR(polyDerivative(left, T, 2), polyDerivative(right, 0.0, 2), kRoundOff);
      }
      const State knot = evalAt(traj, traj.segmentStart(k + 1));
      EXPECT_LT((knot.q - p.via_q.col(k)).norm(), kRoundOff);
      EXPECT_LT((knot.qd - p.via_qd.col(k)).norm(), kRoundOff);
    }
    // Goal at rest: the last polynomial's end, evaluate() at and after the end.
    for (int j = 0; j < 3; ++j) {
      const auto a = traj.coefficients(m, j);
      const double T = p.durations(m);
      EXPECT_NEAR(polyDerivative(a, T, 0), p.q_goal(j), kRoundOff);
      EXPECT_NEAR(polyDerivative(a, T, 1), 0.0, kRoundOff);
      EXPECT_NEAR(polyDerivative(a, T, 2), 0.0, kRoundOff);
    }
    for (double t : {traj.duration(), traj.duration() + 3.0}) {
      const State s = evalAt(traj, t);
      EXPECT_LT((s.q - p.q_goal).norm(), kRoundOff);
      EXPECT_LT(s.qd.norm(), kRoundOff);
      EXPECT_LT(s.qdd.norm(), kRoundOff);
    }
    const State before = evalAt(traj, -2.0);
    EXPECT_EQ(before.q, p.q0);
    EXPECT_EQ(before.qd.norm(), 0.0);
    EXPECT_EQ(before.qdd.norm(), 0.0);
  }
}

TEST_P(TrajectoryByViaCount, EvaluateMatchesCoefficientsInsideSegments) {
  const int m = GetParam();
  const QuarticQuinticTrajectory traj(randomParams(2, m, 99 + m));
  for (int k = 0; k < traj.segments(); ++k) {
    const double tau = 0.37 * traj.parameters().durations(k);
    const State s = evalAt(traj, traj.segmentStart(k) + tau);
    EXPECT_EQ(traj.segmentAt(traj.segmentStart(k) + tau), k);
    for (int j = 0; j < 2; ++j) {
      const auto a = traj.coefficients(k, j);
      EXPECT_NEAR(s.q(j), polyDerivative(a, tau, 0), kRoundOff);
      EXPECT_NEAR(s.qd(j), polyDerivative(a, tau, 1), kRoundOff);
      EXPECT_NEAR(s.qdd(j), polyDerivative(a, tau, 2), kRoundOff);
    }
  }
}

// Central differences of evaluate() over every parameter, at random t inside each segment.
TEST_P(TrajectoryByViaCount, DerivativesMatchCentralDifferences) {
  const int m = GetParam();
  const int n = 3;
  std::mt19937 rng(1234 + m);
  std::uniform_real_distribution<double> frac(0.05, 0.95);
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const TrajectoryParameters params = randomParams(n, m, seed * 31 + m);
    const QuarticQuinticTrajectory traj(params);
    const TrajectoryParameterLayout& layout = traj.layout();
    const Eigen::VectorXd p = layout.pack(params);
    const int np = traj.parameterCount();
    ASSERT_EQ(np, 2 * n * m + n + m + 1);

    std::vector<double> times;
    for (int k = 0; k < traj.segments(); ++k)
      for (int rep = 0; rep < 2; ++rep)
        times.push_back(traj.segmentStart(k) + frac(rng) * params.durations(k));
    times.push_back(traj.duration() + 0.5);  // resting at the goal
    times.push_back(-0.5);                   // resting at the start

    for (double t : times) {
      Eigen::VectorXd q(n), qd(n), qdd(n);
      Eigen::MatrixXd dq(n, np), dqd(n, np), dqdd(n, np);
      traj.evaluateWithDerivatives(t, q, qd, qdd, dq, dqd, dqdd);
      const State plain = evalAt(traj, t);
      EXPECT_EQ(q, plain.q);
      for (int i = 0; i < np; ++i) {
        const double h = 1e-6 * std::max(1.0, std::abs(p(i)));
        Eigen::VectorXd pp = p, pm = p;
        pp(i) += h;
        pm(i) -= h;
        const State sp = evalAt(QuarticQuinticTrajectory(layout.unpack(pp, params.q0)), t);
        const State sm = evalAt(QuarticQuinticTrajectory(layout.unpack(pm, params.q0)), t);
        for (int j = 0; j < n; ++j) {
          const double fq = (sp.q(j) - sm.q(j)) / (2 * h);
          const double fqd = (sp.qd(j) - sm.qd(j)) / (2 * h);
          const double fqdd = (sp.qdd(j) - sm.qdd(j)) / (2 * h);
          EXPECT_NEAR(dq(j, i), fq, 1e-6 * std::max(1.0, std::abs(fq)))
              << "t=" << t << " p" << i << " joint " << j;
          EXPECT_NEAR(dqd(j, i), fqd, 1e-6 * std::max(1.0, std::abs(fqd)))
              << "t=" << t << " p" << i << " joint " << j;
          EXPECT_NEAR(dqdd(j, i), fqdd, 1e-6 * std::max(1.0, std::abs(fqdd)))
              << "t=" << t << " p" << i << " joint " << j;
        }
      }
    }
  }
}

TEST_P(TrajectoryByViaCount, DerivativesAlongDirectionsAreTheDenseOnesTimesTheDirections) {
  const int m = GetParam();
  const int n = 3, d = 4;
  const QuarticQuinticTrajectory traj(randomParams(n, m, 17 + m));
  const int np = traj.parameterCount();
  std::mt19937 rng(99 + m);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd P(np, d);
  for (Eigen::Index i = 0; i < P.size(); ++i) P.data()[i] = u(rng);
  std::vector<double> times = {-0.5, 0.0, traj.duration(), traj.duration() + 0.5};
  for (int k = 0; k < traj.segments(); ++k) {
    times.push_back(traj.segmentStart(k));
    times.push_back(traj.segmentStart(k) + 0.37 * (traj.segmentStart(k + 1) - traj.segmentStart(k)));
  }
  for (const double t : times) {
    Eigen::VectorXd q(n), qd(n), qdd(n), q_along(n), qd_along(n), qdd_along(n);
    Eigen::MatrixXd dq(n, np), dqd(n, np), dqdd(n, np), aq(n, d), aqd(n, d), aqdd(n, d);
    traj.evaluateWithDerivatives(t, q, qd, qdd, dq, dqd, dqdd);
    traj.evaluateAlong(t, P, q_along, qd_along, qdd_along, aq, aqd, aqdd);
    EXPECT_EQ(q, q_along) << "t=" << t;
    EXPECT_EQ(qdd, qdd_along) << "t=" << t;
    EXPECT_LT((aq - dq * P).norm(), 1e-12 * (1.0 + (dq * P).norm())) << "t=" << t;
    EXPECT_LT((aqd - dqd * P).norm(), 1e-12 * (1.0 + (dqd * P).norm())) << "t=" << t;
    EXPECT_LT((aqdd - dqdd * P).norm(), 1e-12 * (1.0 + (dqdd * P).norm())) << "t=" << t;
  }
}

TEST(QuarticQuinticTrajectory, DerivativesAlongDirectionsCheckTheShapes) {
  const QuarticQuinticTrajectory traj(randomParams(3, 1, 5));
  const int np = traj.parameterCount();
  Eigen::VectorXd q(3), qd(3), qdd(3);
  Eigen::MatrixXd ok(3, 2), wrong(2, 2);
  EXPECT_THROW(traj.evaluateAlong(0.1, Eigen::MatrixXd::Zero(np + 1, 2), q, qd, qdd, ok, ok, ok),
               std::invalid_argument);
  EXPECT_THROW(traj.evaluateAlong(0.1, Eigen::MatrixXd::Zero(np, 2), q, qd, qdd, ok, wrong, ok),
               std::invalid_argument);
}

// The three quantities of a joint's extrema, with a sampler for each.
const TrajectoryQuantityExtrema& quantity(const JointExtrema& e, int r) {
  return r == 0 ? e.position : r == 1 ? e.velocity : e.acceleration;
}
double sample(const QuarticQuinticTrajectory& traj, double t, int joint, int r) {
  const State s = evalAt(traj, t);
  return r == 0 ? s.q(joint) : r == 1 ? s.qd(joint) : s.qdd(joint);
}

TEST_P(TrajectoryByViaCount, ExtremaBoundDenseSamplesAndAreAttained) {
  const int m = GetParam();
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const QuarticQuinticTrajectory traj(randomParams(3, m, seed * 7 + m));
    const auto extrema = traj.jointExtrema();
    ASSERT_EQ(extrema.size(), 3u);
    const int samples = 20000;
    for (int i = 0; i <= samples; ++i) {
      const State s = evalAt(traj, traj.duration() * i / samples);
      for (int j = 0; j < 3; ++j) {
        for (int r = 0; r < 3; ++r) {
          const TrajectoryQuantityExtrema& e = quantity(extrema[static_cast<std::size_t>(j)], r);
          const double v = r == 0 ? s.q(j) : r == 1 ? s.qd(j) : s.qdd(j);
          const double tol = 1e-12 * std::max(1.0, std::abs(v));
          ASSERT_LE(v, e.max.value + tol) << "joint " << j << " r " << r;
          ASSERT_GE(v, e.min.value - tol) << "joint " << j << " r " << r;
        }
      }
    }
    for (int j = 0; j < 3; ++j) {
      for (int r = 0; r < 3; ++r) {
        const TrajectoryQuantityExtrema& e = quantity(extrema[static_cast<std::size_t>(j)], r);
        ASSERT_LE(e.min.value, e.max.value);
        for (const TrajectoryExtremum* x : {&e.max, &e.min}) {
          // Attained where reported, and the samples right around it come within 1e-9.
          ASSERT_GE(x->time, traj.segmentStart(x->segment) - 1e-12);
          ASSERT_LE(x->time, traj.segmentStart(x->segment + 1) + 1e-12);
          ASSERT_EQ(x->gradient.size(), traj.parameterCount());
          EXPECT_NEAR(sample(traj, x->time, j, r), x->value,
                      1e-12 * std::max(1.0, std::abs(x->value)));
          double closest = std::numeric_limits<double>::infinity();
          for (int i = -1000; i <= 1000; ++i) {
            const double t = std::clamp(x->time + 1e-7 * i, 0.0, traj.duration());
            closest = std::min(closest, std::abs(sample(traj, t, j, r) - x->value));
          }
          EXPECT_LT(closest, 1e-9);
        }
      }
    }
  }
}

// An independent exact answer: candidates from Eigen's companion-matrix polynomial roots.
TEST_P(TrajectoryByViaCount, ExtremaMatchCompanionMatrixRoots) {
  const int m = GetParam();
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const QuarticQuinticTrajectory traj(randomParams(3, m, seed * 13 + m));
    const auto extrema = traj.jointExtrema();
    for (int j = 0; j < 3; ++j) {
      for (int r = 0; r < 3; ++r) {
        double hi = -std::numeric_limits<double>::infinity(), lo = -hi;
        for (int k = 0; k < traj.segments(); ++k) {
          const auto a = traj.coefficients(k, j);
          const double T = traj.parameters().durations(k);
          std::vector<double> cands{0.0, T};
          // Coefficients of the (r+1)-th derivative, leading zeros trimmed.
          Eigen::VectorXd d = Eigen::VectorXd::Zero(5 - r);
          for (int i = r + 1; i < 6; ++i) {
            double f = 1.0;
            for (int l = 0; l < r + 1; ++l) f *= i - l;
            d(i - r - 1) = f * a(i);
          }
          Eigen::Index deg = d.size() - 1;
          while (deg > 0 && d(deg) == 0.0) --deg;
          if (deg >= 1) {
            Eigen::PolynomialSolver<double, Eigen::Dynamic> solver(d.head(deg + 1));
            for (const auto& z : solver.roots())
              if (std::abs(z.imag()) < 1e-6 && z.real() > 0.0 && z.real() < T)
                cands.push_back(z.real());
          }
          for (double tau : cands) {
            hi = std::max(hi, polyDerivative(a, tau, r));
            lo = std::min(lo, polyDerivative(a, tau, r));
          }
        }
        const TrajectoryQuantityExtrema& e = quantity(extrema[static_cast<std::size_t>(j)], r);
        EXPECT_NEAR(e.max.value, hi, 1e-12 * std::max(1.0, std::abs(hi))) << "joint " << j << " r " << r;
        EXPECT_NEAR(e.min.value, lo, 1e-12 * std::max(1.0, std::abs(lo))) << "joint " << j << " r " << r;
      }
    }
  }
}

TEST_P(TrajectoryByViaCount, ExtremaGradientsMatchCentralDifferences) {
  const int m = GetParam();
  int compared = 0, skipped = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const TrajectoryParameters params = randomParams(3, m, seed * 5 + m);
    const QuarticQuinticTrajectory traj(params);
    const TrajectoryParameterLayout& layout = traj.layout();
    const Eigen::VectorXd p = layout.pack(params);
    const auto base = traj.jointExtrema();
    for (int i = 0; i < traj.parameterCount(); ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(p(i)));
      Eigen::VectorXd pp = p, pm = p;
      pp(i) += h;
      pm(i) -= h;
      const auto ep = QuarticQuinticTrajectory(layout.unpack(pp, params.q0)).jointExtrema();
      const auto em = QuarticQuinticTrajectory(layout.unpack(pm, params.q0)).jointExtrema();
      for (int j = 0; j < 3; ++j) {
        for (int r = 0; r < 3; ++r) {
          const auto js = static_cast<std::size_t>(j);
          const TrajectoryQuantityExtrema& b = quantity(base[js], r);
          const TrajectoryQuantityExtrema& xp = quantity(ep[js], r);
          const TrajectoryQuantityExtrema& xm = quantity(em[js], r);
          const std::pair<const TrajectoryExtremum*, std::pair<const TrajectoryExtremum*,
                                                               const TrajectoryExtremum*>>
              cases[2] = {{&b.max, {&xp.max, &xm.max}}, {&b.min, {&xp.min, &xm.min}}};
          for (const auto& [x, pm_pair] : cases) {
            const auto [plus, minus] = pm_pair;
            // The argmax must stay put under the perturbation (no switch between candidates).
            if (plus->segment != x->segment || minus->segment != x->segment ||
                std::abs(plus->time - minus->time) > 1e-3) {
              ++skipped;
              continue;
            }
            ++compared;
            const double fd = (plus->value - minus->value) / (2 * h);
            EXPECT_NEAR(x->gradient(i), fd, 1e-6 * std::max(1.0, std::abs(fd)))
                << "p" << i << " joint " << j << " r " << r << " segment " << x->segment
                << " t " << x->time;
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 0);
  EXPECT_LE(skipped * 20, compared) << "too many argmax switches to trust the comparison";
}

INSTANTIATE_TEST_SUITE_P(ViaPoints, TrajectoryByViaCount, ::testing::Values(0, 1, 2, 3));

TEST(QuarticQuinticTrajectory, RestToRestQuinticIsTheTextbookOne) {
  TrajectoryParameters p;
  p.q0 = Eigen::VectorXd::Zero(1);
  p.q_goal = Eigen::VectorXd::Ones(1);
  p.durations = Eigen::VectorXd::Ones(1);
  const QuarticQuinticTrajectory traj(p);  // via_q / via_qd left 0x0: m_p = 0
  const auto a = traj.coefficients(0, 0);
  Eigen::Matrix<double, 6, 1> expected;
  expected << 0, 0, 0, 10, -15, 6;
  EXPECT_LT((a - expected).norm(), 1e-12);
  const auto e = traj.jointExtrema()[0];
  EXPECT_NEAR(e.velocity.max.value, 1.875, 1e-14);  // 30 t²(1-t)² at t = 1/2
  EXPECT_NEAR(e.velocity.max.time, 0.5, 1e-12);
  EXPECT_NEAR(e.acceleration.max.value, 10.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(e.position.max.value, 1.0, 1e-15);
  EXPECT_NEAR(e.position.max.gradient(traj.layout().goal(0)), 1.0, 1e-12);
}

TEST(QuarticQuinticTrajectory, StationaryJointHasFlatExtrema) {
  TrajectoryParameters p = randomParams(2, 2, 21);
  p.q0(1) = p.q_goal(1) = 0.4;
  p.via_q.row(1).setConstant(0.4);
  p.via_qd.row(1).setZero();
  const QuarticQuinticTrajectory traj(p);
  for (int k = 0; k < traj.segments(); ++k)
    EXPECT_LT((traj.coefficients(k, 1) - Eigen::Matrix<double, 6, 1>(0.4, 0, 0, 0, 0, 0)).norm(), 1e-14);
  const JointExtrema e = traj.jointExtrema()[1];
  EXPECT_EQ(e.position.max.value, 0.4);
  EXPECT_EQ(e.position.min.value, 0.4);
  EXPECT_EQ(e.velocity.max.value, 0.0);
  EXPECT_EQ(e.acceleration.min.value, 0.0);
  EXPECT_TRUE(e.position.max.gradient.allFinite());
}

TEST(QuarticQuinticTrajectory, QuarticSegmentMatchesHandSolution) {
  // Rest at 0, via (1, 0) after T = 1: a3 = 4, a4 = -3.
  TrajectoryParameters p;
  p.q0 = Eigen::VectorXd::Zero(1);
  p.via_q = Eigen::MatrixXd::Ones(1, 1);
  p.via_qd = Eigen::MatrixXd::Zero(1, 1);
  p.q_goal = Eigen::VectorXd::Zero(1);
  p.durations = Eigen::VectorXd::Ones(2);
  const QuarticQuinticTrajectory traj(p);
  Eigen::Matrix<double, 6, 1> expected;
  expected << 0, 0, 0, 4, -3, 0;
  EXPECT_LT((traj.coefficients(0, 0) - expected).norm(), 1e-12);
  const Eigen::MatrixXd g = traj.coefficientGradient(0, 0);
  ASSERT_EQ(g.rows(), 6);
  ASSERT_EQ(g.cols(), traj.parameterCount());
  // a3 = (4 r1 - r2 T)/T³ with r1 = θ1: ∂a3/∂θ1 = 4, ∂a3/∂T = -12 θ1/T⁴ + 2 r2/T³ = -12.
  EXPECT_NEAR(g(3, traj.layout().viaPosition(0, 0)), 4.0, 1e-12);
  EXPECT_NEAR(g(3, traj.layout().duration(0)), -12.0, 1e-12);
  EXPECT_NEAR(g(3, traj.layout().duration(1)), 0.0, 1e-15);
}

TEST(TrajectoryParameterLayout, OrderIsViaPositionsViaVelocitiesGoalDurations) {
  const TrajectoryParameterLayout layout{3, 2};
  EXPECT_EQ(layout.size(), 2 * 3 * 2 + 3 + 3);
  EXPECT_EQ(layout.viaPosition(0, 0), 0);
  EXPECT_EQ(layout.viaPosition(0, 2), 2);
  EXPECT_EQ(layout.viaPosition(1, 0), 3);
  EXPECT_EQ(layout.viaVelocity(0, 0), 6);
  EXPECT_EQ(layout.viaVelocity(1, 2), 11);
  EXPECT_EQ(layout.goal(0), 12);
  EXPECT_EQ(layout.duration(0), 15);
  EXPECT_EQ(layout.duration(2), 17);

  const TrajectoryParameters params = randomParams(3, 2, 4);
  const Eigen::VectorXd p = layout.pack(params);
  EXPECT_EQ(p(layout.viaVelocity(1, 1)), params.via_qd(1, 1));
  const TrajectoryParameters back = layout.unpack(p, params.q0);
  EXPECT_EQ(back.via_q, params.via_q);
  EXPECT_EQ(back.via_qd, params.via_qd);
  EXPECT_EQ(back.q_goal, params.q_goal);
  EXPECT_EQ(back.durations, params.durations);
  EXPECT_THROW(layout.unpack(p.head(5), params.q0), std::invalid_argument);
}

// Expects validate() to throw a message containing every fragment.
void expectRejected(const TrajectoryParameters& p, std::initializer_list<std::string> fragments) {
  try {
    p.validate();
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
        << "message '" << e.what() << "' lacks '" << f << "'";
  }
  EXPECT_THROW(QuarticQuinticTrajectory{p}, std::invalid_argument);
}

TEST(TrajectoryParameters, BadDimensionsAndValuesAreRejectedWithExpectedVersusActual) {
  const TrajectoryParameters good = randomParams(3, 2, 8);
  EXPECT_NO_THROW(good.validate());

  TrajectoryParameters p = good;
  p.via_qd.resize(3, 1);
  expectRejected(p, {"via_qd", "expected 3x2", "got 3x1"});
  p = good;
  p.via_q.resize(2, 2);
  expectRejected(p, {"via_q", "expected 3x2", "got 2x2"});
  p = good;
  p.q_goal.resize(4);
  expectRejected(p, {"q_goal", "expected 3x1", "got 4x1"});
  p = good;
  p.durations.resize(2);
  expectRejected(p, {"durations", "expected 3x1", "got 2x1"});
  p = good;
  p.durations(1) = 0.0;
  expectRejected(p, {"durations(1)", "> 0"});
  p = good;
  p.durations(0) = std::numeric_limits<double>::infinity();
  expectRejected(p, {"durations(0)", "finite"});
  p = good;
  p.via_q(0, 0) = std::numeric_limits<double>::quiet_NaN();
  expectRejected(p, {"via_q", "finite"});
  p = good;
  p.q0.resize(0);
  expectRejected(p, {"q0", "n >= 1"});
}

TEST(QuarticQuinticTrajectory, OutputShapesAreChecked) {
  const QuarticQuinticTrajectory traj(randomParams(2, 1, 3));
  Eigen::VectorXd q(2), qd(2), qdd(2), wrong(3);
  Eigen::MatrixXd d(2, traj.parameterCount()), bad(2, traj.parameterCount() - 1);
  EXPECT_THROW(traj.evaluate(0.1, wrong, qd, qdd), std::invalid_argument);
  EXPECT_THROW(traj.evaluateWithDerivatives(0.1, q, qd, qdd, d, bad, d), std::invalid_argument);
  EXPECT_NO_THROW(traj.evaluateWithDerivatives(0.1, q, qd, qdd, d, d, d));
  EXPECT_THROW(traj.coefficients(2, 0), std::out_of_range);
  EXPECT_THROW(traj.segmentStart(3), std::out_of_range);
}

}  // namespace
}  // namespace flexplan
