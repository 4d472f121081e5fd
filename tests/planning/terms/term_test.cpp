#include "planning/terms/term.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace flexplan {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

TEST(TermRows, AddAndAppendKeepOrderAndBounds) {
  TermRows a, b;
  a.add("q_max1", -kInfinity, 1.0);
  a.add("q_min1", -1.0, kInfinity);
  b.add("tau_peak1", -kInfinity, 5.0);
  a.append(b);
  ASSERT_EQ(a.size(), 3);
  EXPECT_EQ(a.names, (std::vector<std::string>{"q_max1", "q_min1", "tau_peak1"}));
  EXPECT_EQ(a.lower[1], -1.0);
  EXPECT_EQ(a.upper[2], 5.0);
}

TEST(TermRows, AppendRowsReturnsTheOffsetInTheProblemLists) {
  TermRows rows;
  rows.add("goal_distance", -kInfinity, 0.01);
  rows.add("goal_heading", -0.02, 0.02);
  std::vector<std::string> names{"tau_peak1"};
  std::vector<double> lo{-kInfinity}, hi{3.0};
  EXPECT_EQ(appendRows(rows, names, lo, hi), 1);
  EXPECT_EQ(names, (std::vector<std::string>{"tau_peak1", "goal_distance", "goal_heading"}));
  EXPECT_EQ(lo, (std::vector<double>{-kInfinity, -kInfinity, -0.02}));
  EXPECT_EQ(hi, (std::vector<double>{3.0, 0.01, 0.02}));
  lo.pop_back();
  EXPECT_THROW(appendRows(rows, names, lo, hi), std::invalid_argument);
}

TEST(TermOutput, WritesIntoBlocksOfAProblemsVectors) {
  VectorXd g = VectorXd::Zero(5);
  MatrixXd J = MatrixXd::Zero(5, 4);
  TermOutput out(g.segment(1, 2), J.middleRows(1, 2));
  EXPECT_TRUE(out.withJacobian());
  EXPECT_EQ(out.columns(), 4);
  out.value()[1] = 7.0;
  out.jacobian()(1, 3) = 2.0;
  EXPECT_EQ(g[2], 7.0);
  EXPECT_EQ(J(2, 3), 2.0);
  EXPECT_NO_THROW(out.check("t", 2));
  try {
    out.check("peak", 3);
    FAIL() << "expected a size error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "peak: value block has 2 entries, expected 3");
  }
  const TermOutput values_only(g.head(1));
  EXPECT_FALSE(values_only.withJacobian());
  EXPECT_EQ(values_only.columns(), 0);
}

TEST(TermOutput, ObjectiveOutputViewsTheGradientAsOneRow) {
  double f = 0.0;
  VectorXd gradient = VectorXd::Zero(3);
  TermOutput out = objectiveOutput(f, &gradient);
  out.value()[0] = 4.0;
  out.jacobian()(0, 2) = -1.0;
  EXPECT_EQ(f, 4.0);
  EXPECT_EQ(gradient[2], -1.0);
  EXPECT_FALSE(objectiveOutput(f, nullptr).withJacobian());
}

TEST(ScatterColumns, AddsSubsetColumnsIntoTheirVariables) {
  MatrixXd by_column(2, 2);
  by_column << 1, 2, 3, 4;
  MatrixXd by_variable = MatrixXd::Ones(2, 4);
  const std::vector<int> columns{3, 0};
  scatterColumns(by_column, columns, by_variable);
  MatrixXd expected(2, 4);
  expected << 3, 1, 1, 2, 5, 1, 1, 4;
  EXPECT_EQ(by_variable, expected);
  const std::vector<int> outside{4, 0};
  EXPECT_THROW(scatterColumns(by_column, outside, by_variable), std::invalid_argument);
  const std::vector<int> short_list{1};
  EXPECT_THROW(scatterColumns(by_column, short_list, by_variable), std::invalid_argument);
}

TEST(ViewOf, ViewsMatricesBlocksRowsAndTransposedVectorsWithoutCopying) {
  MatrixXd m(3, 5);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<double>(i + 1);
  const MatrixView whole = viewOf(m);
  EXPECT_EQ(whole.data(), m.data());
  EXPECT_EQ(whole, m);
  const MatrixView top = viewOf(m.topRows(2));
  EXPECT_EQ(top.rows(), 2);
  EXPECT_EQ(top, m.topRows(2));
  const MatrixView row = viewOf(m.row(1));
  EXPECT_EQ(row.rows(), 1);
  EXPECT_EQ(row, m.row(1));
  VectorXd v = VectorXd::LinSpaced(4, 0.0, 3.0);
  const MatrixView as_row = viewOf(v.transpose());
  EXPECT_EQ(as_row.rows(), 1);
  EXPECT_EQ(as_row(0, 3), 3.0);
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> row_major = Eigen::Matrix3d::Identity();
  EXPECT_THROW(viewOf(row_major), std::invalid_argument);
}

