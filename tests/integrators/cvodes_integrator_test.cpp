// Tests of CvodesIntegrator against analytic solutions and of its failure reporting.
#include "integrators/cvodes_integrator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <functional>
#include <iomanip>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace flexplan {
namespace {

using ::testing::HasSubstr;
using Vec = Eigen::VectorXd;
using ConstRef = const Eigen::Ref<const Eigen::VectorXd>&;

// An OdeSystem from lambdas, counting its calls; a Jacobian lambda makes hasJacobian() true.
class FunctionSystem : public OdeSystem {
 public:
  using Rhs = std::function<void(double, ConstRef, Eigen::Ref<Vec>)>;
  using Jac = std::function<void(double, ConstRef, Eigen::Ref<Eigen::MatrixXd>)>;
  FunctionSystem(int n, Rhs f, Jac jac = {}) : n_(n), f_(std::move(f)), jac_(std::move(jac)) {}

  int size() const override { return n_; }
  void rhs(double t, ConstRef y, Eigen::Ref<Vec> ydot) override {
    ++rhs_calls;
    f_(t, y, ydot);
  }
  bool hasJacobian() const override { return static_cast<bool>(jac_); }
  void jacobian(double t, ConstRef y, ConstRef /*fy*/, Eigen::Ref<Eigen::MatrixXd> J) override {
    ++jacobian_calls;
    jac_(t, y, J);
  }

  long rhs_calls = 0;
  long jacobian_calls = 0;

 private:
  int n_;
  Rhs f_;
  Jac jac_;
};

// y' = -k y, y(t) = y0 exp(-k t).
FunctionSystem decay(double k) {
  return FunctionSystem(1, [k](double, ConstRef y, Eigen::Ref<Vec> yd) { yd = -k * y; });
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = a + (b - a) * i / (n - 1);
  return t;
}

Vec vec(std::initializer_list<double> v) {
  Vec out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

IntegratorOptions tight() {
  IntegratorOptions o;
  o.rtol = 1e-8;
  o.atol = 1e-12;
  return o;
}

// ---- Accuracy -------------------------------------------------------------------------------

TEST(CvodesIntegrator, ExponentialDecayMatchesExactSolutionAtSampleTimes) {
  auto sys = decay(0.7);
  const IntegratorOptions opt = tight();
  const auto samples = linspace(0.0, 5.0, 11);
  const auto r = CvodesIntegrator(opt).integrate(sys, 0.0, vec({2.0}), samples);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.flag, 0);
  EXPECT_EQ(r.flag_name, "CV_SUCCESS");
  EXPECT_TRUE(r.message.empty());
  ASSERT_EQ(r.times, samples);
  ASSERT_EQ(r.states.rows(), 1);
  ASSERT_EQ(r.states.cols(), 11);
  EXPECT_EQ(r.states(0, 0), 2.0);  // the t0 sample is y0 itself
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double exact = 2.0 * std::exp(-0.7 * samples[k]);
    // Global error stays within a modest multiple of the local tolerance rtol |y| + atol
    // (about 9x here with SUNDIALS 6.4.1; the margin absorbs step-selection differences).
    EXPECT_NEAR(r.states(0, static_cast<Eigen::Index>(k)), exact,
                50.0 * (opt.rtol * std::abs(exact) + opt.atol))
        << "t = " << samples[k];
  }
  EXPECT_DOUBLE_EQ(r.t_reached, 5.0);
  EXPECT_GT(r.stats.steps, 0);
  EXPECT_GE(r.stats.rhs_evaluations, r.stats.steps);
  EXPECT_EQ(r.stats.rhs_evaluations, sys.rhs_calls);  // DQ Jacobian calls included
  EXPECT_GE(r.stats.nonlinear_iterations, r.stats.steps);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(CvodesIntegrator, HarmonicOscillatorKeepsEnergyAndPhaseOverTenPeriods) {
  const double w = 2.0 * std::numbers::pi;  // period 1
  FunctionSystem sys(2, [w](double, ConstRef y, Eigen::Ref<Vec> yd) {
    yd[0] = y[1];
    yd[1] = -w * w * y[0];
  });
  IntegratorOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  const auto samples = linspace(0.0, 10.0, 41);
  const auto r = CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0, 0.0}), samples);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.times.size(), samples.size());
  const double e0 = 0.5 * w * w;  // 1/2 v^2 + 1/2 w^2 x^2 at x = 1, v = 0
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = samples[k];
    const auto y = r.states.col(static_cast<Eigen::Index>(k));
    EXPECT_NEAR(y[0], std::cos(w * t), 1e-6) << "phase at t = " << t;
    EXPECT_NEAR(y[1], -w * std::sin(w * t), 1e-5) << "phase at t = " << t;
    const double e = 0.5 * y[1] * y[1] + 0.5 * w * w * y[0] * y[0];
    EXPECT_NEAR(e / e0, 1.0, 1e-6) << "energy at t = " << t;
  }
}

// y' = A y with A = V diag(-1, -1e4) V^-1, V = [1 1; 1 -1]; y0 = (1, 0) gives
// y = ((e1 + e2) / 2, (e1 - e2) / 2) with e1 = exp(-t), e2 = exp(-1e4 t).
constexpr double kFast = -1e4;
Eigen::Matrix2d stiffMatrix() {
  Eigen::Matrix2d A;
  A << -1.0 + kFast, -1.0 - kFast, -1.0 - kFast, -1.0 + kFast;
  return 0.5 * A;
}
FunctionSystem stiffLinear(bool analytic_jacobian) {
  const Eigen::Matrix2d A = stiffMatrix();
  FunctionSystem::Jac jac;
  if (analytic_jacobian) jac = [A](double, ConstRef, Eigen::Ref<Eigen::MatrixXd> J) { J = A; };
  return FunctionSystem(
      2, [A](double, ConstRef y, Eigen::Ref<Vec> yd) { yd = A * y; }, jac);
}
Vec stiffExact(double t) {
  const double e1 = std::exp(-t), e2 = std::exp(kFast * t);
  return vec({0.5 * (e1 + e2), 0.5 * (e1 - e2)});
}

TEST(CvodesIntegrator, StiffLinearSystemNeedsFewStepsAndMatchesAnalytic) {
  auto sys = stiffLinear(false);
  const auto samples = std::vector<double>{0.0, 1e-4, 1e-3, 0.01, 0.1, 1.0, 5.0, 10.0};
  const auto r = CvodesIntegrator(tight()).integrate(sys, 0.0, vec({1.0, 0.0}), samples);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.times.size(), samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Vec exact = stiffExact(samples[k]);
    const Vec got = r.states.col(static_cast<Eigen::Index>(k));
    EXPECT_LT((got - exact).lpNorm<Eigen::Infinity>(), 1e-6) << "t = " << samples[k];
  }
  // An explicit method would need ~ 10 / 2.8e-4 = 36000 steps for stability alone.
  EXPECT_LT(r.stats.steps, 1000);
  EXPECT_GT(r.stats.jacobian_evaluations, 0);  // the DQ Jacobian counts too
  EXPECT_EQ(sys.jacobian_calls, 0);            // no analytic Jacobian was advertised
  // Each DQ Jacobian costs n = 2 extra rhs calls, and they are included in the count.
  EXPECT_GE(r.stats.rhs_evaluations, r.stats.steps + 2 * r.stats.jacobian_evaluations);
}

