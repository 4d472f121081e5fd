// The plan's trajectory of either form: delegation to the form, rebuilding from p, and the joint
// limit rows (the extrema term for quartic/quintic, the hull points for the B-spline).
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_trajectory.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

QuarticQuinticTrajectory quartic() {
  TrajectoryParameters p;
  p.q0 = Eigen::Vector2d(0.1, -0.2);
  p.via_q = Eigen::MatrixXd::Constant(2, 1, 0.4);
  p.via_qd = Eigen::MatrixXd::Constant(2, 1, 0.3);
  p.q_goal = Eigen::Vector2d(0.9, 0.5);
  p.durations = Eigen::Vector2d(0.7, 0.8);
  return QuarticQuinticTrajectory(p);
}

// Degree 5, N = 9 (3 interior points per joint), T = 1.5.
BSplineTrajectory spline(double duration = 1.5) {
  BSplineTrajectoryParameters p;
  p.q_start = Eigen::Vector2d(0.1, -0.2);
  p.interior.resize(2, 3);
  p.interior << 0.3, 0.7, 0.8, -0.1, 0.6, 0.2;
  p.q_goal = Eigen::Vector2d(0.9, 0.5);
  p.duration = duration;
  return BSplineTrajectory({5, 9}, p);
}

const JointLimitsTerm::Limits kQ{{-3, 3}, {-3, 3}}, kQd{{-4, 4}, {-5, 5}}, kQdd{{-20, 20}, {-30, 30}};

TEST(PlanarFlexibleChainTrajectory, DelegatesToItsForm) {
  const QuarticQuinticTrajectory q = quartic();
  const BSplineTrajectory s = spline();
  const PlanarFlexibleChainTrajectory a(q), b(s);
  ASSERT_NE(a.quarticQuintic(), nullptr);
  EXPECT_EQ(a.bspline(), nullptr);
  ASSERT_NE(b.bspline(), nullptr);
  EXPECT_DOUBLE_EQ(a.duration(), 1.5);
  EXPECT_DOUBLE_EQ(b.duration(), 1.5);
  EXPECT_EQ(a.start(), q.parameters().q0);
  EXPECT_EQ(b.goal(), s.parameters().q_goal);
  EXPECT_EQ(a.parameterCount(), q.parameterCount());
  EXPECT_EQ(b.parameterCount(), 2 * 3 + 2 + 1);
  EXPECT_EQ(a.describe(), "quartic/quintic plan (1 via points)");
  EXPECT_EQ(b.describe(), "B-spline plan (degree 5, 9 control points)");
  const Eigen::MatrixXd P = Eigen::MatrixXd::Random(b.parameterCount(), 3);
  Eigen::VectorXd q1(2), qd1(2), qdd1(2), q2(2), qd2(2), qdd2(2);
  Eigen::MatrixXd dq1(2, 3), dqd1(2, 3), dqdd1(2, 3), dq2(2, 3), dqd2(2, 3), dqdd2(2, 3);
  for (const double t : {0.0, 0.3, 0.77, 1.5, 2.0}) {
    b.evaluateAlong(t, P, q1, qd1, qdd1, dq1, dqd1, dqdd1);
    s.evaluateAlong(t, P, q2, qd2, qdd2, dq2, dqd2, dqdd2);
    EXPECT_EQ(q1, q2);
    EXPECT_EQ(dqdd1, dqdd2);
    a.evaluate(t, q1, qd1, qdd1);
    q.evaluate(t, q2, qd2, qdd2);
    EXPECT_EQ(qd1, qd2);
  }
}

TEST(PlanarFlexibleChainTrajectory, RebuildsFromItsParameters) {
  for (const PlanarFlexibleChainTrajectory& t :
       {PlanarFlexibleChainTrajectory(quartic()), PlanarFlexibleChainTrajectory(spline())}) {
    const Eigen::VectorXd p = t.parameters();
    const PlanarFlexibleChainTrajectory same = t.withParameters(p);
    Eigen::VectorXd q1(2), qd1(2), qdd1(2), q2(2), qd2(2), qdd2(2);
    t.evaluate(0.6, q1, qd1, qdd1);
    same.evaluate(0.6, q2, qd2, qdd2);
    EXPECT_EQ(q1, q2) << t.describe();
    EXPECT_EQ(qdd1, qdd2) << t.describe();
    EXPECT_THROW(t.withParameters(Eigen::VectorXd::Zero(p.size() + 1)), std::invalid_argument);
  }
}

TEST(PlanarFlexibleChainJointLimits, QuarticQuinticRowsAreTheExtremaTerm) {
  const PlanarFlexibleChainJointLimits limits(2, kQ, kQd, kQdd, std::nullopt);
  const JointLimitsTerm term(2, kQ, kQd, kQdd);
  EXPECT_EQ(limits.rows().names, term.rows().names);
  const QuarticQuinticTrajectory q = quartic();
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(q.parameterCount(), q.parameterCount());
  TermValue a, b;
  limits.evaluate(PlanarFlexibleChainTrajectory(q), P, a.output(limits.size(), q.parameterCount(), true));
  term.evaluate(q.jointExtrema(), P, b.output(term.size(), q.parameterCount(), true));
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.jacobian, b.jacobian);
  EXPECT_THROW(limits.evaluate(PlanarFlexibleChainTrajectory(spline()), P, a.output(limits.size(), 0, false)),
               std::invalid_argument);
}

