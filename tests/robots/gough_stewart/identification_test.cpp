#include "planning/robots/gough_stewart/identification.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace flexplan {
namespace {

/// Random states about the home pose with forces from the full 19-body model.
std::vector<GoughStewartMeasurement> syntheticData(const GoughStewartModel& model, int n, double noise,
                                              unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  GoughStewartData data(model);
  std::vector<GoughStewartMeasurement> out;
  for (int k = 0; k < n; ++k) {
    GoughStewartMeasurement s;
    s.pose << 0.05 * u(rng), 0.05 * u(rng), 0.6 + 0.04 * u(rng), 0.15 * u(rng), 0.15 * u(rng),
        0.15 * u(rng);
    for (int i = 0; i < 6; ++i) {
      s.twist(i) = (i < 3 ? 0.5 : 1.0) * u(rng);
      s.twist_rate(i) = (i < 3 ? 5.0 : 10.0) * u(rng);
    }
    inverseDynamics(model, data, s.pose.head<3>(), goughStewartRotation(s.pose), s.twist, s.twist_rate,
                    s.forces);
    for (int j = 0; j < 6; ++j) s.forces(j) += noise * gauss(rng);
    out.push_back(s);
  }
  return out;
}

const GoughStewartModel& palida() {
  static const GoughStewartModel m(GoughStewartParams::palidaReconstruction());
  return m;
}

TEST(GoughStewartIdentification, NoiseFreeDataRecoversTheParameters) {
  const auto id = identifyGoughStewart(palida(), syntheticData(palida(), 200, 0.0, 1));
  ASSERT_EQ(id.estimate.size(), 24);
  EXPECT_EQ(id.rank, 24);
  EXPECT_TRUE(std::isfinite(id.condition_number));
  for (int i = 0; i < 24; ++i) {
    EXPECT_NEAR(id.estimate(i), id.nominal(i), 1e-6 * std::max(1.0, std::abs(id.nominal(i))))
        << id.names[static_cast<std::size_t>(i)];
  }
  EXPECT_LT(id.residual_rms, 1e-8);
}

TEST(GoughStewartIdentification, NoisyDataLiesWithinTheReportedStandardDeviations) {
  const double sigma = 2.0;  // N
  GoughStewartIdentificationOptions o;
  o.leg_weights = Vector6d::Constant(1.0 / sigma);
  const auto id = identifyGoughStewart(palida(), syntheticData(palida(), 400, sigma, 7), o);
  double sum = 0.0;
  for (int i = 0; i < 24; ++i) {
    const double z = (id.estimate(i) - id.nominal(i)) / id.std_dev(i);
    EXPECT_LT(std::abs(z), 4.0) << id.names[static_cast<std::size_t>(i)];
    sum += z * z;
  }
  const double spread = std::sqrt(sum / 24.0);
  EXPECT_GT(spread, 0.5);
  EXPECT_LT(spread, 1.5);
  EXPECT_NEAR(id.residual_rms, sigma, 0.15 * sigma);
}

TEST(GoughStewartIdentification, UnexcitedParametersShowAsInfiniteCondition) {
  // At rest only gravity acts: inertias and friction are not excited.
  auto data = syntheticData(palida(), 50, 0.0, 3);
  GoughStewartData d(palida());
  for (auto& s : data) {
    s.twist.setZero();
    s.twist_rate.setZero();
    inverseDynamics(palida(), d, s.pose.head<3>(), goughStewartRotation(s.pose), s.twist, s.twist_rate,
                    s.forces);
  }
  const auto id = identifyGoughStewart(palida(), data);
  EXPECT_LT(id.rank, 24);
  EXPECT_TRUE(std::isinf(id.condition_number));
}

TEST(GoughStewartIdentification, RejectsTooFewSamplesAndBadWeights) {
  EXPECT_THROW(identifyGoughStewart(palida(), syntheticData(palida(), 4, 0.0, 1)),
               std::invalid_argument);
  GoughStewartIdentificationOptions o;
  o.leg_weights(2) = -1.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
