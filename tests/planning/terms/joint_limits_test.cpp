#include "planning/terms/joint_limits.hpp"

#include <bit>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace flexplan {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Limits = JointLimitsTerm::Limits;

void expectBitwiseEqual(const MatrixXd& a, const MatrixXd& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.data()[i]), std::bit_cast<std::uint64_t>(b.data()[i]))
        << "entry " << i << ": " << a.data()[i] << " vs " << b.data()[i];
  }
}

TrajectoryParameters randomTrajectory(int n, int vias, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.5, 1.5), dur(0.5, 2.0);
  TrajectoryParameters p;
  p.q0 = VectorXd::NullaryExpr(n, [&] { return u(rng); });
  p.via_q = MatrixXd::NullaryExpr(n, vias, [&] { return u(rng); });
  p.via_qd = MatrixXd::NullaryExpr(n, vias, [&] { return u(rng); });
  p.q_goal = VectorXd::NullaryExpr(n, [&] { return u(rng); });
  p.durations = VectorXd::NullaryExpr(vias + 1, [&] { return dur(rng); });
  return p;
}

TEST(JointLimitsTerm, RowsFollowTheProblemsOrderAndNames) {
  const JointLimitsTerm t(2, {{-1, 1}, {-2, 2}}, {}, {{-5, 6}, {-7, 8}});
  EXPECT_EQ(t.rows().names,
            (std::vector<std::string>{"q_max1", "q_min1", "q_max2", "q_min2", "qdd_max1",
                                      "qdd_min1", "qdd_max2", "qdd_min2"}));
  EXPECT_EQ(t.rows().upper[0], 1.0);
  EXPECT_EQ(t.rows().lower[0], -kInfinity);
  EXPECT_EQ(t.rows().lower[1], -1.0);
  EXPECT_EQ(t.rows().upper[1], kInfinity);
  EXPECT_EQ(t.rows().upper[6], 8.0);
  EXPECT_EQ(JointLimitsTerm(3, {}, {}, {}).size(), 0);
}

TEST(JointLimitsTerm, RejectsLimitsOfTheWrongSizeOrOrder) {
  try {
    JointLimitsTerm(3, {}, {{-1, 1}, {-1, 1}}, {});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "joint_limits: qd has 2 entries, expected 3");
  }
  EXPECT_THROW(JointLimitsTerm(1, {{1.0, -1.0}}, {}, {}), std::invalid_argument);
  EXPECT_THROW(JointLimitsTerm(0, {}, {}, {}), std::invalid_argument);
  const JointLimitsTerm t(2, {{-1, 1}, {-1, 1}}, {}, {});
  const std::vector<JointExtrema> one(1);
  TermValue v;
  EXPECT_THROW(t.evaluate(one, v.output(4, 0, false)), std::invalid_argument);
  const std::vector<JointExtrema> extrema =
      QuarticQuinticTrajectory(randomTrajectory(2, 1, 3)).jointExtrema();
  EXPECT_THROW(t.evaluate(extrema, MatrixXd::Zero(8, 3), v.output(4, 4, true)),
               std::invalid_argument);
  EXPECT_THROW(t.evaluate(extrema, MatrixXd::Zero(7, 4), v.output(4, 4, true)),
               std::invalid_argument);
}

