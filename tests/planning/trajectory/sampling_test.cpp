// uniformTimes, the output grid of every simulated motion: 0, dt, 2dt, ... with the end always the
// last sample (once, also when rounding puts a grid point just beside it), and bad input refused.
#include "planning/trajectory/sampling.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace flexplan {
namespace {

using ::testing::ElementsAre;

std::string error(double end, double dt) {
  try {
    uniformTimes(end, dt);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(UniformTimes, EndOnTheGridIsTheLastGridPoint) {
  EXPECT_THAT(uniformTimes(1.0, 0.25), ElementsAre(0.0, 0.25, 0.5, 0.75, 1.0));
  EXPECT_THAT(uniformTimes(0.0, 0.1), ElementsAre(0.0));
}

TEST(UniformTimes, EndOffTheGridIsAppended) {
  const std::vector<double> t = uniformTimes(1.0, 0.3);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_DOUBLE_EQ(t[3], 0.9);
  EXPECT_EQ(t[4], 1.0);
  EXPECT_THAT(uniformTimes(0.05, 0.1), ElementsAre(0.0, 0.05));
}

TEST(UniformTimes, RoundingNearTheEndGivesNoExtraSample) {
  // 0.3 / 0.1 = 2.9999999999999996: the grid point 3 dt is kept, no 0.3 beside it.
  const std::vector<double> t = uniformTimes(0.3, 0.1);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_DOUBLE_EQ(t.back(), 0.3);
  // A long record at 1 ms: 2001 samples, uniform steps.
  const std::vector<double> fine = uniformTimes(2.0, 1e-3);
  ASSERT_EQ(fine.size(), 2001u);
  EXPECT_DOUBLE_EQ(fine.back(), 2.0);
  for (std::size_t k = 1; k < fine.size(); ++k)
    EXPECT_NEAR(fine[k] - fine[k - 1], 1e-3, 1e-12) << k;
}

TEST(UniformTimes, StepLongerThanTheEndGivesBothEnds) {
  EXPECT_THAT(uniformTimes(0.4, 10.0), ElementsAre(0.0, 0.4));
}

TEST(UniformTimes, RefusesANonPositiveStepOrABadEnd) {
  EXPECT_EQ(error(1.0, 0.0),
            "uniformTimes: need end >= 0 and dt > 0, got end = 1.000000, dt = 0.000000");
  EXPECT_EQ(error(-1.0, 0.1),
            "uniformTimes: need end >= 0 and dt > 0, got end = -1.000000, dt = 0.100000");
  EXPECT_EQ(error(1.0, -0.5),
            "uniformTimes: need end >= 0 and dt > 0, got end = 1.000000, dt = -0.500000");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NE(error(nan, 0.1), "");
  EXPECT_NE(error(inf, 0.1), "");
  EXPECT_NE(error(1.0, nan), "");
}

}  // namespace
}  // namespace flexplan
