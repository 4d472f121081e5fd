#include "planning/terms/peak.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace flexplan {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

void expectBitwiseEqual(const MatrixXd& a, const MatrixXd& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.data()[i]), std::bit_cast<std::uint64_t>(b.data()[i]))
        << "entry " << i << ": " << a.data()[i] << " vs " << b.data()[i];
  }
}

// A recorded arm response with sensitivities, shaped as PlanarFlexibleChainResponse / PlanarFlexibleChainSensitivities: n joints,
// K samples, Ns sensitivity columns among nx variables (variable 2 is not one: the elbow branch;
// the last variable is the epigraph bound s, not one either).
struct PlanarFlexibleChainData {
  int n = 3, K = 41, Ns = 7, nx = 9;
  std::vector<double> times;
  MatrixXd tau;
  std::vector<MatrixXd> dtau;
  Eigen::Matrix2Xd tip;
  std::vector<Eigen::Matrix2Xd> dtip;
  VectorXd tip_norm;
  std::vector<int> sensitivity_variables{0, 1, 3, 4, 5, 6, 7};
  int bound_index = 8;

  explicit PlanarFlexibleChainData(unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> N(0.0, 1.0);
    for (int k = 0; k < K; ++k) times.push_back(0.01 * k);
    tau = MatrixXd::NullaryExpr(n, K, [&] { return 5.0 * N(rng); });
    tip = Eigen::Matrix2Xd::NullaryExpr(2, K, [&] { return 1e-3 * N(rng); });
    tip_norm.resize(K);
    for (int k = 0; k < K; ++k) {
      dtau.push_back(MatrixXd::NullaryExpr(n, Ns, [&] { return N(rng); }));
      dtip.push_back(Eigen::Matrix2Xd::NullaryExpr(2, Ns, [&] { return 1e-2 * N(rng); }));
      tip_norm[k] = tip.col(k).norm();
    }
  }
  // scatter() of the arm problem.
  void scatter(const Eigen::RowVectorXd& by_column, MatrixXd& J, int row) const {
    for (Eigen::Index c = 0; c < by_column.size(); ++c)
      J(row, sensitivity_variables[static_cast<std::size_t>(c)]) += by_column[c];
  }
};

std::vector<Eigen::Index> armGrid(Eigen::Index count) { return constraintGrid(count, 0.05, 0.01); }

TEST(PeakAbsTerm, ReproducesTheArmProblemsDirectTorqueRowsBitForBit) {
  const PlanarFlexibleChainData r(1);
  const std::vector<Eigen::Index> grid = armGrid(r.K);
  // PlanarFlexibleChainProblem::evaluateConstraints, direct form.
  VectorXd g_ref(r.n);
  MatrixXd J_ref = MatrixXd::Zero(r.n, r.nx);
  for (int j = 0; j < r.n; ++j) {
    Eigen::Index peak = grid.front();
    for (Eigen::Index k : grid) {
      if (std::abs(r.tau(j, k)) > std::abs(r.tau(j, peak))) peak = k;
    }
    const double sign = r.tau(j, peak) >= 0.0 ? 1.0 : -1.0;
    g_ref[j] = std::abs(r.tau(j, peak));
    r.scatter(Eigen::RowVectorXd(sign * r.dtau[static_cast<std::size_t>(peak)].row(j)), J_ref, j);
  }
  const PeakAbsTerm term("tau_peak", {50, 60, 70});
  EXPECT_EQ(term.rows().names, (std::vector<std::string>{"tau_peak1", "tau_peak2", "tau_peak3"}));
  EXPECT_EQ(term.rows().upper[1], 60.0);
  VectorXd g(r.n);
  MatrixXd by_column(r.n, r.Ns), J = MatrixXd::Zero(r.n, r.nx);
  term.evaluate(SampledSignal(r.times, viewOf(r.tau), r.dtau), grid, TermOutput(g, by_column));
  scatterColumns(by_column, r.sensitivity_variables, J);
  expectBitwiseEqual(g, g_ref);
  expectBitwiseEqual(J, J_ref);

  // DifferentialDriveProblem::values: tau_peak = max over the grid of |τ| (from 0), the peak_torque
  // objective its largest entry.
  VectorXd tau_peak = VectorXd::Zero(r.n);
  for (const Eigen::Index k : grid) tau_peak = tau_peak.cwiseMax(r.tau.col(k).cwiseAbs());
  expectBitwiseEqual(g, tau_peak);
  EXPECT_EQ(g.maxCoeff(), tau_peak.maxCoeff());
}

