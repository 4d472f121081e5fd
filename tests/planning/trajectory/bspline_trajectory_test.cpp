#include "planning/trajectory/bspline_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "planning/trajectory/trajectory.hpp"

namespace flexplan {
namespace {

// Random but well-conditioned data: n joints, the shape of options.
BSplineTrajectoryParameters randomParams(const BSplineTrajectoryOptions& options, int n,
                                         unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1.5, 1.5), dur(0.8, 2.5);
  BSplineTrajectoryParameters p;
  p.q_start.resize(n);
  p.q_goal.resize(n);
  p.interior.resize(n, options.interiorPoints());
  for (int j = 0; j < n; ++j) {
    p.q_start(j) = pos(rng);
    p.q_goal(j) = pos(rng);
    for (int k = 0; k < options.interiorPoints(); ++k) p.interior(j, k) = pos(rng);
  }
  p.duration = dur(rng);
  return p;
}

BSplineTrajectoryOptions shapeOf(int degree, int control_points) {
  BSplineTrajectoryOptions o;
  o.degree = degree;
  o.control_points = control_points;
  return o;
}

// Every degree, with the fewest control points and a few more.
std::vector<BSplineTrajectoryOptions> shapes() {
  std::vector<BSplineTrajectoryOptions> out;
  for (int p = BSplineTrajectory::kMinDegree; p <= BSplineTrajectory::kMaxDegree; ++p) {
    const int minimum = std::max(p + 1, 6);
    for (int extra : {0, 1, 4}) out.push_back(shapeOf(p, minimum + extra));
  }
  return out;
}

std::string name(const BSplineTrajectoryOptions& o) {
  return "degree " + std::to_string(o.degree) + ", N = " + std::to_string(o.control_points);
}

struct State {
  Eigen::VectorXd q, qd, qdd, qddd;
};

State evalAt(const BSplineTrajectory& traj, double t) {
  const int n = traj.joints();
  State s{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  traj.evaluate(t, s.q, s.qd, s.qdd, s.qddd);
  return s;
}

// Times across the motion, including every knot and points just beside them.
std::vector<double> sampleTimes(const BSplineTrajectory& traj, int per_span) {
  std::vector<double> ts;
  const double T = traj.duration();
  const int spans = traj.spanCount();
  for (int k = 0; k < spans; ++k) {
    const double a = traj.knot(traj.degree() + k);
    const double b = traj.knot(traj.degree() + k + 1);
    for (int i = 0; i < per_span; ++i) ts.push_back(a + (b - a) * (i + 0.37) / per_span);
    ts.push_back(a);
  }
  ts.push_back(T);
  return ts;
}

// The Cox–de Boor recursion as defined (no shared code with the library): N_{i,d}(u) on the
// knots, with 0/0 = 0, and the last non-empty span closed on the right.
double coxDeBoor(const std::vector<double>& u, int i, int d, double x) {
  if (d == 0) {
    const double last = u.back();
    if (u[static_cast<std::size_t>(i)] <= x && x < u[static_cast<std::size_t>(i + 1)]) return 1.0;
    // x == end: the span [u_i, u_{i+1}) with u_{i+1} == end and u_i < end holds it.
    return (x == last && u[static_cast<std::size_t>(i + 1)] == last &&
            u[static_cast<std::size_t>(i)] < last)
               ? 1.0
               : 0.0;
  }
  double v = 0.0;
  const double d1 = u[static_cast<std::size_t>(i + d)] - u[static_cast<std::size_t>(i)];
  const double d2 = u[static_cast<std::size_t>(i + d + 1)] - u[static_cast<std::size_t>(i + 1)];
  if (d1 > 0) v += (x - u[static_cast<std::size_t>(i)]) / d1 * coxDeBoor(u, i, d - 1, x);
  if (d2 > 0)
    v += (u[static_cast<std::size_t>(i + d + 1)] - x) / d2 * coxDeBoor(u, i + 1, d - 1, x);
  return v;
}

// ------------------------------------------------------------------ validation

void expectThrowContaining(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning " << parts.front();
  } catch (const std::invalid_argument& e) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message \"" << e.what() << "\" lacks \"" << part << "\"";
  }
}

