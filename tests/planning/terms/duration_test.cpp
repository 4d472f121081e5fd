#include "planning/terms/duration.hpp"

#include <bit>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace flexplan {
namespace {

using Eigen::VectorXd;

TEST(DurationTerm, FreeSumEqualsTheTrajectoryDurationsSumBitForBit) {
  // The problems' motion end is TrajectoryParameters::durations.sum(), a VectorXd filled from x.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> dur(0.1, 3.0);
  for (int segments = 1; segments <= 70; ++segments) {
    for (const int first : {0, 1, 3}) {
      const VectorXd x = VectorXd::NullaryExpr(first + segments + 2, [&] { return dur(rng); });
      VectorXd durations(segments);
      std::vector<int> indices;
      for (int k = 0; k < segments; ++k) {
        durations[k] = x[first + k];
        indices.push_back(first + k);
      }
      double value = 0.0;
      VectorXd gradient(x.size());
      DurationTerm(indices).evaluate(x, objectiveOutput(value, &gradient));
      EXPECT_EQ(std::bit_cast<std::uint64_t>(value), std::bit_cast<std::uint64_t>(durations.sum()))
          << segments;
      for (Eigen::Index i = 0; i < x.size(); ++i)
        EXPECT_EQ(gradient[i], i >= first && i < first + segments ? 1.0 : 0.0);
    }
  }
}

TEST(DurationTerm, FixedValueIsTheSumAndHasNoGradient) {
  const std::vector<double> fixed{0.7, 1.1, 0.3, 2.9};
  const VectorXd as_vector = Eigen::Map<const VectorXd>(fixed.data(), 4);
  const DurationTerm term = DurationTerm::fixed(fixed, "motion_duration", 10.0);
  EXPECT_TRUE(term.isFixed());
  EXPECT_EQ(term.rows().names[0], "motion_duration");
  EXPECT_EQ(term.rows().upper[0], 10.0);
  double value = 0.0;
  VectorXd gradient = VectorXd::Constant(3, 9.0);
  term.evaluate(VectorXd::Zero(3), objectiveOutput(value, &gradient));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(value),
            std::bit_cast<std::uint64_t>(VectorXd(as_vector).sum()));
  EXPECT_EQ(gradient, VectorXd::Zero(3));
}

TEST(DurationTerm, RejectsBadIndices) {
  EXPECT_THROW(DurationTerm(std::vector<int>{}), std::invalid_argument);
  EXPECT_THROW(DurationTerm({1, -1}), std::invalid_argument);
  EXPECT_THROW(DurationTerm({2, 2}), std::invalid_argument);
  double value = 0.0;
  EXPECT_THROW(DurationTerm({4}).evaluate(VectorXd::Zero(4), objectiveOutput(value, nullptr)),
               std::invalid_argument);
  VectorXd short_gradient(2);
  EXPECT_THROW(
      DurationTerm({1}).evaluate(VectorXd::Zero(4), objectiveOutput(value, &short_gradient)),
      std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