TEST(PlanarFlexibleChainJointLimits, HullRowsAreTheMovingHullPoints) {
  const PlanarFlexibleChainJointLimits limits(2, kQ, kQd, {}, BSplineTrajectoryOptions{5, 9});
  // N = 9: q points 3..6 (6 = the goal), qd points 2..5; per joint.
  const std::vector<std::string> expected{"q1_hull3",  "q1_hull4",  "q1_hull5",  "q1_hull6",
                                          "q2_hull3",  "q2_hull4",  "q2_hull5",  "q2_hull6",
                                          "qd1_hull2", "qd1_hull3", "qd1_hull4", "qd1_hull5",
                                          "qd2_hull2", "qd2_hull3", "qd2_hull4", "qd2_hull5"};
  EXPECT_EQ(limits.rows().names, expected);
  EXPECT_DOUBLE_EQ(limits.rows().lower[12], -5.0);
  EXPECT_DOUBLE_EQ(limits.rows().upper[12], 5.0);
  const BSplineTrajectory s = spline();
  TermValue v;
  limits.evaluate(PlanarFlexibleChainTrajectory(s), Eigen::MatrixXd(), v.output(limits.size(), 0, false));
  EXPECT_EQ(v.value[3], s.parameters().q_goal[0]);
  EXPECT_EQ(v.value[9], s.hullPoints(1)(0, 3));
  EXPECT_THROW(limits.evaluate(PlanarFlexibleChainTrajectory(quartic()), Eigen::MatrixXd(), v.output(limits.size(), 0, false)),
               std::invalid_argument);
  const BSplineTrajectory other({5, 10}, BSplineTrajectoryParameters{s.parameters().q_start, Eigen::MatrixXd::Zero(2, 4),
                                                                     s.parameters().q_goal, 1.0});
  EXPECT_THROW(limits.evaluate(PlanarFlexibleChainTrajectory(other), Eigen::MatrixXd(), v.output(limits.size(), 0, false)),
               std::invalid_argument);
}

// The left-out points are constant (or copies of q_goal): the rows bound the motion with them.
TEST(PlanarFlexibleChainJointLimits, HullRowsAndTheRestValuesBoundTheSampledMotion) {
  const PlanarFlexibleChainJointLimits limits(2, kQ, kQd, kQdd, BSplineTrajectoryOptions{5, 9});
  const BSplineTrajectory s = spline();
  TermValue v;
  limits.evaluate(PlanarFlexibleChainTrajectory(s), Eigen::MatrixXd(), v.output(limits.size(), 0, false));
  Eigen::VectorXd q(2), qd(2), qdd(2);
  for (int k = 0; k <= 300; ++k) {
    s.evaluate(1.5 * k / 300, q, qd, qdd);
    const Eigen::VectorXd* values[3] = {&q, &qd, &qdd};
    for (std::size_t row = 0; row < limits.rows().names.size(); ++row) {
      const std::string& name = limits.rows().names[row];
      const int order = name.rfind("qdd", 0) == 0 ? 2 : name.rfind("qd", 0) == 0 ? 1 : 0;
      const int joint = name[order == 0 ? 1 : order + 1] - '1';
      double lo = order == 0 ? s.parameters().q_start[joint] : 0.0, hi = lo;
      for (std::size_t other = 0; other < limits.rows().names.size(); ++other) {
        if (limits.rows().names[other].substr(0, name.find('_')) != name.substr(0, name.find('_'))) continue;
        lo = std::min(lo, v.value[static_cast<Eigen::Index>(other)]);
        hi = std::max(hi, v.value[static_cast<Eigen::Index>(other)]);
      }
      EXPECT_GE((*values[order])[joint], lo - 1e-12) << name << " at sample " << k;
      EXPECT_LE((*values[order])[joint], hi + 1e-12) << name << " at sample " << k;
    }
  }
}

// Exact Jacobian, T column included (P_r = T^{-r} H_r c), against central differences in p.
TEST(PlanarFlexibleChainJointLimits, HullJacobianAgreesWithCentralDifferences) {
  const PlanarFlexibleChainJointLimits limits(2, kQ, kQd, kQdd, BSplineTrajectoryOptions{5, 9});
  const PlanarFlexibleChainTrajectory t(spline());
  const int n = t.parameterCount();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  TermValue exact, plus, minus;
  limits.evaluate(t, I, exact.output(limits.size(), n, true));
  const Eigen::VectorXd p = t.parameters();
  for (int i = 0; i < n; ++i) {
    const double h = 1e-6;
    Eigen::VectorXd pp = p, pm = p;
    pp[i] += h;
    pm[i] -= h;
    limits.evaluate(t.withParameters(pp), I, plus.output(limits.size(), 0, false));
    limits.evaluate(t.withParameters(pm), I, minus.output(limits.size(), 0, false));
    const Eigen::VectorXd fd = (plus.value - minus.value) / (2 * h);
    EXPECT_LE((fd - exact.jacobian.col(i)).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
        << "parameter " << i;
  }
  // At fixed T the rows are linear in the points: the control-point columns are T-independent
  // up to T^{-r}.
  TermValue longer;
  const PlanarFlexibleChainTrajectory slow(spline(3.0));
  limits.evaluate(slow, I, longer.output(limits.size(), n, true));
  const Eigen::Index qd_row = 8;  // qd1_hull2: order 1
  EXPECT_NEAR(longer.jacobian(qd_row, 0), 0.5 * exact.jacobian(qd_row, 0), 1e-12);
}

}  // namespace
}  // namespace flexplan