// PlanarFlexibleChainProblem::evaluateConstraints' joint-limit rows, transcribed: row values, and their
// gradients over the sensitivity columns (qᵀ P, P = ∂p/∂σ) scattered into the variables.
void armJointRows(const std::vector<JointExtrema>& extrema,
                  const std::vector<const Limits*>& limits, const MatrixXd& P,
                  const std::vector<int>& sensitivity_variables, int n, VectorXd& g_out,
                  MatrixXd& J_out) {
  int g = 0;
  const auto put = [&](double v, const Eigen::RowVectorXd& by_column) {
    g_out[g] = v;
    for (Eigen::Index c = 0; c < by_column.size(); ++c)
      J_out(g, sensitivity_variables[static_cast<std::size_t>(c)]) += by_column[c];
    ++g;
  };
  const TrajectoryQuantityExtrema JointExtrema::*members[] = {
      &JointExtrema::position, &JointExtrema::velocity, &JointExtrema::acceleration};
  for (int i = 0; i < 3; ++i) {
    if (limits[static_cast<std::size_t>(i)]->empty()) continue;
    for (int j = 0; j < n; ++j) {
      const TrajectoryQuantityExtrema& q = extrema[static_cast<std::size_t>(j)].*members[i];
      put(q.max.value, Eigen::RowVectorXd(q.max.gradient.transpose() * P));
      put(q.min.value, Eigen::RowVectorXd(q.min.gradient.transpose() * P));
    }
  }
}

TEST(JointLimitsTerm, ReproducesTheArmProblemBitForBit) {
  for (const int vias : {0, 1, 2}) {
    const int n = 3;
    const TrajectoryParameters params = randomTrajectory(n, vias, 10 + static_cast<unsigned>(vias));
    const QuarticQuinticTrajectory trajectory(params);
    const std::vector<JointExtrema> extrema = trajectory.jointExtrema();
    const Limits q{{-3, 3}, {-3, 3}, {-3, 3}}, none, qdd{{-9, 9}, {-9, 9}, {-9, 9}};
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int Ns = 2 * n * vias + 1 + 2;  // some sensitivity columns, a few more variables
    const MatrixXd P =
        MatrixXd::NullaryExpr(trajectory.parameterCount(), Ns, [&] { return u(rng); });
    std::vector<int> sensitivity_variables;
    for (int c = 0; c < Ns; ++c)
      sensitivity_variables.push_back(c + (c >= 1 ? 1 : 0));  // variable 1 is not one
    const int nx = Ns + 1;
    const JointLimitsTerm term(n, q, none, qdd);

    VectorXd g_ref = VectorXd::Zero(term.size() + 2);
    MatrixXd J_ref = MatrixXd::Zero(term.size() + 2, nx);
    armJointRows(extrema, {&q, &none, &qdd}, P, sensitivity_variables, n, g_ref, J_ref);

    VectorXd g = VectorXd::Zero(term.size() + 2);
    MatrixXd J = MatrixXd::Zero(term.size() + 2, nx);
    MatrixXd by_column(term.size(), Ns);
    term.evaluate(extrema, P, TermOutput(g.head(term.size()), by_column));
    scatterColumns(by_column, sensitivity_variables, J.topRows(term.size()));
    expectBitwiseEqual(g, g_ref);
    expectBitwiseEqual(J, J_ref);
  }
}

TEST(JointLimitsTerm, ValuesEqualTheDifferentialDriveProblemsRows) {
  // DifferentialDriveProblem::evaluate writes e.max.value, e.min.value per wheel and limited quantity.
  const std::vector<JointExtrema> extrema =
      QuarticQuinticTrajectory(randomTrajectory(2, 2, 77)).jointExtrema();
  const JointLimitsTerm term(2, {}, {{-4, 4}, {-4, 4}}, {{-20, 20}, {-20, 20}});
  TermValue v;
  term.evaluate(extrema, v.output(term.size(), 0, false));
  std::vector<double> expected;
  for (const auto member : {&JointExtrema::velocity, &JointExtrema::acceleration}) {
    for (int j = 0; j < 2; ++j) {
      expected.push_back((extrema[static_cast<std::size_t>(j)].*member).max.value);
      expected.push_back((extrema[static_cast<std::size_t>(j)].*member).min.value);
    }
  }
  ASSERT_EQ(v.value.size(), 8);
  for (int r = 0; r < 8; ++r) EXPECT_EQ(v.value[r], expected[static_cast<std::size_t>(r)]);
}

}  // namespace
}  // namespace flexplan