TEST(CvodesIntegrator, AnalyticJacobianGivesSameAnswerAsDifferenceQuotients) {
  auto dq_sys = stiffLinear(false);
  auto an_sys = stiffLinear(true);
  const auto samples = linspace(0.0, 2.0, 9);
  const CvodesIntegrator integrator(tight());
  const auto dq = integrator.integrate(dq_sys, 0.0, vec({1.0, 0.0}), samples);
  const auto an = integrator.integrate(an_sys, 0.0, vec({1.0, 0.0}), samples);
  ASSERT_TRUE(dq.ok()) << dq.message;
  ASSERT_TRUE(an.ok()) << an.message;
  EXPECT_LT((dq.states - an.states).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_GT(an.stats.jacobian_evaluations, 0);
  EXPECT_EQ(an.stats.jacobian_evaluations, an_sys.jacobian_calls);
  EXPECT_EQ(an.stats.rhs_evaluations, an_sys.rhs_calls);
}

TEST(CvodesIntegrator, UseSystemJacobianFalseFallsBackToDifferenceQuotients) {
  auto sys = stiffLinear(true);
  IntegratorOptions opt = tight();
  opt.use_system_jacobian = false;
  const auto r = CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0, 0.0}), linspace(0.0, 2.0, 9));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.stats.jacobian_evaluations, 0);
  EXPECT_EQ(sys.jacobian_calls, 0);
}

// Decays y_i' = -y_i starting at 1e-9, far below atol 1e-6: unscaled they are accepted at any
// error below atol (a few steps, large errors); with factors 1e-9 (atol 1e-15, below rtol |y|)
// they are integrated to the relative accuracy rtol asks for. Sensitivities take the same factors.
class ScaledDecay final : public OdeSystem {
 public:
  explicit ScaledDecay(Vec w) : w_(std::move(w)) {}
  int size() const override { return 2; }
  void rhs(double, ConstRef y, Eigen::Ref<Vec> yd) override { yd = -y; }
  bool hasToleranceScales() const override { return w_.size() > 0; }
  void toleranceScales(Eigen::Ref<Vec> w) const override { w = w_; }
  int numSensitivityParameters() const override { return 1; }
  bool hasSensitivityRhs() const override { return true; }
  void sensitivityRhs(double, ConstRef, ConstRef, const Eigen::Ref<const Eigen::MatrixXd>& S,
                      Eigen::Ref<Eigen::MatrixXd> Sdot) override {
    Sdot = -S;
  }

 private:
  Vec w_;
};

TEST(CvodesIntegrator, ToleranceScalesHoldSmallComponentsToTheirOwnSize) {
  IntegratorOptions opt;
  opt.rtol = 1e-4;
  opt.atol = 1e-6;
  const Vec y0 = vec({1e-9, 1e-9});
  const auto samples = linspace(0.0, 3.0, 7);
  auto relative_error = [&](const IntegrationResult& r) {
    const double exact = 1e-9 * std::exp(-3.0);
    return std::abs(r.states(1, 6) - exact) / exact;
  };
  ScaledDecay unscaled(Vec{}), scaled(vec({1e-9, 1e-9}));
  const auto a = CvodesIntegrator(opt).integrate(unscaled, 0.0, y0, samples);
  const auto b = CvodesIntegrator(opt).integrate(scaled, 0.0, y0, samples);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_LT(relative_error(b), 5e-3);
  EXPECT_GT(relative_error(a), 10.0 * relative_error(b));
  EXPECT_GT(b.stats.steps, 2 * a.stats.steps);
  // The sensitivity columns get the same factors: S(0) = (0, 1e-9) decays like y.
  Eigen::MatrixXd S0(2, 1);
  S0 << 1e-9, 1e-9;
  const auto s = CvodesIntegrator(opt).integrateWithSensitivities(scaled, 0.0, y0, S0, samples, {});
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_NEAR(s.sensitivities[6](1, 0), 1e-9 * std::exp(-3.0), 5e-3 * 1e-9 * std::exp(-3.0));
}

TEST(CvodesIntegrator, NonPositiveToleranceScaleIsInvalidInput) {
  ScaledDecay bad(vec({1.0, 0.0}));
  const auto r = CvodesIntegrator().integrate(bad, 0.0, vec({1.0, 1.0}), linspace(0.0, 1.0, 3));
  EXPECT_EQ(r.status, IntegratorStatus::InvalidInput);
  EXPECT_NE(r.message.find("toleranceScales()[1]"), std::string::npos) << r.message;
}

// Robertson's chemical kinetics, the classic stiff test, with its analytic Jacobian. The t = 40
// values are the standard published reference (0.7158270687, 9.185534765e-6, 0.2841637457);
// the t = 0.4 values come from an rtol = 1e-10 run and agree with the usual 5-digit tables.
TEST(CvodesIntegrator, RobertsonWithAnalyticJacobianMatchesReference) {
  FunctionSystem sys(
      3,
      [](double, ConstRef y, Eigen::Ref<Vec> yd) {
        yd[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        yd[2] = 3e7 * y[1] * y[1];
        yd[1] = -yd[0] - yd[2];
      },
      [](double, ConstRef y, Eigen::Ref<Eigen::MatrixXd> J) {
        J << -0.04, 1e4 * y[2], 1e4 * y[1],                       //
            0.04, -1e4 * y[2] - 6e7 * y[1], -1e4 * y[1],          //
            0.0, 6e7 * y[1], 0.0;
      });
  IntegratorOptions opt;
  opt.rtol = 1e-6;
  opt.atol = 1e-12;
  const auto r = CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0, 0.0, 0.0}), {0.4, 40.0});
  ASSERT_TRUE(r.ok()) << r.message;
  const Eigen::Matrix<double, 3, 2> ref{{9.851721139e-01, 7.158270687e-01},
                                        {3.386395379e-05, 9.185534765e-06},
                                        {1.479402218e-02, 2.841637457e-01}};
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(r.states(i, k), ref(i, k), 2e-5 * std::abs(ref(i, k))) << i << "," << k;
    }
    EXPECT_NEAR(r.states.col(k).sum(), 1.0, 1e-6);  // mass is conserved
  }
  EXPECT_LT(r.stats.steps, 1000);
  EXPECT_GT(r.stats.jacobian_evaluations, 0);
}