TEST(BSplineTrajectory, ValidationNamesTheFieldExpectedAndActual) {
  expectThrowContaining([] { shapeOf(2, 8).validate(); },
                        {"BSplineTrajectoryOptions.degree", "3..7", "got 2"});
  expectThrowContaining([] { shapeOf(8, 12).validate(); },
                        {"BSplineTrajectoryOptions.degree", "got 8"});
  expectThrowContaining([] { shapeOf(5, 5).validate(); },
                        {"BSplineTrajectoryOptions.control_points", ">= 6", "got 5"});
  expectThrowContaining([] { shapeOf(3, 5).validate(); },
                        {"BSplineTrajectoryOptions.control_points", ">= 6", "got 5"});
  expectThrowContaining([] { shapeOf(7, 7).validate(); },
                        {"BSplineTrajectoryOptions.control_points", ">= 8", "got 7"});
  EXPECT_NO_THROW(shapeOf(3, 6).validate());
  EXPECT_NO_THROW(shapeOf(7, 8).validate());

  const BSplineTrajectoryOptions o = shapeOf(5, 8);
  const BSplineTrajectoryParameters good = randomParams(o, 3, 1);
  EXPECT_NO_THROW(good.validate(o));
  EXPECT_NO_THROW(BSplineTrajectory(o, good));
  auto with = [&](const std::function<void(BSplineTrajectoryParameters&)>& change) {
    BSplineTrajectoryParameters p = good;
    change(p);
    return [p, o] { BSplineTrajectory traj(o, p); };
  };
  expectThrowContaining(with([](auto& p) { p.duration = 0.0; }),
                        {"BSplineTrajectoryParameters.duration", "> 0", "got 0"});
  expectThrowContaining(with([](auto& p) { p.duration = -1.0; }),
                        {"BSplineTrajectoryParameters.duration", "got -1"});
  expectThrowContaining(with([](auto& p) { p.duration = std::nan(""); }),
                        {"BSplineTrajectoryParameters.duration"});
  expectThrowContaining(with([](auto& p) { p.q_goal.resize(2); }),
                        {"BSplineTrajectoryParameters.q_goal", "expected 3x1", "got 2x1"});
  expectThrowContaining(with([](auto& p) { p.interior.resize(3, 3); }),
                        {"BSplineTrajectoryParameters.interior", "expected 3x2", "got 3x3"});
  expectThrowContaining(with([](auto& p) { p.interior.resize(2, 2); }),
                        {"BSplineTrajectoryParameters.interior", "expected 3x2", "got 2x2"});
  expectThrowContaining(with([](auto& p) { p.q_start.resize(0); }),
                        {"BSplineTrajectoryParameters.q_start", "n >= 1"});
  expectThrowContaining(with([](auto& p) { p.interior(1, 1) = std::nan(""); }),
                        {"BSplineTrajectoryParameters.interior", "finite"});
  expectThrowContaining([&] { BSplineTrajectory traj(shapeOf(9, 12), good); },
                        {"BSplineTrajectoryOptions.degree"});

  // M = 0 accepts a default (0x0) interior.
  BSplineTrajectoryParameters bare = good;
  bare.interior = Eigen::MatrixXd();
  EXPECT_NO_THROW(BSplineTrajectory(shapeOf(5, 6), bare));

  // Evaluation and layout sizes.
  const BSplineTrajectory traj(o, good);
  Eigen::VectorXd q3(3), q2(2);
  expectThrowContaining([&] { traj.evaluate(0.1, q2, q3, q3); },
                        {"BSplineTrajectory::evaluate", "expected size 3", "got 2"});
  Eigen::MatrixXd ok(3, traj.parameterCount()), bad(3, traj.parameterCount() + 1);
  expectThrowContaining([&] { traj.evaluateWithDerivatives(0.1, q3, q3, q3, ok, bad, ok); },
                        {"evaluateWithDerivatives", "n x parameterCount()"});
  Eigen::MatrixXd d2(3, 2);
  expectThrowContaining(
      [&] {
        traj.evaluateAlong(0.1, Eigen::MatrixXd::Zero(traj.parameterCount() + 1, 2), q3, q3, q3, d2,
                           d2, d2);
      },
      {"evaluateAlong", "rows (parameterCount())"});
  BSplineLocalJacobian wrong;
  expectThrowContaining([&] { traj.evaluateLocal(0.1, q3, q3, q3, wrong); },
                        {"evaluateLocal", "makeLocalJacobian"});
  expectThrowContaining(
      [&] { traj.layout().unpack(Eigen::VectorXd::Zero(3), good.q_start); },
      {"BSplineParameterLayout::unpack", "expected size " + std::to_string(traj.parameterCount())});
  EXPECT_THROW(traj.support(traj.spanCount()), std::out_of_range);
  EXPECT_THROW(traj.hullPoints(4), std::out_of_range);
}

