// Tests of CvodesIntegrator's forward sensitivities against closed forms and finite differences,
// and of their failure reporting.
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

// The Adams family carries the sensitivities as BDF does (order 2, the trapezoidal rule, and
// CVODES' default highest Adams order 12).
TEST(CvodesIntegrator, AdamsSensitivitiesMatchTheOscillatorClosedForm) {
  const double w = 2.0 * std::numbers::pi, zeta = 0.1, x0 = 1.0;
  const auto samples = linspace(0.0, 3.0, 31);
  std::vector<Mat> ref;
  for (double t : samples) ref.push_back(oscillatorExactS(t, w, zeta, x0));
  for (const int order : {2, 12}) {
    auto sys = oscillator(w, zeta, x0);
    IntegratorOptions options = sensitivityTolerances();
    options.method = MultistepMethod::Adams;
    options.max_order = order;
    const auto r = CvodesIntegrator(options).integrateWithSensitivities(
        sys, 0.0, vec({x0, kV0}), oscillatorS0(), samples,
        sensitivityOptions(SensitivityMethod::Staggered, SensitivityRhs::Exact));
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT(relativeError(r.sensitivities, ref), 5e-6) << "Adams order " << order;
  }
}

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
