// Input shapers: unit gain, zero residual vibration at the design mode (damped too), the
// robustness each design claims, convolution, and the shaped motion's sums.
#include "planning/trajectory/input_shaper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>

namespace flexplan {
namespace {

constexpr double kHz = 3.0;

double amplitudeSum(const InputShaper& s) {
  return std::accumulate(s.amplitudes.begin(), s.amplitudes.end(), 0.0);
}

TEST(InputShaper, EveryDesignHasUnitGainAndCancelsItsMode) {
  for (double zeta : {0.0, 0.05, 0.2}) {
    for (ShaperType type : {ShaperType::ZV, ShaperType::ZVD, ShaperType::ZVDD}) {
      const InputShaper s = designShaper(type, kHz, zeta);
      EXPECT_NEAR(amplitudeSum(s), 1.0, 1e-14) << toString(type);
      EXPECT_DOUBLE_EQ(s.times.front(), 0.0);
      EXPECT_LT(residualVibrationRatio(s, kHz, zeta), 1e-12) << toString(type) << " zeta " << zeta;
    }
  }
  // The undamped ZV shaper is two half steps half a period apart.
  const InputShaper zv = designShaper(ShaperType::ZV, kHz, 0.0);
  ASSERT_EQ(zv.times.size(), 2u);
  EXPECT_DOUBLE_EQ(zv.times[1], 0.5 / kHz);
  EXPECT_DOUBLE_EQ(zv.amplitudes[0], 0.5);
}

TEST(InputShaper, RobustnessGrowsFromZvToZvddAndEiLeavesItsTolerance) {
  // 15 % frequency error: each added derivative constraint leaves less vibration.
  const double off = 1.15 * kHz;
  const double zv = residualVibrationRatio(designShaper(ShaperType::ZV, kHz, 0.0), off, 0.0);
  const double zvd = residualVibrationRatio(designShaper(ShaperType::ZVD, kHz, 0.0), off, 0.0);
  const double zvdd = residualVibrationRatio(designShaper(ShaperType::ZVDD, kHz, 0.0), off, 0.0);
  EXPECT_GT(zv, zvd);
  EXPECT_GT(zvd, zvdd);
  EXPECT_NEAR(zv, std::abs(std::cos(0.5 * std::numbers::pi * 1.15)),
              1e-12);  // |cos(ω T_d / 4)| of two half steps
  const InputShaper ei = designShaper(ShaperType::EI, kHz, 0.0, 0.05);
  EXPECT_NEAR(residualVibrationRatio(ei, kHz, 0.0), 0.05, 1e-12);
  EXPECT_LT(residualVibrationRatio(ei, off, 0.0),
            0.05);  // below V past the hump at the design point
  EXPECT_LT(residualVibrationRatio(ei, off, 0.0), zvd);
  EXPECT_DOUBLE_EQ(ei.duration(), designShaper(ShaperType::ZVD, kHz, 0.0).duration());
}

TEST(InputShaper, ConvolutionCancelsBothModes) {
  const InputShaper a = designShaper(ShaperType::ZV, kHz, 0.02),
                    b = designShaper(ShaperType::ZVD, 2.7 * kHz, 0.02);
  const InputShaper both = convolve(a, b);
  EXPECT_EQ(both.times.size(), 6u);
  EXPECT_NEAR(amplitudeSum(both), 1.0, 1e-14);
  EXPECT_NEAR(both.duration(), a.duration() + b.duration(), 1e-15);
  EXPECT_LT(residualVibrationRatio(both, kHz, 0.02), 1e-12);
  EXPECT_LT(residualVibrationRatio(both, 2.7 * kHz, 0.02), 1e-12);
  // Equal times merge: ZV ∗ ZV is ZVD (undamped).
  const InputShaper zv = designShaper(ShaperType::ZV, kHz, 0.0);
  const InputShaper zvd = designShaper(ShaperType::ZVD, kHz, 0.0);
  const InputShaper square = convolve(zv, zv);
  ASSERT_EQ(square.times.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(square.amplitudes[i], zvd.amplitudes[i], 1e-15);
}

TEST(InputShaper, BadDesignsAreRefused) {
  EXPECT_THROW(designShaper(ShaperType::ZV, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(designShaper(ShaperType::ZV, kHz, 1.0), std::invalid_argument);
  EXPECT_THROW(designShaper(ShaperType::EI, kHz, 0.0, 0.0), std::invalid_argument);
}

TEST(ShapedMotion, IsTheWeightedSumOfDelayedCopiesHeldAtTheStart) {
  // Base: q = t² on [0, 1], then 1 at rest (two joints, the second mirrored).
  const MotionSampler base = [](double t, Eigen::Ref<Eigen::VectorXd> q,
                                Eigen::Ref<Eigen::VectorXd> qd, Eigen::Ref<Eigen::VectorXd> qdd) {
    const double s = std::min(t, 1.0);
    q << s * s, -s * s;
    qd << (t < 1 ? 2 * t : 0.0), (t < 1 ? -2 * t : 0.0);
    qdd << (t < 1 ? 2.0 : 0.0), (t < 1 ? -2.0 : 0.0);
  };
  const InputShaper zv = designShaper(ShaperType::ZV, 1.0, 0.0);  // impulses 0.5 at 0 and 0.5 s
  const ShapedMotion shaped(zv, base, 2);
  Eigen::VectorXd q(2), qd(2), qdd(2);
  shaped.evaluate(0.25, q, qd, qdd);
  EXPECT_DOUBLE_EQ(q[0], 0.5 * 0.0625);
  EXPECT_DOUBLE_EQ(qd[0], 0.5 * 0.5);
  EXPECT_DOUBLE_EQ(qdd[1], -1.0);
  shaped.evaluate(0.75, q, qd, qdd);
  EXPECT_DOUBLE_EQ(q[0], 0.5 * 0.5625 + 0.5 * 0.0625);
  EXPECT_DOUBLE_EQ(qd[0], 0.5 * 1.5 + 0.5 * 0.5);
  shaped.evaluate(1.5, q, qd, qdd);  // both copies arrived
  EXPECT_DOUBLE_EQ(q[0], 1.0);
  EXPECT_DOUBLE_EQ(qd[0], 0.0);
}

}  // namespace
}  // namespace flexplan