TEST(CvodesIntegrator, RepeatedAndInitialSamplesRecordTheSameState) {
  auto sys = decay(1.0);
  const auto r = CvodesIntegrator(tight()).integrate(sys, 1.0, vec({3.0}), {1.0, 1.0, 2.0, 2.0});
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.states.cols(), 4);
  EXPECT_EQ(r.states(0, 0), 3.0);
  EXPECT_EQ(r.states(0, 1), 3.0);
  EXPECT_EQ(r.states(0, 2), r.states(0, 3));
  EXPECT_NEAR(r.states(0, 2), 3.0 * std::exp(-1.0), 1e-7);
}

TEST(CvodesIntegrator, NoSamplesIsAnEmptySuccess) {
  auto sys = decay(1.0);
  const auto r = CvodesIntegrator().integrate(sys, 0.0, vec({1.0}), {});
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.times.empty());
  EXPECT_EQ(r.states.rows(), 1);
  EXPECT_EQ(r.states.cols(), 0);
}

// ---- User-callback failures -----------------------------------------------------------------

TEST(CvodesIntegrator, ThrowingRhsIsReportedAndKeepsThePrefix) {
  FunctionSystem sys(1, [](double t, ConstRef y, Eigen::Ref<Vec> yd) {
    if (t > 4.5) throw std::runtime_error("model exploded: link 3 length negative");
    yd = -y;
  });
  IntegratorOptions opt = tight();
  opt.max_step = 0.1;  // so samples 1..4 are surely completed before the rhs is asked past 4.5
  const auto samples = linspace(1.0, 10.0, 10);
  IntegrationResult r;
  ASSERT_NO_THROW(r = CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0}), samples));
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("model exploded: link 3 length negative"));
  EXPECT_THAT(r.message, HasSubstr("rhs threw at t = "));
  EXPECT_LT(r.flag, 0);
  EXPECT_THAT(r.flag_name, HasSubstr("CV_"));
  ASSERT_GE(r.times.size(), 4u);
  ASSERT_LT(r.times.size(), samples.size());
  EXPECT_EQ(r.states.cols(), static_cast<Eigen::Index>(r.times.size()));
  for (std::size_t k = 0; k < r.times.size(); ++k) {
    EXPECT_EQ(r.times[k], samples[k]);
    EXPECT_NEAR(r.states(0, static_cast<Eigen::Index>(k)), std::exp(-samples[k]), 1e-6);
  }
  EXPECT_GE(r.t_reached, r.times.back());
  EXPECT_LT(r.t_reached, 4.6);
}

TEST(CvodesIntegrator, RhsThrowingAtOnceKeepsOnlyTheInitialSample) {
  FunctionSystem sys(1, [](double, ConstRef, Eigen::Ref<Vec>) { throw std::logic_error("nope"); });
  const auto r = CvodesIntegrator().integrate(sys, 0.0, vec({1.0}), {0.0, 1.0});
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("nope"));
  EXPECT_EQ(r.times, std::vector<double>{0.0});
  EXPECT_EQ(r.states.cols(), 1);
  EXPECT_EQ(r.states(0, 0), 1.0);
}

TEST(CvodesIntegrator, NonExceptionThrowIsReportedToo) {
  FunctionSystem sys(1, [](double, ConstRef, Eigen::Ref<Vec>) { throw 42; });
  const auto r = CvodesIntegrator().integrate(sys, 0.0, vec({1.0}), {1.0});
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("unknown exception"));
}

TEST(CvodesIntegrator, NanRhsIsAnRhsFailureNamingTheComponent) {
  FunctionSystem sys(3, [](double t, ConstRef y, Eigen::Ref<Vec> yd) {
    yd = -y;
    if (t > 1.0) yd[1] = std::numeric_limits<double>::quiet_NaN();
  });
  const auto r = CvodesIntegrator().integrate(sys, 0.0, vec({1.0, 1.0, 1.0}), {0.5, 1.0, 2.0});
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("ydot[1] = nan"));
  EXPECT_THAT(r.message, HasSubstr("at t = 1."));
  EXPECT_GE(r.times.size(), 1u);
  EXPECT_LT(r.times.size(), 3u);
}

TEST(CvodesIntegrator, InfRhsIsAnRhsFailureToo) {
  FunctionSystem sys(2, [](double, ConstRef, Eigen::Ref<Vec> yd) {
    yd << 0.0, std::numeric_limits<double>::infinity();
  });
  const auto r = CvodesIntegrator().integrate(sys, 0.0, vec({1.0, 1.0}), {1.0});
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("ydot[1] = inf"));
}

TEST(CvodesIntegrator, ThrowingJacobianIsReportedAsCallbackFailure) {
  FunctionSystem sys(
      1, [](double, ConstRef y, Eigen::Ref<Vec> yd) { yd = -1e3 * y; },
      [](double, ConstRef, Eigen::Ref<Eigen::MatrixXd>) {
        throw std::runtime_error("jacobian not available here");
      });
  const auto r = CvodesIntegrator().integrate(sys, 0.0, vec({1.0}), {1.0});
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("jacobian threw"));
  EXPECT_THAT(r.message, HasSubstr("jacobian not available here"));
}

TEST(CvodesIntegrator, NanJacobianNamesTheEntry) {
  FunctionSystem sys(
      2, [](double, ConstRef y, Eigen::Ref<Vec> yd) { yd = -1e3 * y; },
      [](double, ConstRef, Eigen::Ref<Eigen::MatrixXd> J) {
        J.setIdentity();
        J *= -1e3;
        J(1, 0) = std::numeric_limits<double>::quiet_NaN();
      });
  const auto r = CvodesIntegrator().integrate(sys, 0.0, vec({1.0, 1.0}), {1.0});
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("J(1,0) = nan"));
}

// ---- CVODES failures --------------------------------------------------------------------------

TEST(CvodesIntegrator, TooFewMaxStepsIsTooMuchWorkWithSundialsMessage) {
  auto sys = decay(1.0);
  IntegratorOptions opt = tight();
  opt.max_steps = 10;
  ::testing::internal::CaptureStderr();
  const auto r = CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0}), {0.0, 1000.0});
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.status, IntegratorStatus::TooMuchWork);
  EXPECT_EQ(r.flag, -1);  // CV_TOO_MUCH_WORK
  EXPECT_EQ(r.flag_name, "CV_TOO_MUCH_WORK");
  EXPECT_THAT(r.message, HasSubstr("mxstep"));  // SUNDIALS' own text
  EXPECT_THAT(r.message, HasSubstr("at t = "));
  EXPECT_THAT(r.message, HasSubstr("1000"));
  EXPECT_EQ(r.times, std::vector<double>{0.0});
  EXPECT_GT(r.t_reached, 0.0);
  EXPECT_LT(r.t_reached, 1000.0);
  EXPECT_EQ(r.stats.steps, 10);
  EXPECT_TRUE(printed.empty()) << "CVODES printed: " << printed;
}