TEST(PeakAbsTerm, EmptyGridGivesZeroAndFirstArgmaxWinsTies) {
  const std::vector<double> times{0.0, 1.0, 2.0};
  MatrixXd v(1, 3);
  v << -2.0, 2.0, 1.0;
  const std::vector<MatrixXd> J{MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, 2.0),
                                MatrixXd::Constant(1, 1, 3.0)};
  const PeakAbsTerm term("p", {kInfinity});
  TermValue out;
  const std::vector<Eigen::Index> all{0, 1, 2}, none;
  term.evaluate(SampledSignal(times, viewOf(v), J), all, out.output(1, 1, true));
  EXPECT_EQ(out.value[0], 2.0);
  EXPECT_EQ(out.jacobian(0, 0), -1.0);  // sample 0 (first argmax), sign -1
  term.evaluate(SampledSignal(times, viewOf(v), J), none, out.output(1, 1, true));
  EXPECT_EQ(out.value[0], 0.0);
  EXPECT_EQ(out.jacobian(0, 0), 0.0);
  const std::vector<Eigen::Index> outside{3};
  EXPECT_THROW(term.evaluate(SampledSignal(times, viewOf(v), J), outside, out.output(1, 1, true)),
               std::invalid_argument);
}

TEST(SampleBoundsTerm, ReproducesTheArmProblemsEpigraphTorqueRowsBitForBit) {
  const PlanarFlexibleChainData r(2);
  const std::vector<Eigen::Index> grid = armGrid(r.K);
  const SampleBoundsTerm term("tau", {50, 60, 70}, grid, r.times);
  ASSERT_EQ(term.size(), static_cast<int>(grid.size()) * r.n);
  EXPECT_EQ(term.rows().names[0], "tau1@0");
  EXPECT_EQ(term.rows().names[4], "tau2@0.05");
  EXPECT_EQ(term.rows().names.back(), "tau3@0.4");
  EXPECT_EQ(term.rows().lower[5], -70.0);
  EXPECT_EQ(term.rows().upper[5], 70.0);
  // PlanarFlexibleChainProblem::evaluateConstraints, epigraph form: τ_j(t_k), k-major.
  VectorXd g_ref(term.size());
  MatrixXd J_ref = MatrixXd::Zero(term.size(), r.nx);
  int row = 0;
  for (const Eigen::Index k : grid) {
    for (int j = 0; j < r.n; ++j, ++row) {
      g_ref[row] = r.tau(j, k);
      r.scatter(Eigen::RowVectorXd(1.0 * r.dtau[static_cast<std::size_t>(k)].row(j)), J_ref, row);
    }
  }
  VectorXd g(term.size());
  MatrixXd by_column(term.size(), r.Ns), J = MatrixXd::Zero(term.size(), r.nx);
  term.evaluate(SampledSignal(r.times, viewOf(r.tau), r.dtau), TermOutput(g, by_column));
  scatterColumns(by_column, r.sensitivity_variables, J);
  expectBitwiseEqual(g, g_ref);
  expectBitwiseEqual(J, J_ref);
}