TEST(BSplineTrajectory, LayoutPacksAndUnpacks) {
  const BSplineTrajectoryOptions o = shapeOf(4, 9);
  const BSplineTrajectoryParameters p = randomParams(o, 2, 4);
  const BSplineTrajectory traj(o, p);
  const BSplineParameterLayout& L = traj.layout();
  ASSERT_EQ(L.size(), 2 * 3 + 2 + 1);
  const Eigen::VectorXd x = L.pack(p);
  EXPECT_EQ(x(L.interior(2, 1)), p.interior(1, 2));
  EXPECT_EQ(x(L.goal(1)), p.q_goal(1));
  EXPECT_EQ(x(L.duration()), p.duration);
  const BSplineTrajectoryParameters back = L.unpack(x, p.q_start);
  EXPECT_EQ(back.interior, p.interior);
  EXPECT_EQ(back.q_goal, p.q_goal);
  EXPECT_EQ(back.duration, p.duration);
  // Control points: start triple, interior, goal triple.
  const Eigen::MatrixXd& c = traj.controlPoints();
  ASSERT_EQ(c.cols(), 9);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c.col(i), p.q_start);
    EXPECT_EQ(c.col(8 - i), p.q_goal);
  }
  EXPECT_EQ(c.middleCols(3, 3), p.interior);
  // Clamped uniform knots on [0, T].
  for (int i = 0; i <= 4; ++i) EXPECT_EQ(traj.knot(i), 0.0);
  for (int i = 9; i <= 13; ++i) EXPECT_EQ(traj.knot(i), p.duration);
  for (int k = 0; k <= 5; ++k) EXPECT_NEAR(traj.knot(4 + k), k * p.duration / 5, 1e-15);
}

// ------------------------------------------------------------------ boundary conditions

TEST(BSplineTrajectory, RestToRestBoundaryConditionsHoldExactly) {
  for (const BSplineTrajectoryOptions& o : shapes()) {
    SCOPED_TRACE(name(o));
    const BSplineTrajectoryParameters p =
        randomParams(o, 3, 7u + static_cast<unsigned>(o.control_points));
    const BSplineTrajectory traj(o, p);
    const State s0 = evalAt(traj, 0.0);
    EXPECT_EQ(s0.q, p.q_start);
    EXPECT_EQ(s0.qd, Eigen::VectorXd::Zero(3));
    EXPECT_EQ(s0.qdd, Eigen::VectorXd::Zero(3));
    const State s1 = evalAt(traj, p.duration);
    EXPECT_EQ(s1.q, p.q_goal);
    EXPECT_EQ(s1.qd, Eigen::VectorXd::Zero(3));
    EXPECT_EQ(s1.qdd, Eigen::VectorXd::Zero(3));
    for (double t : {-1.0, -1e-9}) {
      const State s = evalAt(traj, t);
      EXPECT_EQ(s.q, p.q_start);
      EXPECT_EQ(s.qd.norm() + s.qdd.norm() + s.qddd.norm(), 0.0);
    }
    for (double t : {p.duration + 1e-9, p.duration + 2.0}) {
      const State s = evalAt(traj, t);
      EXPECT_EQ(s.q, p.q_goal);
      EXPECT_EQ(s.qd.norm() + s.qdd.norm() + s.qddd.norm(), 0.0);
    }
    // The hull points of velocity and acceleration are zero at both ends too.
    const Eigen::MatrixXd& V = traj.hullPoints(1);
    const Eigen::MatrixXd& A = traj.hullPoints(2);
    EXPECT_EQ(
        V.col(0).norm() + V.col(1).norm() + V.col(V.cols() - 1).norm() + V.col(V.cols() - 2).norm(),
        0.0);
    EXPECT_EQ(A.col(0).norm() + A.col(A.cols() - 1).norm(), 0.0);
  }
}