TEST(CvodesIntegrator, MaxStepsCountsPerSampleInterval) {
  auto sys = decay(1.0);
  IntegratorOptions opt;
  opt.max_steps = 50;
  opt.max_step = 0.1;  // 1 time unit needs >= 10 steps; 100 units in one call would need 1000
  const auto r = CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0}), linspace(1.0, 100.0, 100));
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_GE(r.stats.steps, 1000);
}

TEST(CvodesIntegrator, AbsurdTolerancesAreToleranceTooSmall) {
  auto sys = decay(1.0);
  IntegratorOptions opt;
  opt.rtol = 1e-30;
  opt.atol = 1e-300;
  const auto r = CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0}), {1.0});
  EXPECT_EQ(r.status, IntegratorStatus::ToleranceTooSmall) << r.message;
  EXPECT_EQ(r.flag_name, "CV_TOO_MUCH_ACC");
}

// ---- Input validation -------------------------------------------------------------------------

TEST(IntegratorOptions, DefaultsAreValid) { EXPECT_NO_THROW(IntegratorOptions{}.validate()); }

TEST(IntegratorOptions, EachBadFieldIsRejectedByName) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<std::string, std::function<void(IntegratorOptions&)>>> cases = {
      {"rtol", [](auto& o) { o.rtol = 0.0; }},       {"rtol", [&](auto& o) { o.rtol = nan; }},
      {"atol", [](auto& o) { o.atol = -1e-9; }},     {"atol", [&](auto& o) { o.atol = inf; }},
      {"max_steps", [](auto& o) { o.max_steps = 0; }},
      {"max_step", [](auto& o) { o.max_step = -1.0; }},
      {"initial_step", [](auto& o) { o.initial_step = -0.5; }},
      {"initial_step", [&](auto& o) { o.initial_step = nan; }}};
  for (const auto& [field, spoil] : cases) {
    IntegratorOptions o;
    spoil(o);
    try {
      CvodesIntegrator integrator(o);
      ADD_FAILURE() << field << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("IntegratorOptions." + field + ":"));
      EXPECT_THAT(e.what(), HasSubstr("expected"));
      EXPECT_THAT(e.what(), HasSubstr("got"));
    }
  }
}

TEST(IntegratorOptions, MessageShowsTheActualValue) {
  IntegratorOptions o;
  o.rtol = -0.25;
  EXPECT_THAT([&] { o.validate(); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("got -0.25")));
}

TEST(CvodesIntegrator, DecreasingSampleTimesAreInvalidInput) {
  auto sys = decay(1.0);
  const auto r = CvodesIntegrator().integrate(sys, 0.0, vec({1.0}), {0.5, 1.0, 0.75});
  EXPECT_EQ(r.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r.message, HasSubstr("sample_times[2] = 0.75"));
  EXPECT_THAT(r.message, HasSubstr("non-decreasing"));
  EXPECT_TRUE(r.times.empty());
  EXPECT_EQ(sys.rhs_calls, 0);
}

TEST(CvodesIntegrator, SampleBeforeT0IsInvalidInput) {
  auto sys = decay(1.0);
  const auto r = CvodesIntegrator().integrate(sys, 1.0, vec({1.0}), {0.5});
  EXPECT_EQ(r.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r.message, HasSubstr("before t0"));
}

TEST(CvodesIntegrator, BadStateOrTimesAreInvalidInput) {
  auto sys = decay(1.0);
  const CvodesIntegrator integrator;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(integrator.integrate(sys, 0.0, vec({1.0, 2.0}), {1.0}).message,
              HasSubstr("y0 has 2 entries"));
  EXPECT_THAT(integrator.integrate(sys, 0.0, vec({nan}), {1.0}).message, HasSubstr("y0[0]"));
  EXPECT_THAT(integrator.integrate(sys, nan, vec({1.0}), {1.0}).message, HasSubstr("t0"));
  EXPECT_THAT(integrator.integrate(sys, 0.0, vec({1.0}), {nan}).message,
              HasSubstr("not finite"));
  FunctionSystem empty(0, [](double, ConstRef, Eigen::Ref<Vec>) {});
  const auto r = integrator.integrate(empty, 0.0, Vec(), {1.0});
  EXPECT_EQ(r.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r.message, HasSubstr("size()"));
}

TEST(IntegratorStatus, ToStringNamesEveryStatus) {
  EXPECT_STREQ(toString(IntegratorStatus::Success), "Success");
  EXPECT_STREQ(toString(IntegratorStatus::TooMuchWork), "TooMuchWork");
  EXPECT_STREQ(toString(IntegratorStatus::ToleranceTooSmall), "ToleranceTooSmall");
  EXPECT_STREQ(toString(IntegratorStatus::ErrorTestFailure), "ErrorTestFailure");
  EXPECT_STREQ(toString(IntegratorStatus::ConvergenceFailure), "ConvergenceFailure");
  EXPECT_STREQ(toString(IntegratorStatus::RhsFailure), "RhsFailure");
  EXPECT_STREQ(toString(IntegratorStatus::SetupFailure), "SetupFailure");
  EXPECT_STREQ(toString(IntegratorStatus::InvalidInput), "InvalidInput");
}

// ---- Forward sensitivities ----------------------------------------------------------------------

using Mat = Eigen::MatrixXd;
using ConstMatRef = const Eigen::Ref<const Mat>&;

// An OdeSystem with Ns = p.size() parameters: sensitivityParameters() exposes p (unless hidden),
// an exact sensitivity rhs is advertised when one is given; counts its calls.
class ParamSystem : public OdeSystem {
 public:
  using P = std::vector<double>;
  using Rhs = std::function<void(const P&, double, ConstRef, Eigen::Ref<Vec>)>;
  using SensRhs = std::function<void(const P&, double, ConstRef, ConstRef, ConstMatRef,
                                     Eigen::Ref<Mat>)>;
  ParamSystem(int n, P parameters, Rhs f, SensRhs fs = {})
      : p(std::move(parameters)), n_(n), f_(std::move(f)), fs_(std::move(fs)) {}

  int size() const override { return n_; }
  void rhs(double t, ConstRef y, Eigen::Ref<Vec> ydot) override {
    ++rhs_calls;
    f_(p, t, y, ydot);
  }
  int numSensitivityParameters() const override { return static_cast<int>(p.size()); }
  bool hasSensitivityRhs() const override { return static_cast<bool>(fs_); }
  void sensitivityRhs(double t, ConstRef y, ConstRef ydot, ConstMatRef S,
                      Eigen::Ref<Mat> Sdot) override {
    ++sensitivity_calls;
    fs_(p, t, y, ydot, S, Sdot);
  }
  double* sensitivityParameters() override { return expose_parameters ? p.data() : nullptr; }

  P p;
  bool expose_parameters = true;
  long rhs_calls = 0;
  long sensitivity_calls = 0;

 private:
  int n_;
  Rhs f_;
  SensRhs fs_;
};