TEST(SampleJacobians, PerSampleAndStackedLayoutsAgree) {
  std::vector<MatrixXd> per_sample;
  MatrixXd stacked(3 * 2, 4);
  for (int k = 0; k < 3; ++k) {
    per_sample.push_back(MatrixXd::Random(2, 4));
    stacked.middleRows(2 * k, 2) = per_sample.back();
  }
  std::vector<Eigen::Matrix2Xd> fixed(per_sample.begin(), per_sample.end());
  const SampleJacobians a(per_sample), b(viewOf(stacked), 2), c(fixed), none;
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(none.samples(), 0);
  EXPECT_THROW(SampleJacobians(viewOf(stacked), 4),
               std::invalid_argument);  // 6 rows, not whole samples
  for (const SampleJacobians* s : {&a, &b, &c}) {
    ASSERT_EQ(s->samples(), 3);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(s->at(k), per_sample[static_cast<std::size_t>(k)]);
  }
}

TEST(SampledSignal, CheckNamesTheTermAndTheMismatch) {
  const std::vector<double> times{0.0, 0.1, 0.2};
  const MatrixXd values = MatrixXd::Zero(2, 3);
  const std::vector<MatrixXd> jacobians(3, MatrixXd::Zero(2, 5));
  const SampledSignal s(times, viewOf(values), jacobians);
  EXPECT_EQ(s.check("peak", 2, true, 5), 5);
  EXPECT_EQ(s.check("peak", -1, true, -1), 5);
  EXPECT_EQ(s.check("peak", 2, false, 7), 0);
  const auto message = [&](Eigen::Index channels, Eigen::Index n) {
    try {
      s.check("peak", channels, true, n);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(3, 5), "peak: signal has 2 channels, expected 3");
  EXPECT_EQ(message(2, 4), "peak: Jacobian of sample 0 is 2x5, expected 2x4");
  const SampledSignal no_jacobians(times, viewOf(values));
  EXPECT_THROW(no_jacobians.check("peak", 2, true, 5), std::invalid_argument);
  const std::vector<double> two_times{0.0, 0.1};
  EXPECT_THROW(SampledSignal(two_times, viewOf(values)).check("peak", 2, false, 0),
               std::invalid_argument);
}

// The grids as PlanarFlexibleChainProblem::constraintGridSamples and DifferentialDriveProblem::values build them.
std::vector<Eigen::Index> armGrid(Eigen::Index count, double constraint_dt, double output_dt) {
  const Eigen::Index stride = std::max<Eigen::Index>(1, std::lround(constraint_dt / output_dt));
  std::vector<Eigen::Index> samples;
  for (Eigen::Index k = 0; k < count; k += stride) samples.push_back(k);
  if (count > 0 && samples.back() != count - 1) samples.push_back(count - 1);
  return samples;
}

std::vector<Eigen::Index> differentialDriveGrid(Eigen::Index K, double constraint_dt, double output_dt) {
  const int stride = std::max(1, static_cast<int>(std::lround(constraint_dt / output_dt)));
  std::vector<Eigen::Index> grid;
  for (Eigen::Index k = 0; k < K; k += stride) grid.push_back(k);
  if (K > 0 && grid.back() != K - 1) grid.push_back(K - 1);
  return grid;
}

TEST(ConstraintGrid, EqualsBothProblemsGrids) {
  for (const Eigen::Index count : {0, 1, 2, 7, 100, 101}) {
    for (const auto& [c, o] :
         {std::pair{0.01, 0.01}, {0.05, 0.01}, {0.02, 0.005}, {0.001, 0.01}, {0.033, 0.01}}) {
      EXPECT_EQ(constraintGrid(count, c, o), armGrid(count, c, o));
      EXPECT_EQ(constraintGrid(count, c, o), differentialDriveGrid(count, c, o));
    }
  }
}

TEST(SamplesInWindow, IncludesTheEndsWithinRoundOff) {
  const std::vector<double> times{0.0, 0.1, 0.2, 0.30000000000000004, 0.4};
  EXPECT_EQ(samplesInWindow(times, 0.1, 0.3), (std::vector<Eigen::Index>{1, 2, 3}));
  EXPECT_EQ(samplesInWindow(times, 0.5, 0.6), std::vector<Eigen::Index>{});
}

TEST(SampleRowName, PrintsTheTimeAsPercentPoint4g) {
  EXPECT_EQ(sampleRowName("tau1", 0.25), "tau1@0.25");
  EXPECT_EQ(sampleRowName("tip_bound", 1.23456), "tip_bound@1.235");
  EXPECT_EQ(sampleRowName("tau2", 0.0), "tau2@0");
  EXPECT_EQ(sampleRowName("tau2", 12345.0), "tau2@1.234e+04");
  EXPECT_EQ(sampleRowName("tau2", 3 * 0.1), "tau2@0.3");
}

}  // namespace
}  // namespace flexplan