TEST(NormEpigraphTerm, ReproducesTheArmProblemsTipBoundRowsBitForBit) {
  const PlanarFlexibleChainData r(3);
  const std::vector<Eigen::Index> window = samplesInWindow(r.times, 0.05, 0.3);
  const double scale = 1.0 / (2.0 * 3.7e-3), bound = 2.9e-3;
  // PlanarFlexibleChainProblem::evaluateConstraints, epigraph tip rows.
  VectorXd g_ref(static_cast<Eigen::Index>(window.size()));
  MatrixXd J_ref = MatrixXd::Zero(g_ref.size(), r.nx);
  int row = 0;
  for (const Eigen::Index k : window) {
    const Eigen::Vector2d d = r.tip.col(k);
    g_ref[row] = scale * (d.squaredNorm() - bound * bound);
    r.scatter(Eigen::RowVectorXd(2.0 * scale * d.transpose() * r.dtip[static_cast<std::size_t>(k)]),
              J_ref, row);
    J_ref(row, r.bound_index) = -2.0 * scale * bound;
    ++row;
  }
  // The term over [sensitivity columns | s], scattered with s's variable appended.
  const NormEpigraphTerm term("tip_bound", window, r.times, scale, r.Ns);
  EXPECT_EQ(term.rows().names.front(), "tip_bound@0.05");
  EXPECT_EQ(term.rows().upper[0], 0.0);
  VectorXd g(term.size());
  MatrixXd by_column(term.size(), r.Ns + 1), J = MatrixXd::Zero(term.size(), r.nx);
  term.evaluate(SampledSignal(r.times, viewOf(r.tip), r.dtip), bound, TermOutput(g, by_column));
  std::vector<int> columns = r.sensitivity_variables;
  columns.push_back(r.bound_index);
  scatterColumns(by_column, columns, J);
  expectBitwiseEqual(g, g_ref);
  expectBitwiseEqual(J, J_ref);
}

// PlanarFlexibleChainProblem::objectiveValue / evaluateObjective for the tip-deflection objectives.
struct PlanarFlexibleChainObjective {
  double value = 0.0;
  VectorXd gradient;
};

PlanarFlexibleChainObjective armPeak(const PlanarFlexibleChainData& r, const std::vector<std::size_t>& window) {
  PlanarFlexibleChainObjective o;
  for (std::size_t k : window)
    o.value = std::max(o.value, r.tip_norm[static_cast<Eigen::Index>(k)]);
  Eigen::RowVectorXd by_column = Eigen::RowVectorXd::Zero(r.Ns);
  const auto slope = [&](std::size_t k) {
    return Eigen::RowVectorXd(2.0 * r.tip.col(static_cast<Eigen::Index>(k)).transpose() *
                              r.dtip[k]);
  };
  if (!window.empty()) {
    std::size_t peak = window.front();
    for (std::size_t k : window) {
      if (r.tip_norm[static_cast<Eigen::Index>(k)] > r.tip_norm[static_cast<Eigen::Index>(peak)])
        peak = k;
    }
    const double d = r.tip_norm[static_cast<Eigen::Index>(peak)];
    if (d > 0.0) by_column = slope(peak) / (2.0 * d);
  }
  MatrixXd J = MatrixXd::Zero(1, r.nx);
  r.scatter(by_column, J, 0);
  o.gradient = J.row(0).transpose();
  return o;
}

PlanarFlexibleChainObjective armRms(const PlanarFlexibleChainData& r, const std::vector<std::size_t>& window) {
  PlanarFlexibleChainObjective o;
  double sum_sq = 0.0;
  int count = 0;
  for (std::size_t k : window) {
    sum_sq += std::pow(r.tip_norm[static_cast<Eigen::Index>(k)], 2);
    ++count;
  }
  o.value = count > 0 ? std::sqrt(sum_sq / count) : 0.0;
  Eigen::RowVectorXd by_column = Eigen::RowVectorXd::Zero(r.Ns);
  if (!window.empty() && o.value > 0.0) {
    for (std::size_t k : window) {
      by_column +=
          Eigen::RowVectorXd(2.0 * r.tip.col(static_cast<Eigen::Index>(k)).transpose() * r.dtip[k]);
    }
    by_column /= 2.0 * static_cast<double>(window.size()) * o.value;
  }
  MatrixXd J = MatrixXd::Zero(1, r.nx);
  r.scatter(by_column, J, 0);
  o.gradient = J.row(0).transpose();
  return o;
}