// ------------------------------------------------------------------ basis functions

TEST(BSplineTrajectory, BasisIsAPartitionOfUnityAndMatchesTheRecursion) {
  for (const BSplineTrajectoryOptions& o : shapes()) {
    SCOPED_TRACE(name(o));
    const BSplineTrajectory traj(o, randomParams(o, 1, 3));
    const int p = o.degree;
    const int N = o.control_points;
    std::vector<double> knots;
    for (int i = 0; i <= N + p; ++i) knots.push_back(traj.knot(i));
    const double T = traj.duration();
    Eigen::MatrixXd ders(4, p + 1), plus(4, p + 1), minus(4, p + 1);
    for (int i = 0; i <= 400; ++i) {
      const double t = T * i / 400.0;
      const int first = traj.basisAt(t, ders);
      ASSERT_EQ(first, traj.spanAt(t));
      EXPECT_NEAR(ders.row(0).sum(), 1.0, 1e-14) << "t = " << t;
      for (int r = 1; r <= 3; ++r)
        EXPECT_NEAR(ders.row(r).sum(), 0.0, 1e-10 * std::pow(T, -r) * std::pow(N, r)) << "r " << r;
      EXPECT_GE(ders.row(0).minCoeff(), 0.0);
      // Values against the textbook recursion, over all N functions (zeros off the support).
      for (int c = 0; c < N; ++c) {
        const double want = coxDeBoor(knots, c, p, t);
        const double got = (c >= first && c <= first + p) ? ders(0, c - first) : 0.0;
        EXPECT_NEAR(got, want, 1e-14) << "N_" << c << " at t = " << t;
      }
      // Time derivatives against central differences of the lower order, inside a span.
      const double h = 1e-6 * T;
      if (traj.spanAt(t - h) != first || traj.spanAt(t + h) != first || t - h < 0 || t + h > T)
        continue;
      traj.basisAt(t + h, plus);
      traj.basisAt(t - h, minus);
      for (int r = 1; r <= 3; ++r) {
        const Eigen::RowVectorXd fd = (plus.row(r - 1) - minus.row(r - 1)) / (2 * h);
        EXPECT_LT((fd - ders.row(r)).norm(), 1e-6 * (1.0 + ders.row(r).norm())) << "r " << r;
      }
    }
  }
}

TEST(BSplineTrajectory, ConstantControlPointsGiveAConstantMotion) {
  // Partition of unity through the motion itself: every point equal gives q ≡ c, q̇ ≡ q̈ ≡ 0.
  const BSplineTrajectoryOptions o = shapeOf(6, 11);
  BSplineTrajectoryParameters p = randomParams(o, 2, 5);
  p.q_goal = p.q_start;
  p.interior = p.q_start.replicate(1, o.interiorPoints());
  const BSplineTrajectory traj(o, p);
  for (double t : sampleTimes(traj, 20)) {
    const State s = evalAt(traj, t);
    EXPECT_LT((s.q - p.q_start).norm(), 1e-14);
    EXPECT_LT(s.qd.norm() + s.qdd.norm() + s.qddd.norm(), 1e-10);
  }
}

// ------------------------------------------------------------------ time derivatives

TEST(BSplineTrajectory, TimeDerivativesMatchCentralDifferences) {
  for (const BSplineTrajectoryOptions& o : shapes()) {
    SCOPED_TRACE(name(o));
    const BSplineTrajectory traj(o, randomParams(o, 3, 11));
    const double T = traj.duration();
    const double h = 1e-5 * T;
    for (double t : sampleTimes(traj, 15)) {
      if (t - h < 0.0 || t + h > T) continue;
      const State s = evalAt(traj, t), sp = evalAt(traj, t + h), sm = evalAt(traj, t - h);
      const double scale = 1.0 + s.qd.norm() + s.qdd.norm() + s.qddd.norm();
      // Across a knot the jerk may jump (degree 3): the central difference of q̇ then differs
      // from q̈ by up to h |Δ jerk|, and the jerk itself is compared inside a span only.
      const bool inside = traj.spanAt(t - h) == traj.spanAt(t + h);
      const double jump = inside ? 0.0 : h * (sp.qddd - sm.qddd).norm();
      EXPECT_LT(((sp.q - sm.q) / (2 * h) - s.qd).norm(), 1e-7 * scale) << "t = " << t;
      EXPECT_LT(((sp.qd - sm.qd) / (2 * h) - s.qdd).norm(), 1e-7 * scale + jump) << "t = " << t;
      if (inside) {
        EXPECT_LT(((sp.qdd - sm.qdd) / (2 * h) - s.qddd).norm(), 1e-6 * scale) << "t = " << t;
      }
    }
  }
}