// y' = -a y, p = (a): S = dy/da obeys S' = -a S - y, so S = -t y0 exp(-a t) from S0 = 0.
ParamSystem decayInRate(double a) {
  return ParamSystem(
      1, {a}, [](const auto& p, double, ConstRef y, Eigen::Ref<Vec> yd) { yd = -p[0] * y; },
      [](const auto& p, double, ConstRef y, ConstRef, ConstMatRef S, Eigen::Ref<Mat> Sd) {
        Sd = -p[0] * S;
        Sd(0, 0) -= y[0];
      });
}

// Damped oscillator x'' + 2 zeta w x' + w^2 x = 0, y = (x, v), p = (w, zeta, x0): x0 enters only
// through y0 = (x0, v0), so its column of df/dp is zero and of S0 is (1, 0).
constexpr double kV0 = 0.5;
ParamSystem oscillator(double w, double zeta, double x0) {
  return ParamSystem(
      2, {w, zeta, x0},
      [](const auto& p, double, ConstRef y, Eigen::Ref<Vec> yd) {
        yd[0] = y[1];
        yd[1] = -2.0 * p[1] * p[0] * y[1] - p[0] * p[0] * y[0];
      },
      [](const auto& p, double, ConstRef y, ConstRef, ConstMatRef S, Eigen::Ref<Mat> Sd) {
        const double om = p[0], ze = p[1];
        const Eigen::Matrix2d J{{0.0, 1.0}, {-om * om, -2.0 * ze * om}};
        Sd.noalias() = J * S;
        Sd(1, 0) += -2.0 * ze * y[1] - 2.0 * om * y[0];  // df/dw
        Sd(1, 1) += -2.0 * om * y[1];                    // df/dzeta
      });
}
Mat oscillatorS0() { return Mat{{0.0, 0.0, 1.0}, {0.0, 0.0, 0.0}}; }

// The underdamped closed form (x, v)(t; w, zeta, x0), generic so that complex-step
// differentiation gives its parameter derivatives to machine precision.
template <class T>
std::array<T, 2> oscillatorExact(double t, T w, T zeta, T x0) {
  const T sigma = zeta * w, wd = w * std::sqrt(1.0 - zeta * zeta);
  const T a = x0, b = (kV0 + sigma * x0) / wd;
  const T e = std::exp(-sigma * t), c = std::cos(wd * t), s = std::sin(wd * t);
  return {e * (a * c + b * s), e * ((-sigma * a + wd * b) * c + (-sigma * b - wd * a) * s)};
}

// The 2 x 3 matrix d(x, v)/d(w, zeta, x0) at t, by complex steps.
Mat oscillatorExactS(double t, double w, double zeta, double x0) {
  using C = std::complex<double>;
  constexpr double h = 1e-30;
  const std::array<std::array<C, 2>, 3> perturbed = {
      oscillatorExact<C>(t, {w, h}, zeta, x0), oscillatorExact<C>(t, w, {zeta, h}, x0),
      oscillatorExact<C>(t, w, zeta, {x0, h})};
  Mat S(2, 3);
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 2; ++i) S(i, j) = perturbed[j][i].imag() / h;
  }
  return S;
}

// 3 significant digits, for RecordProperty (std::to_string would print 1e-8 as 0.000000).
std::string sci(double v) {
  std::ostringstream os;
  os << std::setprecision(3) << v;
  return os.str();
}

// max_k max_i |S_k(i,j) - ref_k(i,j)| / max_k max_i |ref_k(i,j)|, the worst over columns j.
double relativeError(const std::vector<Mat>& S, const std::vector<Mat>& ref) {
  double worst = 0.0;
  for (Eigen::Index j = 0; j < ref.front().cols(); ++j) {
    double err = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < ref.size(); ++k) {
      err = std::max(err, (S[k].col(j) - ref[k].col(j)).lpNorm<Eigen::Infinity>());
      scale = std::max(scale, ref[k].col(j).lpNorm<Eigen::Infinity>());
    }
    worst = std::max(worst, err / scale);
  }
  return worst;
}

IntegratorOptions sensitivityTolerances() {
  IntegratorOptions o;
  o.rtol = 1e-8;  // CVODES' DQ sensitivity rhs degrades at 1e-10 and below
  o.atol = 1e-10;
  return o;
}

SensitivityOptions sensitivityOptions(SensitivityMethod method, SensitivityRhs rhs,
                                      bool error_control = true) {
  SensitivityOptions o;
  o.method = method;
  o.rhs = rhs;
  o.error_control = error_control;
  return o;
}

struct SensitivityCase {
  SensitivityMethod method;
  SensitivityRhs rhs;
  bool error_control;
};

void PrintTo(const SensitivityCase& c, std::ostream* os) {
  *os << (c.method == SensitivityMethod::Simultaneous ? "Simultaneous" : "Staggered") << "/"
      << (c.rhs == SensitivityRhs::Exact ? "Exact" : "DifferenceQuotient") << "/"
      << (c.error_control ? "error control" : "no error control");
}

std::string caseName(const ::testing::TestParamInfo<SensitivityCase>& info) {
  const SensitivityCase& c = info.param;
  return std::string(c.method == SensitivityMethod::Simultaneous ? "Simultaneous" : "Staggered") +
         (c.rhs == SensitivityRhs::Exact ? "Exact" : "DifferenceQuotient") +
         (c.error_control ? "WithErrorControl" : "WithoutErrorControl");
}

class SensitivityAccuracy : public ::testing::TestWithParam<SensitivityCase> {
 protected:
  SensitivityOptions options() const {
    return sensitivityOptions(GetParam().method, GetParam().rhs, GetParam().error_control);
  }
  // rtol 1e-8. Measured worst relative errors: 5.5e-8 (decay) and 4.2e-7 (oscillator, whose
  // dS/dw grows secularly) with error control, 3.7e-7 and 5.3e-7 without. Here S is as smooth
  // as y, so y's steps serve S too; SensitivityErrorControlDrivesTheSteps... shows the opposite.
  double bound() const { return GetParam().error_control ? 2e-6 : 5e-6; }
};

TEST_P(SensitivityAccuracy, DecayRateSensitivityMatchesClosedForm) {
  const double a = 0.7, y0 = 2.0;
  auto sys = decayInRate(a);
  const auto samples = linspace(0.0, 5.0, 11);
  const auto r = CvodesIntegrator(sensitivityTolerances())
                     .integrateWithSensitivities(sys, 0.0, vec({y0}), Mat::Zero(1, 1), samples,
                                                 options());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.sensitivities.size(), samples.size());
  std::vector<Mat> ref;
  for (double t : samples) ref.push_back(Mat::Constant(1, 1, -t * y0 * std::exp(-a * t)));
  const double err = relativeError(r.sensitivities, ref);
  EXPECT_LT(err, bound());
  RecordProperty("relative_error", sci(err));
  EXPECT_EQ(sys.p[0], a);  // the DQ perturbations were undone
}