template <class Term>
PlanarFlexibleChainObjective termObjective(const Term& term, const PlanarFlexibleChainData& r,
                           const std::vector<Eigen::Index>& window) {
  PlanarFlexibleChainObjective o;
  MatrixXd by_column(1, r.Ns), J = MatrixXd::Zero(1, r.nx);
  term.evaluate(SampledSignal(r.times, viewOf(r.tip), r.dtip), window,
                objectiveOutput(o.value, nullptr));
  double again = 0.0;
  Eigen::VectorXd column_gradient(r.Ns);
  term.evaluate(SampledSignal(r.times, viewOf(r.tip), r.dtip), window,
                objectiveOutput(again, &column_gradient));
  EXPECT_EQ(again, o.value);
  scatterColumns(column_gradient.transpose(), r.sensitivity_variables, J);
  o.gradient = J.row(0).transpose();
  return o;
}

TEST(NormPeakTerm, ReproducesTheArmProblemsPeakObjectiveBitForBit) {
  for (const unsigned seed : {4u, 5u, 6u}) {
    const PlanarFlexibleChainData r(seed);
    for (const auto& [t0, t1] : {std::pair{0.0, 0.4}, {0.1, 0.25}, {0.5, 0.6}}) {
      const std::vector<Eigen::Index> window = samplesInWindow(r.times, t0, t1);
      const std::vector<std::size_t> arm_window(window.begin(), window.end());
      const PlanarFlexibleChainObjective ref = armPeak(r, arm_window),
                         mine = termObjective(NormPeakTerm("peak"), r, window);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(mine.value), std::bit_cast<std::uint64_t>(ref.value));
      expectBitwiseEqual(mine.gradient, ref.gradient);
    }
  }
}

TEST(NormRmsTerm, ReproducesTheArmProblemsRmsObjectiveBitForBit) {
  for (const unsigned seed : {7u, 8u}) {
    const PlanarFlexibleChainData r(seed);
    for (const auto& [t0, t1] : {std::pair{0.0, 0.4}, {0.1, 0.25}, {0.5, 0.6}}) {
      const std::vector<Eigen::Index> window = samplesInWindow(r.times, t0, t1);
      const std::vector<std::size_t> arm_window(window.begin(), window.end());
      const PlanarFlexibleChainObjective ref = armRms(r, arm_window),
                         mine = termObjective(NormRmsTerm("rms"), r, window);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(mine.value), std::bit_cast<std::uint64_t>(ref.value));
      expectBitwiseEqual(mine.gradient, ref.gradient);
    }
  }
}

// Jacobians that are NaN except at `keep`: a term reading any other sample gives NaN.
template <class Matrix>
std::vector<Matrix> onlyAt(const std::vector<Matrix>& jacobians,
                           const std::vector<Eigen::Index>& keep) {
  std::vector<Matrix> out = jacobians;
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (std::find(keep.begin(), keep.end(), static_cast<Eigen::Index>(k)) == keep.end()) {
      out[k].setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  return out;
}

TEST(PeakAbsTerm, ReadsOnlyTheJacobiansOfTheSamplesItDeclares) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    const PlanarFlexibleChainData r(seed);
    const std::vector<Eigen::Index> grid = armGrid(r.K);
    const PeakAbsTerm term("tau_peak", {50, 60, 70});
    std::vector<Eigen::Index> declared;
    term.jacobianSamples(SampledSignal(r.times, viewOf(r.tau)), grid, declared);
    EXPECT_EQ(declared.size(), 3u);
    const std::vector<MatrixXd> sparse = onlyAt(r.dtau, declared);
    VectorXd g(3), g_sparse(3);
    MatrixXd J(3, r.Ns), J_sparse(3, r.Ns);
    term.evaluate(SampledSignal(r.times, viewOf(r.tau), r.dtau), grid, TermOutput(g, J));
    term.evaluate(SampledSignal(r.times, viewOf(r.tau), sparse), grid, TermOutput(g_sparse, J_sparse));
    EXPECT_EQ(g, g_sparse);
    EXPECT_EQ(J, J_sparse);  // NaN anywhere would make them differ
  }
  const PlanarFlexibleChainData r(1);
  const MatrixXd first = r.tau.topRows(1);
  std::vector<Eigen::Index> none;
  PeakAbsTerm("p", {1.0}).jacobianSamples(SampledSignal(r.times, viewOf(first)), {}, none);
  EXPECT_TRUE(none.empty());
}

