// The first-order optimality check on problems whose KKT points and multipliers are known.
#include "planning/nlp/kkt_check.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "support/test_problems.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

// Bracken & McCormick: min s·((x0 - 2)² + (x1 - 1)²)  s.t.  x0² - x1 <= 0,  x0 + x1 <= 2, box
// [-3, 3]², start (0, 0). Optimum (1, 1), both constraints active, λ = (2/3, 2/3)·s.
class Bracken final : public NlpProblem {
 public:
  bool gradients = true;
  double scale = 1.0;
  std::string name() const override { return "bracken"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 2; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-3, -3); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(3, 3); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(0, 0); }
  bool providesGradients() const override { return gradients; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    out.objective = scale * (std::pow(x[0] - 2, 2) + std::pow(x[1] - 1, 2));
    out.constraints = Eigen::Vector2d(x[0] * x[0] - x[1], x[0] + x[1] - 2);
    if (!want_gradients || !gradients) return;
    out.has_gradients = true;
    out.gradient = scale * Eigen::Vector2d(2 * (x[0] - 2), 2 * (x[1] - 1));
    out.jacobian.resize(2, 2);
    out.jacobian << 2 * x[0], -1, 1, 1;
  }
};

// min x0 + x1  s.t.  x0² + x1² = 2 (an equality row), box [-3, 3]², start (0, 1): first-order
// stationary at (-1, -1) (the minimum, λ = 1/2) and at (1, 1) (the maximum: λ = -1/2).
class Circle final : public NlpProblem {
 public:
  std::string name() const override { return "circle"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 1; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-3, -3); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(3, 3); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(0, 1); }
  Eigen::VectorXd constraintLower() const override { return Eigen::VectorXd::Constant(1, 2.0); }
  Eigen::VectorXd constraintUpper() const override { return Eigen::VectorXd::Constant(1, 2.0); }
  void evaluate(const Eigen::VectorXd& x, bool, NlpEvaluation& out) const override {
    out.objective = x.sum();
    out.constraints = Eigen::VectorXd::Constant(1, x.squaredNorm());
  }
};

// min (x - 2)² on [0, 1], start 0.5: the minimum is on the upper bound (λ = 2); the lower bound
// is a corner where descent continues inwards. Fails (ok = false) for x < fail_below.
class Interval final : public NlpProblem {
 public:
  double fail_below = -kInfinity;
  std::string name() const override { return "interval"; }
  int numVariables() const override { return 1; }
  int numConstraints() const override { return 0; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::VectorXd::Zero(1); }
  Eigen::VectorXd upperBounds() const override { return Eigen::VectorXd::Ones(1); }
  Eigen::VectorXd startPoint() const override { return Eigen::VectorXd::Constant(1, 0.5); }
  bool providesGradients() const override { return true; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    out.ok = !(x[0] < fail_below);
    if (!out.ok) out.error = "below the model's range";
    out.objective = std::pow(x[0] - 2, 2);
    out.constraints.resize(0);
    if (!want_gradients) return;
    out.has_gradients = true;
    out.gradient = Eigen::VectorXd::Constant(1, 2 * (x[0] - 2));
    out.jacobian.resize(0, 1);
  }
};

TEST(KktCheck, TwoActiveConstraintsGetTheirMultipliers) {
  const Bracken p;
  const KktReport r = checkKkt(p, Eigen::Vector2d(1, 1));
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.active, 2);
  ASSERT_EQ(r.multipliers.size(), 2);
  EXPECT_NEAR(r.multipliers[0], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.multipliers[1], 2.0 / 3.0, 1e-12);
  EXPECT_LT(r.residual, 1e-12);
  EXPECT_EQ(r.evaluations, 2);  // x and the start, exact gradients
  EXPECT_THAT(r.message, HasSubstr("KKT residual"));
}

TEST(KktCheck, FiniteDifferencesWhenTheProblemHasNoGradients) {
  Bracken p;
  p.gradients = false;
  const KktReport r = checkKkt(p, Eigen::Vector2d(1, 1));
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.multipliers[0], 2.0 / 3.0, 1e-6);
  EXPECT_LT(r.residual, 1e-6);
  EXPECT_EQ(r.evaluations, 2 * (1 + 2 * 2));  // two points, each with a central stencil per variable
}