TEST_P(SensitivityAccuracy, OscillatorSensitivitiesMatchClosedFormIncludingInitialCondition) {
  const double w = 2.0 * std::numbers::pi, zeta = 0.1, x0 = 1.0;
  auto sys = oscillator(w, zeta, x0);
  const auto samples = linspace(0.0, 3.0, 31);
  const auto r = CvodesIntegrator(sensitivityTolerances())
                     .integrateWithSensitivities(sys, 0.0, vec({x0, kV0}), oscillatorS0(),
                                                 samples, options());
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.sensitivities.size(), samples.size());
  std::vector<Mat> ref;
  for (double t : samples) ref.push_back(oscillatorExactS(t, w, zeta, x0));
  EXPECT_EQ(r.sensitivities[0], oscillatorS0());  // the t0 sample is S0 itself
  const double err = relativeError(r.sensitivities, ref);
  EXPECT_LT(err, bound());
  RecordProperty("relative_error", sci(err));
  for (std::size_t k = 0; k < samples.size(); ++k) {  // the states are unaffected
    const auto exact = oscillatorExact<double>(samples[k], w, zeta, x0);
    EXPECT_NEAR(r.states(0, static_cast<Eigen::Index>(k)), exact[0], 1e-6);
  }
  EXPECT_EQ(sys.p, (std::vector<double>{w, zeta, x0}));
}

INSTANTIATE_TEST_SUITE_P(
    CvodesIntegrator, SensitivityAccuracy,
    ::testing::Values(
        SensitivityCase{SensitivityMethod::Simultaneous, SensitivityRhs::Exact, true},
        SensitivityCase{SensitivityMethod::Staggered, SensitivityRhs::Exact, true},
        SensitivityCase{SensitivityMethod::Simultaneous, SensitivityRhs::DifferenceQuotient, true},
        SensitivityCase{SensitivityMethod::Staggered, SensitivityRhs::DifferenceQuotient, true},
        SensitivityCase{SensitivityMethod::Simultaneous, SensitivityRhs::Exact, false},
        SensitivityCase{SensitivityMethod::Staggered, SensitivityRhs::Exact, false},
        SensitivityCase{SensitivityMethod::Simultaneous, SensitivityRhs::DifferenceQuotient, false},
        SensitivityCase{SensitivityMethod::Staggered, SensitivityRhs::DifferenceQuotient, false}),
    caseName);

// A nonlinear system without closed form: the damped pendulum th'' = -k sin th - c th',
// p = (k, c), against central differences of integrate() at tight tolerances.
TEST(CvodesIntegrator, PendulumSensitivitiesMatchCentralDifferencesOfIntegrate) {
  auto pendulum = [](double k, double c) {
    return ParamSystem(
        2, {k, c},
        [](const auto& p, double, ConstRef y, Eigen::Ref<Vec> yd) {
          yd[0] = y[1];
          yd[1] = -p[0] * std::sin(y[0]) - p[1] * y[1];
        },
        [](const auto& p, double, ConstRef y, ConstRef, ConstMatRef S, Eigen::Ref<Mat> Sd) {
          const Eigen::Matrix2d J{{0.0, 1.0}, {-p[0] * std::cos(y[0]), -p[1]}};
          Sd.noalias() = J * S;
          Sd(1, 0) -= std::sin(y[0]);
          Sd(1, 1) -= y[1];
        });
  };
  const double k = 9.81, c = 0.3, h = 1e-4;
  const Vec y0 = vec({2.5, 0.0});  // a large swing, far from the linear regime
  const auto samples = linspace(0.0, 4.0, 9);
  IntegratorOptions opt;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  const CvodesIntegrator integrator(opt);
  auto sys = pendulum(k, c);
  const auto r = integrator.integrateWithSensitivities(
      sys, 0.0, y0, Mat::Zero(2, 2), samples,
      sensitivityOptions(SensitivityMethod::Staggered, SensitivityRhs::Exact));
  ASSERT_TRUE(r.ok()) << r.message;
  std::vector<Mat> fd(samples.size(), Mat(2, 2));
  for (int j = 0; j < 2; ++j) {
    auto plus = pendulum(j == 0 ? k + h : k, j == 1 ? c + h : c);
    auto minus = pendulum(j == 0 ? k - h : k, j == 1 ? c - h : c);
    const auto rp = integrator.integrate(plus, 0.0, y0, samples);
    const auto rm = integrator.integrate(minus, 0.0, y0, samples);
    ASSERT_TRUE(rp.ok() && rm.ok());
    for (std::size_t s = 0; s < samples.size(); ++s) {
      const auto col = static_cast<Eigen::Index>(s);
      fd[s].col(j) = (rp.states.col(col) - rm.states.col(col)) / (2.0 * h);
    }
  }
  const double err = relativeError(r.sensitivities, fd);
  // Measured 3.6e-7 at h = 1e-4, dominated by the differences' own error: ~6 h^2 truncation
  // plus ~7e-11 / h from differencing two adaptive runs (h = 1e-3: 6e-6, 3e-5: 2.4e-6).
  EXPECT_LT(err, 2e-6);
  RecordProperty("relative_error", sci(err));
}

// For a linear system y' = A y, S0 = I w.r.t. y0 makes S(t) the transition matrix: y = S y0.
TEST(CvodesIntegrator, InitialConditionSensitivityOfLinearSystemIsTheTransitionMatrix) {
  const Eigen::Matrix2d A = stiffMatrix();
  ParamSystem sys(
      2, {1.0, 0.0}, [A](const auto&, double, ConstRef y, Eigen::Ref<Vec> yd) { yd = A * y; },
      [A](const auto&, double, ConstRef, ConstRef, ConstMatRef S, Eigen::Ref<Mat> Sd) {
        Sd.noalias() = A * S;
      });
  const Vec y0 = vec({1.0, 0.0});
  const auto samples = std::vector<double>{0.0, 1e-4, 1e-3, 0.1, 1.0, 5.0};
  const auto sens = sensitivityOptions(SensitivityMethod::Simultaneous, SensitivityRhs::Exact);
  const auto r = CvodesIntegrator(sensitivityTolerances())
                     .integrateWithSensitivities(sys, 0.0, y0, Mat::Identity(2, 2), samples, sens);
  ASSERT_TRUE(r.ok()) << r.message;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Vec exact = stiffExact(samples[k]);
    EXPECT_LT((r.sensitivities[k] * y0 - exact).lpNorm<Eigen::Infinity>(), 1e-6);
    // The symmetric A makes the transition matrix symmetric too.
    EXPECT_NEAR(r.sensitivities[k](0, 1), r.sensitivities[k](1, 0), 1e-6);
  }
  // Simultaneous: one corrector for (y, S), counted in the state counters only.
  EXPECT_GT(r.stats.sensitivity_rhs_evaluations, 0);
  EXPECT_EQ(r.stats.sensitivity_nonlinear_iterations, 0);
}