TEST(NormPeakTerm, ReadsOnlyTheJacobianOfTheSampleItDeclares) {
  for (const unsigned seed : {4u, 5u}) {
    const PlanarFlexibleChainData r(seed);
    const std::vector<Eigen::Index> window = samplesInWindow(r.times, 0.1, 0.3);
    const NormPeakTerm term("peak");
    const Eigen::Index k = term.jacobianSample(SampledSignal(r.times, viewOf(r.tip)), window);
    ASSERT_GE(k, 0);
    const std::vector<Eigen::Matrix2Xd> sparse = onlyAt(r.dtip, {k});
    VectorXd f(1), f_sparse(1);
    MatrixXd J(1, r.Ns), J_sparse(1, r.Ns);
    term.evaluate(SampledSignal(r.times, viewOf(r.tip), r.dtip), window, TermOutput(f, J));
    term.evaluate(SampledSignal(r.times, viewOf(r.tip), sparse), window, TermOutput(f_sparse, J_sparse));
    EXPECT_EQ(f, f_sparse);
    EXPECT_EQ(J, J_sparse);
  }
  const PlanarFlexibleChainData r(6);
  EXPECT_EQ(NormPeakTerm("peak").jacobianSample(SampledSignal(r.times, viewOf(r.tip)), {}), -1);
  const Eigen::Matrix2Xd rest = Eigen::Matrix2Xd::Zero(2, r.K);
  EXPECT_EQ(NormPeakTerm("peak").jacobianSample(SampledSignal(r.times, viewOf(rest)),
                                                samplesInWindow(r.times, 0.0, 0.2)),
            -1);
}

TEST(NormEpigraphTerm, SmallestFeasibleBoundIsTheDirectPeak) {
  const PlanarFlexibleChainData r(9);
  const std::vector<Eigen::Index> window = samplesInWindow(r.times, 0.0, 0.4);
  double peak = 0.0;
  NormPeakTerm("peak").evaluate(SampledSignal(r.times, viewOf(r.tip)), window,
                                objectiveOutput(peak, nullptr));
  const NormEpigraphTerm term("tip_bound", window, r.times, 100.0, 0);
  TermValue v;
  term.evaluate(SampledSignal(r.times, viewOf(r.tip)), peak, v.output(term.size(), 0, false));
  EXPECT_LE(v.value.maxCoeff(), 1e-18);
  EXPECT_GT(v.value.maxCoeff(), -1e-18);  // the peak's own row is zero
  term.evaluate(SampledSignal(r.times, viewOf(r.tip)), 0.999 * peak,
                v.output(term.size(), 0, false));
  EXPECT_GT(v.value.maxCoeff(), 0.0);
}

TEST(PeakTerms, RejectBadConstructionAndInputs) {
  const std::vector<double> times{0.0, 0.1};
  EXPECT_THROW(SampleBoundsTerm("tau", {-1.0}, {0}, times), std::invalid_argument);
  EXPECT_THROW(SampleBoundsTerm("tau", {1.0}, {2}, times), std::invalid_argument);
  EXPECT_THROW(NormEpigraphTerm("tip", {0}, times, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(NormEpigraphTerm("tip", {0}, times, 1.0, -1), std::invalid_argument);
  const MatrixXd v = MatrixXd::Zero(2, 2);
  const std::vector<MatrixXd> J(2, MatrixXd::Zero(2, 3));
  const NormEpigraphTerm term("tip", {0, 1}, times, 1.0, 2);
  TermValue out;
  EXPECT_THROW(term.evaluate(SampledSignal(times, viewOf(v), J), 0.1, out.output(2, 2, true)),
               std::invalid_argument);
  EXPECT_NO_THROW(term.evaluate(SampledSignal(times, viewOf(v), J), 0.1, out.output(2, 3, true)));
  const PeakAbsTerm peak("p", {1.0});
  const std::vector<Eigen::Index> all{0, 1};
  try {
    peak.evaluate(SampledSignal(times, viewOf(v)), all, out.output(1, 0, false));
    FAIL() << "expected a channel mismatch";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "peak: signal has 2 channels, expected 1");
  }
}

}  // namespace
}  // namespace flexplan
