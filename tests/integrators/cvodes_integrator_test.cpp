// Tests of CvodesIntegrator against analytic solutions and of its failure reporting (forward
// sensitivities: cvodes_sensitivities_test.cpp).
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

#include "support/ode_test_systems.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;
using namespace flexplan::test;  // FunctionSystem, decay, stiffLinear, linspace, vec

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


// The trapezoidal rule (Adams order 2) has |R(iωh)| = 1: an undamped oscillator keeps its
// amplitude however coarse the steps, where BDF2 damps it. At the same loose tolerances over 20
// periods BDF2 loses 2e-3 of the energy, the trapezoid 3e-6 (measured).
TEST(CvodesIntegrator, TrapezoidalRuleKeepsAnUndampedAmplitudeThatBdf2Damps) {
  const double w = 2.0 * std::numbers::pi;
  FunctionSystem sys(2, [w](double, ConstRef y, Eigen::Ref<Vec> yd) {
    yd[0] = y[1];
    yd[1] = -w * w * y[0];
  });
  auto energyDrift = [&](MultistepMethod method) {
    IntegratorOptions opt;
    opt.method = method;
    opt.max_order = 2;
    opt.rtol = 1e-4;
    opt.atol = 1e-6;
    const auto r =
        CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0, 0.0}), linspace(0.0, 20.0, 81));
    EXPECT_TRUE(r.ok()) << r.message;
    const auto y = r.states.col(r.states.cols() - 1);
    const double e = (0.5 * y[1] * y[1] + 0.5 * w * w * y[0] * y[0]) / (0.5 * w * w);
    return std::abs(e - 1.0);
  };
  const double bdf = energyDrift(MultistepMethod::Bdf);
  const double trapezoid = energyDrift(MultistepMethod::Adams);
  EXPECT_LT(trapezoid, 1e-4);
  EXPECT_GT(bdf, 100.0 * trapezoid) << "BDF2 " << bdf << ", trapezoid " << trapezoid;
}

TEST(CvodesIntegrator, AdamsAtHighOrderMatchesTheExactDecay) {
  FunctionSystem sys = decay(2.0);
  IntegratorOptions opt = tight();
  opt.method = MultistepMethod::Adams;
  opt.max_order = 12;
  const auto samples = linspace(0.0, 3.0, 7);
  const auto r = CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0}), samples);
  ASSERT_TRUE(r.ok()) << r.message;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_NEAR(r.states(0, Eigen::Index(k)), std::exp(-2.0 * samples[k]), 1e-7);
  }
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

// Our Newton solver and SUNDIALS' dense LU give the same integration to the tolerance (the
// steps may differ by round-off), on a stiff system where the Newton matrix matters.
TEST(CvodesIntegrator, BothDenseSolversGiveTheSameAnswer) {
  IntegratorOptions opt = tight();
  auto run = [&](DenseLinearSolver solver) {
    opt.linear_solver = solver;
    FunctionSystem sys = stiffLinear(true);
    return CvodesIntegrator(opt).integrate(sys, 0.0, vec({1.0, 0.0}), linspace(0.0, 2.0, 21));
  };
  const IntegrationResult ours = run(DenseLinearSolver::EigenLu);
  const IntegrationResult sundials = run(DenseLinearSolver::SundialsDense);
  ASSERT_TRUE(ours.ok()) << ours.message;
  ASSERT_TRUE(sundials.ok()) << sundials.message;
  EXPECT_LT((ours.states - sundials.states).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(double(ours.stats.steps), double(sundials.stats.steps), 5.0);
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
      {"initial_step", [&](auto& o) { o.initial_step = nan; }},
      {"max_order", [](auto& o) { o.max_order = 6; }},
      {"max_order", [](auto& o) { o.max_order = 0; }},
      {"max_order", [](auto& o) { o.method = MultistepMethod::Adams, o.max_order = 13; }},
      {"method", [](auto& o) { o.method = static_cast<MultistepMethod>(7); }},
      {"linear_solver", [](auto& o) { o.linear_solver = static_cast<DenseLinearSolver>(5); }}};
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

}  // namespace
}  // namespace flexplan