TEST(CvodesIntegrator, ExactAndDifferenceQuotientAgreeAndBothCount) {
  const double w = 2.0 * std::numbers::pi, zeta = 0.1, x0 = 1.0;
  const auto samples = linspace(0.0, 3.0, 31);
  const CvodesIntegrator integrator(sensitivityTolerances());
  auto exact_sys = oscillator(w, zeta, x0);
  auto dq_sys = oscillator(w, zeta, x0);
  const auto ex = integrator.integrateWithSensitivities(
      exact_sys, 0.0, vec({x0, kV0}), oscillatorS0(), samples,
      sensitivityOptions(SensitivityMethod::Staggered, SensitivityRhs::Exact));
  const auto dq = integrator.integrateWithSensitivities(
      dq_sys, 0.0, vec({x0, kV0}), oscillatorS0(), samples,
      sensitivityOptions(SensitivityMethod::Staggered, SensitivityRhs::DifferenceQuotient));
  ASSERT_TRUE(ex.ok()) << ex.message;
  ASSERT_TRUE(dq.ok()) << dq.message;
  EXPECT_LT(relativeError(dq.sensitivities, ex.sensitivities), 1e-6);

  EXPECT_GT(ex.stats.sensitivity_rhs_evaluations, 0);
  EXPECT_EQ(ex.stats.sensitivity_rhs_evaluations, exact_sys.sensitivity_calls);
  EXPECT_GT(ex.stats.sensitivity_nonlinear_iterations, 0);  // staggered: S has its own corrector
  EXPECT_EQ(ex.stats.rhs_evaluations, exact_sys.rhs_calls);
  // DQ: each sensitivity rhs costs 2 rhs calls per parameter, counted in rhs_evaluations.
  EXPECT_EQ(dq_sys.sensitivity_calls, 0);
  EXPECT_GT(dq.stats.sensitivity_rhs_evaluations, 0);
  EXPECT_EQ(dq.stats.rhs_evaluations, dq_sys.rhs_calls);
  EXPECT_GE(dq.stats.rhs_evaluations, 2 * 3 * dq.stats.sensitivity_rhs_evaluations);
  for (const auto* r : {&ex, &dq}) {
    RecordProperty(r == &ex ? "exact_cost" : "dq_cost",
                   "steps " + std::to_string(r->stats.steps) + " rhs " +
                       std::to_string(r->stats.rhs_evaluations) + " sensitivity_rhs " +
                       std::to_string(r->stats.sensitivity_rhs_evaluations));
  }
}

// y' = -y + p sin(50 t) at p = 0: y = exp(-t) is smooth, S = dy/dp oscillates fast, so only the
// error test on S can force short steps.
TEST(CvodesIntegrator, SensitivityErrorControlDrivesTheStepsAndCountsItsFailures) {
  constexpr double kW = 50.0;
  auto make = [] {
    return ParamSystem(
        1, {0.0},
        [](const auto& p, double t, ConstRef y, Eigen::Ref<Vec> yd) {
          yd[0] = -y[0] + p[0] * std::sin(kW * t);
        },
        [](const auto&, double t, ConstRef, ConstRef, ConstMatRef S, Eigen::Ref<Mat> Sd) {
          Sd(0, 0) = -S(0, 0) + std::sin(kW * t);
        });
  };
  const auto samples = linspace(0.0, 2.0, 21);
  const CvodesIntegrator integrator(sensitivityTolerances());
  auto on_sys = make();
  auto off_sys = make();
  const auto on = integrator.integrateWithSensitivities(
      on_sys, 0.0, vec({1.0}), Mat::Zero(1, 1), samples,
      sensitivityOptions(SensitivityMethod::Staggered, SensitivityRhs::Exact, true));
  const auto off = integrator.integrateWithSensitivities(
      off_sys, 0.0, vec({1.0}), Mat::Zero(1, 1), samples,
      sensitivityOptions(SensitivityMethod::Staggered, SensitivityRhs::Exact, false));
  ASSERT_TRUE(on.ok()) << on.message;
  ASSERT_TRUE(off.ok()) << off.message;
  EXPECT_GT(on.stats.steps, 2 * off.stats.steps);
  EXPECT_GT(on.stats.sensitivity_error_test_failures, 0);
  EXPECT_EQ(off.stats.sensitivity_error_test_failures, 0);
  double worst_on = 0.0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = samples[k];
    const double exact =
        (std::sin(kW * t) - kW * std::cos(kW * t) + kW * std::exp(-t)) / (1.0 + kW * kW);
    worst_on = std::max(worst_on, std::abs(on.sensitivities[k](0, 0) - exact));
  }
  // |S| <= 0.02; measured 3.6e-8 with error control (1544 steps, 60 failures caused by S) and
  // 0.35, i.e. no accuracy at all, without it (68 steps, sized for y alone).
  EXPECT_LT(worst_on, 2e-7);
}

TEST(CvodesIntegrator, IntegrateLeavesSensitivitiesEmptyAndCountersZero) {
  auto sys = decayInRate(0.7);
  const auto r = CvodesIntegrator().integrate(sys, 0.0, vec({1.0}), {0.0, 1.0});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.sensitivities.empty());
  EXPECT_EQ(r.stats.sensitivity_rhs_evaluations, 0);
  EXPECT_EQ(r.stats.sensitivity_error_test_failures, 0);
  EXPECT_EQ(r.stats.sensitivity_nonlinear_iterations, 0);
  EXPECT_EQ(sys.sensitivity_calls, 0);
}

TEST(CvodesIntegrator, ThrowingSensitivityRhsIsAnRhsFailureKeepingThePrefix) {
  ParamSystem sys(
      1, {1.0}, [](const auto& p, double, ConstRef y, Eigen::Ref<Vec> yd) { yd = -p[0] * y; },
      [](const auto&, double t, ConstRef, ConstRef, ConstMatRef, Eigen::Ref<Mat>) {
        if (t > 1.5) throw std::runtime_error("stiffness matrix derivative unavailable");
      });
  IntegratorOptions opt = sensitivityTolerances();
  opt.max_step = 0.1;
  const auto samples = linspace(0.0, 3.0, 7);
  IntegrationResult r;
  ASSERT_NO_THROW(r = CvodesIntegrator(opt).integrateWithSensitivities(
                      sys, 0.0, vec({1.0}), Mat::Zero(1, 1), samples, SensitivityOptions{}));
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("sensitivityRhs threw at t = "));
  EXPECT_THAT(r.message, HasSubstr("stiffness matrix derivative unavailable"));
  EXPECT_THAT(r.flag_name, HasSubstr("SRHSFUNC"));
  ASSERT_GE(r.times.size(), 3u);  // 0, 0.5, 1.0 were reached before t = 1.5
  ASSERT_LT(r.times.size(), samples.size());
  EXPECT_EQ(r.sensitivities.size(), r.times.size());
  EXPECT_EQ(r.states.cols(), static_cast<Eigen::Index>(r.times.size()));
}