TEST(KktCheck, AnInteriorPointOffTheMinimumFails) {
  const Bracken p;
  // (0.5, 0.5): both constraints inactive, ∇f = (-3, -1); the start's ∇f = (-4, -2) sets the scale.
  const KktReport r = checkKkt(p, Eigen::Vector2d(0.5, 0.5));
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.active, 0);
  EXPECT_NEAR(r.projected_gradient, 3.0, 1e-12);
  EXPECT_NEAR(r.scale, 4.0, 1e-12);
  EXPECT_NEAR(r.residual, 0.75, 1e-12);
}

TEST(KktCheck, TheResidualDoesNotDependOnTheObjectivesUnits) {
  Bracken p;
  const Eigen::Vector2d x(0.9, 0.81);  // on x0² = x1, off the optimum
  const double base = checkKkt(p, x).residual;
  p.scale = 1000.0;
  EXPECT_NEAR(checkKkt(p, x).residual, base, 1e-12 * base);
  EXPECT_GT(base, 1e-2);
}

TEST(KktCheck, AViolatedConstraintIsActive) {
  const Bracken p;
  // (1.01, 1): x0² - x1 = 0.0201 > 0 is violated, its gradient (2.02, -1) counts.
  const KktReport r = checkKkt(p, Eigen::Vector2d(1.01, 1.0));
  EXPECT_GE(r.active, 1);
}

TEST(KktCheck, EqualityRowsTakeEitherSign) {
  const Circle p;
  for (const double s : {-1.0, 1.0}) {
    const KktReport r = checkKkt(p, Eigen::Vector2d(s, s));
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.active, 2) << s;  // lo = hi: both bounds meet
    EXPECT_LT(r.residual, 1e-6) << s;
  }
  EXPECT_GT(checkKkt(p, Eigen::Vector2d(std::sqrt(2.0), 0.0)).residual, 0.1);  // on the circle, not stationary
}

TEST(KktCheck, VariableBoundsWithTheirSigns) {
  const Interval p;
  const KktReport upper = checkKkt(p, Eigen::VectorXd::Ones(1));
  EXPECT_EQ(upper.active, 1);
  EXPECT_NEAR(upper.multipliers[0], 2.0, 1e-12);
  EXPECT_LT(upper.residual, 1e-12);
  // At the lower bound ∇f = -4 points into the box: no λ ≥ 0 cancels it.
  const KktReport lower = checkKkt(p, Eigen::VectorXd::Zero(1));
  EXPECT_EQ(lower.active, 1);
  EXPECT_NEAR(lower.residual, 1.0, 1e-12);
}

TEST(KktCheck, NearlyActiveBoundsWithinTheTolerance) {
  const Interval p;
  KktCheckOptions options;
  EXPECT_EQ(checkKkt(p, Eigen::VectorXd::Constant(1, 1.0 - 1e-5), options).active, 1);
  options.active_tolerance = 1e-6;
  EXPECT_EQ(checkKkt(p, Eigen::VectorXd::Constant(1, 1.0 - 1e-5), options).active, 0);
}

TEST(KktCheck, AFailedEvaluationGivesNoResidual) {
  Interval p;
  p.fail_below = 0.1;
  const KktReport r = checkKkt(p, Eigen::VectorXd::Zero(1));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(std::isnan(r.residual));
  EXPECT_THAT(r.message, HasSubstr("below the model's range"));
  // A failing start only costs the scale its first term.
  p.fail_below = 0.6;
  const KktReport at_one = checkKkt(p, Eigen::VectorXd::Ones(1));
  EXPECT_TRUE(at_one.ok);
  EXPECT_THAT(at_one.message, HasSubstr("start"));
}

std::string optionsError(const KktCheckOptions& o) {
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(KktCheck, BadOptionsAndSizesNameExpectedAndActual) {
  KktCheckOptions o;
  EXPECT_EQ(optionsError(o), "");
  o.active_tolerance = -1.0;
  EXPECT_THAT(optionsError(o), HasSubstr("active_tolerance: expected a finite number >= 0, got -1"));
  o = {};
  o.relative_step = std::nan("");
  EXPECT_THAT(optionsError(o), HasSubstr("relative_step"));
  o = {};
  o.threads = 0;
  EXPECT_THAT(optionsError(o), HasSubstr("threads: expected >= 1, got 0"));
  const Bracken p;
  EXPECT_THROW(checkKkt(p, Eigen::Vector3d(1, 1, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