// ------------------------------------------------------------------ parameter derivatives

struct Dense {
  Eigen::MatrixXd dq, dqd, dqdd;
};

Dense denseAt(const BSplineTrajectory& traj, double t) {
  const int n = traj.joints();
  const int np = traj.parameterCount();
  Dense d{Eigen::MatrixXd(n, np), Eigen::MatrixXd(n, np), Eigen::MatrixXd(n, np)};
  Eigen::VectorXd q(n), qd(n), qdd(n);
  traj.evaluateWithDerivatives(t, q, qd, qdd, d.dq, d.dqd, d.dqdd);
  return d;
}

TEST(BSplineTrajectory, ParameterDerivativesMatchCentralDifferences) {
  for (const BSplineTrajectoryOptions& o : shapes()) {
    SCOPED_TRACE(name(o));
    const int n = 2;
    const BSplineTrajectoryParameters p = randomParams(o, n, 13);
    const BSplineTrajectory traj(o, p);
    const BSplineParameterLayout& L = traj.layout();
    const Eigen::VectorXd x = L.pack(p);
    const int np = traj.parameterCount();
    const double h = 1e-6;
    std::vector<double> ts = sampleTimes(traj, 6);
    ts.push_back(p.duration + 0.5);  // at rest at the goal
    ts.push_back(-0.5);
    for (double t : ts) {
      const Dense d = denseAt(traj, t);
      for (int i = 0; i < np; ++i) {
        Eigen::VectorXd xp = x, xm = x;
        xp(i) += h;
        xm(i) -= h;
        const BSplineTrajectory tp(o, L.unpack(xp, p.q_start)), tm(o, L.unpack(xm, p.q_start));
        const State a = evalAt(tp, t), b = evalAt(tm, t);
        Eigen::VectorXd fq = (a.q - b.q) / (2 * h), fqd = (a.qd - b.qd) / (2 * h),
                        fqdd = (a.qdd - b.qdd) / (2 * h);
        double tol = 1e-7;
        // Changing T moves the knots past a t at a knot (and t = T past the end, where the motion
        // comes to rest): q̈ (degree 3: q̇ too) is only one-sidedly differentiable in T there, the
        // derivative being the one of span spanAt(t). Compare with the one-sided difference.
        const bool straddles = tp.spanAt(t) != tm.spanAt(t) || std::abs(t - p.duration) <= h;
        if (i == L.duration() && straddles) {
          // Second-order one-sided difference from the side whose span is spanAt(t) (T moves
          // the knots monotonically, so both steps stay on that side).
          const bool plus = tp.spanAt(t) == traj.spanAt(t) && t <= p.duration;
          const double dir = plus ? h : -h;
          Eigen::VectorXd x2 = x;
          x2(i) += 2 * dir;
          const State c = evalAt(traj, t), one = plus ? a : b,
                      two = evalAt(BSplineTrajectory(o, L.unpack(x2, p.q_start)), t);
          fq = (4 * one.q - 3 * c.q - two.q) / (2 * dir);
          fqd = (4 * one.qd - 3 * c.qd - two.qd) / (2 * dir);
          fqdd = (4 * one.qdd - 3 * c.qdd - two.qdd) / (2 * dir);
          tol = 1e-6;
        }
        EXPECT_LT((fq - d.dq.col(i)).norm(), tol * (1.0 + fq.norm())) << "t " << t << " x_" << i;
        EXPECT_LT((fqd - d.dqd.col(i)).norm(), tol * (1.0 + fqd.norm())) << "t " << t << " x_" << i;
        EXPECT_LT((fqdd - d.dqdd.col(i)).norm(), 10 * tol * (1.0 + fqdd.norm()))
            << "t " << t << " x_" << i;
      }
    }
  }
}

