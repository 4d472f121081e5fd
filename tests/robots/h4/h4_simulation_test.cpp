// PD joint control of the H4 on a rigid plant (CVODES): no static error without geometric errors,
// a static error with them, a smaller θ error with the redundant sensor's loop.
#include "planning/robots/h4/h4_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dynamics/h4/h4_accuracy.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan {
namespace {

// The 0.2 s rest-to-rest move (0, 0, −0.5, 0) → (0.1, −0.1, −0.4, 0.2), held afterwards.
void seedMove(double t, H4Vector& X, H4Vector& Xd) {
  const H4Vector a(0, 0, -0.5, 0), b(0.1, -0.1, -0.4, 0.2);
  const double T = 0.2, s = std::min(t / T, 1.0);
  X = a + restToRestShape(s) * (b - a);
  Xd = t < T ? H4Vector(restToRestShapeRate(s) * (b - a) / T) : H4Vector::Zero();
}

std::vector<double> times() {
  std::vector<double> t;
  for (int k = 0; k <= 60; ++k) t.push_back(0.01 * k);
  return t;
}

H4Vector finalError(const H4ClosedLoop& r) {
  const Eigen::Index K = r.X_real.cols() - 1;
  return r.X_real.col(K) - r.X_ref.col(K);
}

TEST(H4ClosedLoop, StaticErrorOnlyWithGeometricErrorsAndSmallerThetaWithTheSensor) {
  const H4Params p = H4Params::reconstructed();
  const H4Model nominal(p);
  std::mt19937_64 rng(1);
  const H4Model real(perturbedParams(p, drawErrors(H4ErrorRanges{}, rng)));
  IntegratorOptions options;
  options.rtol = 1e-9;
  options.atol = 1e-11;
  const H4Reference reference = &seedMove;
  const H4ClosedLoop ideal =
      simulateH4ClosedLoop(nominal, nominal, reference, false, H4PdGains{}, times(), options);
  const H4ClosedLoop usual =
      simulateH4ClosedLoop(nominal, real, reference, false, H4PdGains{}, times(), options);
  const H4ClosedLoop redundant =
      simulateH4ClosedLoop(nominal, real, reference, true, H4PdGains{}, times(), options);
  ASSERT_TRUE(ideal.integration.ok()) << ideal.integration.message;
  ASSERT_TRUE(usual.integration.ok()) << usual.integration.message;
  ASSERT_TRUE(redundant.integration.ok()) << redundant.integration.message;
  // During the move the PD loop lags; at rest it settles on the set-point.
  EXPECT_GT((ideal.X_real.col(10) - ideal.X_ref.col(10)).head<3>().norm(), 1e-5);
  EXPECT_LT(finalError(ideal).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(finalError(usual).head<3>().norm(), 1e-4);
  EXPECT_LT(std::abs(finalError(redundant)[3]), 0.2 * std::abs(finalError(usual)[3]));
}

TEST(H4ClosedLoop, AReferenceOutsideTheWorkspaceIsAStatus) {
  const H4Model nominal(H4Params::reconstructed());
  const H4Reference away = [](double t, H4Vector& X, H4Vector& Xd) {
    X = H4Vector(0, 0, -0.5 - 5.0 * t, 0);
    Xd = H4Vector(0, 0, -5.0, 0);
  };
  const H4ClosedLoop r = simulateH4ClosedLoop(nominal, nominal, away, false, H4PdGains{}, times(),
                                              IntegratorOptions{});
  EXPECT_FALSE(r.integration.ok());
  EXPECT_FALSE(r.integration.message.empty());
  H4PdGains bad;
  bad.kp = -1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
