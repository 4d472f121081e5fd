// Tests of the fixed-step RK4 baseline: accuracy, 4th-order convergence, landing on samples,
// and the same failure reporting as the CVODES back-end.
#include "integrators/rk4_integrator.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace flexplan {
namespace {

using ::testing::HasSubstr;
using Vec = Eigen::VectorXd;
using ConstRef = const Eigen::Ref<const Eigen::VectorXd>&;

class FunctionSystem : public OdeSystem {
 public:
  using Rhs = std::function<void(double, ConstRef, Eigen::Ref<Vec>)>;
  FunctionSystem(int n, Rhs f) : n_(n), f_(std::move(f)) {}
  int size() const override { return n_; }
  void rhs(double t, ConstRef y, Eigen::Ref<Vec> ydot) override {
    ++rhs_calls;
    f_(t, y, ydot);
  }
  long rhs_calls = 0;

 private:
  int n_;
  Rhs f_;
};

Vec scalar(double v) { return Vec::Constant(1, v); }

Rk4Options withStep(double h) {
  Rk4Options o;
  o.step = h;
  return o;
}

// y' = cos(t) y, y(0) = 1: y = exp(sin t). Time-dependent and not polynomial, so RK4's error
// constant is non-zero and the order shows cleanly.
FunctionSystem expSin() {
  return FunctionSystem(1, [](double t, ConstRef y, Eigen::Ref<Vec> yd) { yd = std::cos(t) * y; });
}

double errorAtTwo(double h) {
  auto sys = expSin();
  const auto r = Rk4Integrator(withStep(h)).integrate(sys, 0.0, scalar(1.0), {2.0});
  EXPECT_TRUE(r.ok()) << r.message;
  return std::abs(r.states(0, 0) - std::exp(std::sin(2.0)));
}

TEST(Rk4Integrator, ExponentialDecayIsAccurate) {
  FunctionSystem sys(1, [](double, ConstRef y, Eigen::Ref<Vec> yd) { yd = -0.7 * y; });
  const std::vector<double> samples{0.0, 0.5, 1.0, 2.5, 5.0};
  const auto r = Rk4Integrator(withStep(0.01)).integrate(sys, 0.0, scalar(2.0), samples);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.flag, 0);
  EXPECT_TRUE(r.flag_name.empty());
  ASSERT_EQ(r.times, samples);
  EXPECT_EQ(r.states(0, 0), 2.0);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_NEAR(r.states(0, static_cast<Eigen::Index>(k)), 2.0 * std::exp(-0.7 * samples[k]),
                1e-9);
  }
  EXPECT_EQ(r.stats.steps, 500);
  EXPECT_EQ(r.stats.rhs_evaluations, 4 * 500);
  EXPECT_EQ(r.stats.rhs_evaluations, sys.rhs_calls);
  EXPECT_DOUBLE_EQ(r.t_reached, 5.0);
}

TEST(Rk4Integrator, ConvergesAtFourthOrder) {
  const double e1 = errorAtTwo(0.1), e2 = errorAtTwo(0.05), e3 = errorAtTwo(0.025);
  // Halving h divides the error by 2^4 = 16 in the asymptotic range.
  EXPECT_NEAR(e1 / e2, 16.0, 2.0) << e1 << " " << e2;
  EXPECT_NEAR(e2 / e3, 16.0, 1.5) << e2 << " " << e3;
  EXPECT_NEAR(std::log2(e2 / e3), 4.0, 0.15);
}

TEST(Rk4Integrator, LastStepOfEachIntervalLandsOnTheSample) {
  auto sys = expSin();
  // Off-grid samples: intervals of 0.015, 0.485, 0.2777 need 2 + 49 + 28 steps of h = 0.01.
  const std::vector<double> samples{0.015, 0.5, 0.7777};
  const auto r = Rk4Integrator(withStep(0.01)).integrate(sys, 0.0, scalar(1.0), samples);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.times, samples);  // exactly, not approximately
  EXPECT_EQ(r.stats.steps, 2 + 49 + 28);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_NEAR(r.states(0, static_cast<Eigen::Index>(k)), std::exp(std::sin(samples[k])), 1e-9);
  }
}

TEST(Rk4Integrator, ExactMultipleOfStepTakesNoSliverStep) {
  auto sys = expSin();
  // 0.3 / 0.1 is 2.9999999999999996 in floating point; it must still be 3 steps, not 4.
  const auto r = Rk4Integrator(withStep(0.1)).integrate(sys, 0.0, scalar(1.0), {0.3});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.stats.steps, 3);
}