TEST(BSplineTrajectory, LocalAlongAndDenseDerivativesAgree) {
  const BSplineTrajectoryOptions o = shapeOf(5, 11);
  const int n = 3;
  const BSplineTrajectoryParameters p = randomParams(o, n, 17);
  const BSplineTrajectory traj(o, p);
  const int np = traj.parameterCount();
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  Eigen::MatrixXd P(np, 4);
  for (Eigen::Index i = 0; i < P.size(); ++i) P.data()[i] = g(rng);
  BSplineLocalJacobian local = traj.makeLocalJacobian();
  Eigen::VectorXd q(n), qd(n), qdd(n), q2(n), qd2(n), qdd2(n);
  Eigen::MatrixXd aq(n, 4), aqd(n, 4), aqdd(n, 4);
  std::vector<double> ts = sampleTimes(traj, 5);
  ts.push_back(p.duration + 1.0);
  ts.push_back(-1.0);
  for (double t : ts) {
    const Dense d = denseAt(traj, t);
    traj.evaluateLocal(t, q, qd, qdd, local);
    traj.evaluate(t, q2, qd2, qdd2);
    EXPECT_EQ(q, q2);
    EXPECT_EQ(qdd, qdd2);
    Dense from_local{Eigen::MatrixXd::Zero(n, np), Eigen::MatrixXd::Zero(n, np),
                     Eigen::MatrixXd::Zero(n, np)};
    for (int j = 0; j < n; ++j) {
      const std::vector<int> cols = traj.supportColumns(local.support.span, j);
      ASSERT_EQ(static_cast<int>(cols.size()), local.support.size());
      for (int e = 0; e < local.support.size(); ++e) {
        EXPECT_EQ(local.column(j, e), cols[static_cast<std::size_t>(e)]);
        from_local.dq(j, cols[static_cast<std::size_t>(e)]) = local.dq(j, e);
        from_local.dqd(j, cols[static_cast<std::size_t>(e)]) = local.dqd(j, e);
        from_local.dqdd(j, cols[static_cast<std::size_t>(e)]) = local.dqdd(j, e);
      }
    }
    EXPECT_EQ(from_local.dq, d.dq) << "t " << t;
    EXPECT_EQ(from_local.dqd, d.dqd) << "t " << t;
    EXPECT_EQ(from_local.dqdd, d.dqdd) << "t " << t;
    traj.evaluateAlong(t, P, q, qd, qdd, aq, aqd, aqdd);
    EXPECT_LT((aq - d.dq * P).norm(), 1e-13);
    EXPECT_LT((aqd - d.dqd * P).norm(), 1e-12);
    EXPECT_LT((aqdd - d.dqdd * P).norm(), 1e-11);
  }
}

TEST(BSplineTrajectory, DerivativesOutsideTheDeclaredSupportAreExactlyZero) {
  for (const BSplineTrajectoryOptions& o : shapes()) {
    SCOPED_TRACE(name(o));
    const int n = 2;
    const BSplineTrajectoryParameters p = randomParams(o, n, 19);
    const BSplineTrajectory traj(o, p);
    const BSplineParameterLayout& L = traj.layout();
    const Eigen::VectorXd x = L.pack(p);
    const int p_deg = o.degree;
    for (int k = 0; k < traj.spanCount(); ++k) {
      const BSplineSpanSupport s = traj.support(k);
      EXPECT_EQ(s.first_point, k);
      EXPECT_LE(s.size(), p_deg + 3);
      // The acting points c_k .. c_{k+p} and the declared ones agree.
      for (int m = 0; m < L.interior_points; ++m) {
        const bool acts = 3 + m >= k && 3 + m <= k + p_deg;
        const bool declared = m >= s.first_interior && m < s.first_interior + s.interior_count;
        EXPECT_EQ(acts, declared) << "span " << k << " interior " << m;
      }
      EXPECT_EQ(s.goal, k + p_deg >= o.control_points - 3);
      for (double frac : {0.0, 0.3, 0.77}) {
        const double t =
            traj.knot(p_deg + k) + frac * (traj.knot(p_deg + k + 1) - traj.knot(p_deg + k));
        ASSERT_EQ(traj.spanAt(t), k);
        const Dense d = denseAt(traj, t);
        for (int j = 0; j < n; ++j) {
          const std::vector<int> cols = traj.supportColumns(k, j);
          for (int c = 0; c < traj.parameterCount(); ++c) {
            if (std::find(cols.begin(), cols.end(), c) != cols.end()) continue;
            EXPECT_EQ(d.dq(j, c), 0.0) << "span " << k << " joint " << j << " x_" << c;
            EXPECT_EQ(d.dqd(j, c), 0.0);
            EXPECT_EQ(d.dqdd(j, c), 0.0);
            // And the motion itself does not move when such a parameter does.
            Eigen::VectorXd xp = x;
            xp(c) += 0.25;
            const State a = evalAt(BSplineTrajectory(o, L.unpack(xp, p.q_start)), t);
            const State b = evalAt(traj, t);
            EXPECT_EQ(a.q(j), b.q(j));
            EXPECT_EQ(a.qd(j), b.qd(j));
            EXPECT_EQ(a.qdd(j), b.qdd(j));
          }
        }
      }
    }
  }
}