TEST(CvodesIntegrator, NanSensitivityRhsNamesTheEntry) {
  ParamSystem sys(
      2, {1.0, 2.0},
      [](const auto&, double, ConstRef y, Eigen::Ref<Vec> yd) { yd = -y; },
      [](const auto&, double, ConstRef, ConstRef, ConstMatRef S, Eigen::Ref<Mat> Sd) {
        Sd = -S;
        Sd(1, 0) = std::numeric_limits<double>::quiet_NaN();
      });
  const auto r = CvodesIntegrator().integrateWithSensitivities(
      sys, 0.0, vec({1.0, 1.0}), Mat::Zero(2, 2), {1.0}, SensitivityOptions{});
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("sensitivityRhs returned a non-finite value: Sdot(1,0) = nan"));
}

// A rhs that fails while CVODES' DQ has a parameter perturbed: the system gets its values back.
TEST(CvodesIntegrator, DifferenceQuotientRestoresParametersWhenTheRhsFails) {
  ParamSystem sys(1, {0.7}, [](const auto& p, double, ConstRef y, Eigen::Ref<Vec> yd) {
    if (p[0] != 0.7) throw std::runtime_error("perturbed parameter rejected");
    yd = -p[0] * y;
  });
  const auto r = CvodesIntegrator().integrateWithSensitivities(
      sys, 0.0, vec({1.0}), Mat::Zero(1, 1), {1.0},
      sensitivityOptions(SensitivityMethod::Staggered, SensitivityRhs::DifferenceQuotient));
  EXPECT_EQ(r.status, IntegratorStatus::RhsFailure);
  EXPECT_THAT(r.message, HasSubstr("perturbed parameter rejected"));
  EXPECT_EQ(sys.p[0], 0.7);
}

TEST(CvodesIntegrator, SensitivityRequestsTheSystemCannotServeAreInvalidInput) {
  const CvodesIntegrator integrator;
  auto no_exact = ParamSystem(1, {1.0}, [](const auto&, double, ConstRef y, Eigen::Ref<Vec> yd) {
    yd = -y;
  });
  const auto r1 = integrator.integrateWithSensitivities(no_exact, 0.0, vec({1.0}),
                                                        Mat::Zero(1, 1), {1.0}, {});
  EXPECT_EQ(r1.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r1.message, HasSubstr("hasSensitivityRhs() is false"));
  EXPECT_EQ(no_exact.rhs_calls, 0);

  auto hidden = decayInRate(1.0);
  hidden.expose_parameters = false;
  const auto r2 = integrator.integrateWithSensitivities(
      hidden, 0.0, vec({1.0}), Mat::Zero(1, 1), {1.0},
      sensitivityOptions(SensitivityMethod::Staggered, SensitivityRhs::DifferenceQuotient));
  EXPECT_EQ(r2.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r2.message, HasSubstr("sensitivityParameters() is nullptr"));

  auto plain = decay(1.0);  // Ns = 0
  const auto r3 = integrator.integrateWithSensitivities(plain, 0.0, vec({1.0}), Mat(1, 0), {1.0},
                                                        {});
  EXPECT_EQ(r3.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r3.message, HasSubstr("numSensitivityParameters() must be >= 1, got 0"));

  auto nan_p = decayInRate(std::numeric_limits<double>::quiet_NaN());
  const auto r4 = integrator.integrateWithSensitivities(
      nan_p, 0.0, vec({1.0}), Mat::Zero(1, 1), {1.0},
      sensitivityOptions(SensitivityMethod::Staggered, SensitivityRhs::DifferenceQuotient));
  EXPECT_EQ(r4.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r4.message, HasSubstr("sensitivityParameters()[0] = nan"));
}

TEST(CvodesIntegrator, BadInitialSensitivityOrScalesAreInvalidInput) {
  const CvodesIntegrator integrator;
  auto sys = oscillator(1.0, 0.1, 1.0);  // n = 2, Ns = 3
  const Vec y0 = vec({1.0, kV0});
  const auto wrong = integrator.integrateWithSensitivities(sys, 0.0, y0, Mat::Zero(3, 2), {1.0},
                                                           {});
  EXPECT_EQ(wrong.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(wrong.message, HasSubstr("S0 is 3 x 2"));
  EXPECT_THAT(wrong.message, HasSubstr("= 2 x 3"));

  Mat bad = oscillatorS0();
  bad(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(integrator.integrateWithSensitivities(sys, 0.0, y0, bad, {1.0}, {}).message,
              HasSubstr("S0(1,2) = inf"));

  SensitivityOptions scales = sensitivityOptions(SensitivityMethod::Staggered,
                                                 SensitivityRhs::DifferenceQuotient);
  scales.parameter_scales = {1.0, 1.0};
  const auto r = integrator.integrateWithSensitivities(sys, 0.0, y0, oscillatorS0(), {1.0}, scales);
  EXPECT_EQ(r.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r.message, HasSubstr("parameter_scales has 2 entries, expected"));

  // The state checks come first and still apply.
  EXPECT_THAT(integrator.integrateWithSensitivities(sys, 0.0, vec({1.0}), oscillatorS0(), {1.0},
                                                    {})
                  .message,
              HasSubstr("y0 has 1 entries"));
  EXPECT_EQ(sys.rhs_calls, 0);
}

TEST(SensitivityOptions, EachBadFieldIsRejectedByName) {
  EXPECT_NO_THROW(SensitivityOptions{}.validate());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<std::string, std::function<void(SensitivityOptions&)>>> cases = {
      {"rtol", [](auto& o) { o.rtol = -1e-6; }},
      {"rtol", [&](auto& o) { o.rtol = nan; }},
      {"atol", [](auto& o) { o.atol = -1.0; }},
      {"parameter_scales[1]", [](auto& o) { o.parameter_scales = {1.0, 0.0}; }},
      {"parameter_scales[0]", [&](auto& o) { o.parameter_scales = {nan}; }},
      {"method", [](auto& o) { o.method = static_cast<SensitivityMethod>(7); }},
      {"rhs", [](auto& o) { o.rhs = static_cast<SensitivityRhs>(7); }}};
  for (const auto& [field, spoil] : cases) {
    SensitivityOptions o;
    spoil(o);
    EXPECT_THAT([&] { o.validate(); },
                ::testing::ThrowsMessage<std::invalid_argument>(
                    HasSubstr("SensitivityOptions." + field + ": expected")))
        << field;
  }
  // integrateWithSensitivities() reports the same text as InvalidInput instead of throwing.
  auto sys = decayInRate(1.0);
  SensitivityOptions o;
  o.atol = -1.0;
  const auto r = CvodesIntegrator().integrateWithSensitivities(sys, 0.0, vec({1.0}),
                                                               Mat::Zero(1, 1), {1.0}, o);
  EXPECT_EQ(r.status, IntegratorStatus::InvalidInput);
  EXPECT_THAT(r.message, HasSubstr("SensitivityOptions.atol: expected"));
}

}  // namespace
}  // namespace flexplan