TEST(Rk4Integrator, HarmonicOscillatorOverTenPeriods) {
  const double w = 2.0 * std::numbers::pi;
  FunctionSystem sys(2, [w](double, ConstRef y, Eigen::Ref<Vec> yd) {
    yd[0] = y[1];
    yd[1] = -w * w * y[0];
  });
  Vec y0(2);
  y0 << 1.0, 0.0;
  const auto r = Rk4Integrator(withStep(1e-3)).integrate(sys, 0.0, y0, {10.0});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.states(0, 0), 1.0, 1e-6);
  EXPECT_NEAR(r.states(1, 0), 0.0, 1e-5);
}

TEST(Rk4Integrator, RepeatedAndInitialSamplesRecordTheSameState) {
  auto sys = expSin();
  const auto r = Rk4Integrator(withStep(0.01)).integrate(sys, 0.0, scalar(1.0), {0.0, 0.0, 1.0, 1.0});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.states(0, 0), 1.0);
  EXPECT_EQ(r.states(0, 1), 1.0);
  EXPECT_EQ(r.states(0, 2), r.states(0, 3));
  EXPECT_EQ(r.stats.steps, 100);
}

TEST(Rk4Integrator, ThrowingRhsIsReportedAndKeepsThePrefix) {
  FunctionSystem sys(1, [](double t, ConstRef y, Eigen::Ref<Vec> yd) {
    if (t > 2.52) throw std::runtime_error("bad configuration");
    yd = -y;
  });
  const std::vector<double> samples{1.0, 2.0, 3.0, 4.0};
  IntegrationResult r;
  ASSERT_NO_THROW(r = Rk4Integrator(withStep(0.1)).integrate(sys, 0.0, scalar(1.0), samples));
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("bad configuration"));
  EXPECT_THAT(r.message, HasSubstr("rhs threw at t = 2.55"));
  EXPECT_EQ(r.times, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(r.states.cols(), 2);
  EXPECT_NEAR(r.states(0, 1), std::exp(-2.0), 1e-6);
  EXPECT_NEAR(r.t_reached, 2.5, 1e-12);  // the step that failed started there
}

TEST(Rk4Integrator, NanRhsNamesTheComponent) {
  FunctionSystem sys(2, [](double t, ConstRef y, Eigen::Ref<Vec> yd) {
    yd = -y;
    if (t > 0.5) yd[0] = std::numeric_limits<double>::quiet_NaN();
  });
  const auto r = Rk4Integrator(withStep(0.1)).integrate(sys, 0.0, Vec::Ones(2), {0.5, 1.0});
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("ydot[0] = nan"));
  EXPECT_EQ(r.times, std::vector<double>{0.5});
}

TEST(Rk4Integrator, TooManyStepsIsTooMuchWorkBeforeAnyWork) {
  auto sys = expSin();
  Rk4Options o = withStep(1e-3);
  o.max_steps = 100;
  const auto r = Rk4Integrator(o).integrate(sys, 0.0, scalar(1.0), {0.05, 1.0});
  EXPECT_EQ(r.status, IntegratorStatus::TooMuchWork);
  EXPECT_THAT(r.message, HasSubstr("max_steps = 100"));
  EXPECT_EQ(r.times, std::vector<double>{0.05});
  EXPECT_EQ(r.stats.steps, 50);
}

TEST(Rk4Options, BadFieldsAreRejectedByName) {
  for (double h : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()}) {
    EXPECT_THAT([&] { Rk4Integrator integrator(withStep(h)); },
                ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("Rk4Options.step:")))
        << h;
  }
  Rk4Options o;
  o.max_steps = 0;
  EXPECT_THAT([&] { o.validate(); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("Rk4Options.max_steps:")));
  EXPECT_NO_THROW(Rk4Options{}.validate());
}

TEST(Rk4Integrator, DecreasingSampleTimesAreInvalidInput) {
  auto sys = expSin();
  const auto r = Rk4Integrator().integrate(sys, 0.0, scalar(1.0), {1.0, 0.5});
  EXPECT_EQ(r.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r.message, HasSubstr("non-decreasing"));
  EXPECT_EQ(sys.rhs_calls, 0);
  const auto before = Rk4Integrator().integrate(sys, 0.0, scalar(1.0), {-1.0});
  EXPECT_EQ(before.status, IntegratorStatus::InvalidInput);
  const auto wrong_size = Rk4Integrator().integrate(sys, 0.0, Vec::Ones(3), {1.0});
  EXPECT_EQ(wrong_size.status, IntegratorStatus::InvalidInput);
}

}  // namespace
}  // namespace flexplan