// ------------------------------------------------------------------ hull bounds

TEST(BSplineTrajectory, HullBoundsContainTheMotionOnADenseGrid) {
  for (const BSplineTrajectoryOptions& o : shapes()) {
    SCOPED_TRACE(name(o));
    const int n = 3;
    const BSplineTrajectory traj(o, randomParams(o, n, 23));
    const int p = o.degree;
    Eigen::VectorXd lo(n), hi(n);
    double global_max_velocity = 0.0;
    for (int k = 0; k < traj.spanCount(); ++k) {
      const double a = traj.knot(p + k), b = traj.knot(p + k + 1);
      for (int r = 0; r <= 3; ++r) {
        traj.hullBounds(r, k, lo, hi);
        const double slack = 1e-12 * (1.0 + hi.cwiseAbs().maxCoeff() + lo.cwiseAbs().maxCoeff());
        for (int i = 0; i <= 200; ++i) {
          // Up to just before the next knot (the jerk there belongs to the next span).
          const double t = a + (b - a) * i / 200.0 * (i == 200 ? 1.0 - 1e-12 : 1.0);
          const State s = evalAt(traj, t);
          const Eigen::VectorXd& v = r == 0 ? s.q : r == 1 ? s.qd : r == 2 ? s.qdd : s.qddd;
          for (int j = 0; j < n; ++j) {
            EXPECT_GE(v(j), lo(j) - slack) << "span " << k << " order " << r << " t " << t;
            EXPECT_LE(v(j), hi(j) + slack) << "span " << k << " order " << r << " t " << t;
          }
          if (r == 1)
            global_max_velocity = std::max(global_max_velocity, s.qd.cwiseAbs().maxCoeff());
        }
      }
    }
    // Conservative: the hull's velocity bound is at least the largest sampled velocity.
    EXPECT_GE(traj.hullPoints(1).cwiseAbs().maxCoeff(), global_max_velocity);
  }
}

TEST(BSplineTrajectory, HullPointsAreLinearInTheParametersWithTheStatedJacobian) {
  const BSplineTrajectoryOptions o = shapeOf(5, 10);
  const int n = 2;
  const BSplineTrajectoryParameters p = randomParams(o, n, 29);
  const BSplineTrajectory traj(o, p);
  const BSplineParameterLayout& L = traj.layout();
  const Eigen::VectorXd x = L.pack(p);
  const int N = o.control_points;
  for (int r = 0; r <= 3; ++r) {
    SCOPED_TRACE("order " + std::to_string(r));
    const Eigen::MatrixXd& P = traj.hullPoints(r);
    const Eigen::MatrixXd& H = traj.hullMatrix(r);
    ASSERT_EQ(P.rows(), n);
    ASSERT_EQ(P.cols(), N - r);
    ASSERT_EQ(H.rows(), N - r);
    ASSERT_EQ(H.cols(), N);
    // T^r P_r = H_r c, row by row.
    const Eigen::MatrixXd HcT = H * traj.controlPoints().transpose();
    EXPECT_LT((std::pow(p.duration, r) * P.transpose() - HcT).norm(), 1e-12 * (1.0 + HcT.norm()));
    // The Jacobian against central differences; the spatial columns are T^-r H entries.
    const Eigen::MatrixXd J = traj.hullJacobian(r);
    ASSERT_EQ(J.rows(), n * (N - r));
    ASSERT_EQ(J.cols(), traj.parameterCount());
    const double h = 1e-6;
    for (int i = 0; i < traj.parameterCount(); ++i) {
      Eigen::VectorXd xp = x, xm = x;
      xp(i) += h;
      xm(i) -= h;
      const Eigen::MatrixXd Pp = BSplineTrajectory(o, L.unpack(xp, p.q_start)).hullPoints(r);
      const Eigen::MatrixXd Pm = BSplineTrajectory(o, L.unpack(xm, p.q_start)).hullPoints(r);
      const Eigen::MatrixXd fd = (Pp - Pm) / (2 * h);
      for (int c = 0; c < N - r; ++c)
        for (int j = 0; j < n; ++j)
          EXPECT_NEAR(J(c * n + j, i), fd(j, c), 1e-7 * (1.0 + std::abs(fd(j, c)))) << "x_" << i;
    }
    for (int m = 0; m < L.interior_points; ++m)
      EXPECT_NEAR(J(0 * n + 1, L.interior(m, 1)), std::pow(p.duration, -r) * H(0, 3 + m), 1e-15);
  }
}

