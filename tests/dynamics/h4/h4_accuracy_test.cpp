#include "dynamics/h4/h4_accuracy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace flexplan {
namespace {

using std::numbers::pi;

H4GeometricErrors scaled(const H4GeometricErrors& e, double s) {
  H4GeometricErrors out = e;
  for (std::size_t i = 0; i < 4; ++i) {
    out.arm[i] *= s;
    out.forearm[i] *= s;
    out.radius[i] *= s;
  }
  out.spacing *= s;
  return out;
}

TEST(H4Accuracy, NoErrorsNoQuantisationMeansNoStaticError) {
  const H4Model nominal(H4Params::reconstructed());
  const H4Encoders exact{0.0, 4.0};
  for (bool redundant : {false, true}) {
    const H4SteadyState s =
        steadyState(nominal, nominal, H4Vector(0.05, -0.1, -0.45, pi / 12), redundant, exact);
    ASSERT_EQ(s.status, H4Status::Ok);
    EXPECT_LT(s.error.cwiseAbs().maxCoeff(), 1e-12);
  }
}

// First order: the redundant loop divides the θ error of joint control by 1 + ‖j‖².
TEST(H4Accuracy, ThetaBiasShrinksByOnePlusJNormSquared) {
  const H4Params p = H4Params::reconstructed();
  const H4Model nominal(p);
  std::mt19937_64 rng(7);
  const H4Model real(perturbedParams(p, scaled(drawErrors(H4ErrorRanges{}, rng), 1e-3)));
  const H4Encoders exact{0.0, 4.0};
  for (const H4Vector& X : {H4Vector(0, 0, -0.5, 0), H4Vector(0.1, -0.1, -0.4, 0.2),
                            H4Vector(-0.1, 0.05, -0.6, -0.2)}) {
    const H4SteadyState usual = steadyState(nominal, real, X, false, exact);
    const H4SteadyState red = steadyState(nominal, real, X, true, exact);
    ASSERT_EQ(usual.status, H4Status::Ok);
    ASSERT_EQ(red.status, H4Status::Ok);
    ASSERT_GT(std::abs(usual.error[3]), 1e-9) << "the errors must bias θ for the check to bite";
    EXPECT_NEAR(red.error[3] / usual.error[3], 1.0 / (1.0 + usual.j_norm2),
                1e-2 / (1.0 + usual.j_norm2));
  }
}

TEST(H4Accuracy, FullSizeErrorsSumOfSquaredThetaErrorsFalls) {
  const H4Params p = H4Params::reconstructed();
  const H4Model nominal(p);
  std::mt19937_64 rng(3);
  const H4Model real(perturbedParams(p, drawErrors(H4ErrorRanges{}, rng)));
  double usual = 0.0, redundant = 0.0;
  for (double x : {-0.1, 0.1})
    for (double z : {-0.6, -0.4})
      for (double th : {-pi / 12, pi / 12}) {
        const H4Vector X(x, -x, z, th);
        usual += std::pow(steadyState(nominal, real, X, false, H4Encoders{}).error[3], 2);
        redundant += std::pow(steadyState(nominal, real, X, true, H4Encoders{}).error[3], 2);
      }
  EXPECT_LT(redundant, 0.1 * usual);
}

TEST(H4Accuracy, QuantiseRoundsToCellCentres) {
  EXPECT_NEAR(quantise(0.26, 0.1), 0.3, 1e-15);
  EXPECT_NEAR(quantise(-0.24, 0.1), -0.2, 1e-15);
  EXPECT_DOUBLE_EQ(quantise(0.123, 0.0), 0.123);
  EXPECT_NEAR(H4Encoders{}.thetaStep(), 2 * pi / 1.6e5, 1e-15);
}

TEST(H4Accuracy, PerturbedParamsMoveTheMotorsRadially) {
  const H4Params p = H4Params::reconstructed();
  H4GeometricErrors e;
  e.radius = {1e-3, 0, 0, 0};
  e.spacing = 2e-4;
  const H4Params r = perturbedParams(p, e);
  EXPECT_NEAR(r.motor_position[0].x(), -0.151, 1e-15);
  EXPECT_NEAR(r.half_spacing, 0.0502, 1e-15);
  H4ErrorRanges bad;
  bad.arm = {1e-3, -1e-3};
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