// ------------------------------------------------------------------ the quintic special case

TEST(BSplineTrajectory, DegreeFiveWithOnlyTheFixedPointsIsTheQuinticRestToRest) {
  const BSplineTrajectoryOptions o = shapeOf(5, 6);
  const int n = 3;
  BSplineTrajectoryParameters p = randomParams(o, n, 31);
  p.interior = Eigen::MatrixXd();
  const BSplineTrajectory spline(o, p);
  ASSERT_EQ(spline.spanCount(), 1);

  TrajectoryParameters qp;
  qp.q0 = p.q_start;
  qp.q_goal = p.q_goal;
  qp.durations = Eigen::VectorXd::Constant(1, p.duration);
  const QuarticQuinticTrajectory quintic(qp);
  // Both layouts are [q_goal, T]: the dense derivatives compare column by column.
  ASSERT_EQ(quintic.parameterCount(), spline.parameterCount());
  for (int j = 0; j < n; ++j) ASSERT_EQ(quintic.layout().goal(j), spline.layout().goal(j));
  ASSERT_EQ(quintic.layout().duration(0), spline.layout().duration());

  const int np = spline.parameterCount();
  Eigen::VectorXd q(n), qd(n), qdd(n);
  Eigen::MatrixXd dq(n, np), dqd(n, np), dqdd(n, np);
  for (int i = -5; i <= 405; ++i) {
    const double t = p.duration * i / 400.0;
    const State s = evalAt(spline, t);
    const Dense d = denseAt(spline, t);
    quintic.evaluateWithDerivatives(t, q, qd, qdd, dq, dqd, dqdd);
    EXPECT_LT((s.q - q).lpNorm<Eigen::Infinity>(), 1e-12) << "t " << t;
    EXPECT_LT((s.qd - qd).lpNorm<Eigen::Infinity>(), 1e-12) << "t " << t;
    EXPECT_LT((s.qdd - qdd).lpNorm<Eigen::Infinity>(), 1e-12) << "t " << t;
    EXPECT_LT((d.dq - dq).lpNorm<Eigen::Infinity>(), 1e-12) << "t " << t;
    EXPECT_LT((d.dqd - dqd).lpNorm<Eigen::Infinity>(), 1e-12) << "t " << t;
    EXPECT_LT((d.dqdd - dqdd).lpNorm<Eigen::Infinity>(), 1e-12) << "t " << t;
    // The closed form q0 + (qf - q0)(10 s³ - 15 s⁴ + 6 s⁵).
    const double sn = std::clamp(t / p.duration, 0.0, 1.0);
    const Eigen::VectorXd closed = p.q_start + (p.q_goal - p.q_start) * restToRestShape(sn);
    EXPECT_LT((s.q - closed).lpNorm<Eigen::Infinity>(), 1e-12) << "t " << t;
    EXPECT_LT((s.qd - (p.q_goal - p.q_start) * restToRestShapeRate(sn) / p.duration)
                  .lpNorm<Eigen::Infinity>(),
              1e-12);
  }
}

}  // namespace
}  // namespace flexplan
