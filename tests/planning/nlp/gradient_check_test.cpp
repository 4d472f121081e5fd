#include "planning/nlp/gradient_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "planning/nlp/nlp_tools.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/io/problem_file.hpp"
#include "support/test_problems.hpp"

namespace flexplan {
namespace {

using testing::Hs71;

/// Forwards to an inner problem, optionally with other bounds, and adds `error` to one entry of
/// the analytic derivatives (row −1: ∇f, else ∂g_row/∂x).
class Altered final : public NlpProblem {
 public:
  explicit Altered(const NlpProblem& inner)
      : inner_(inner), lo_(inner.lowerBounds()), hi_(inner.upperBounds()) {}
  int row = 0, column = 0;
  double error = 0.0;
  Eigen::VectorXd lo_override, hi_override;

  std::string name() const override { return "altered " + inner_.name(); }
  int numVariables() const override { return inner_.numVariables(); }
  int numConstraints() const override { return inner_.numConstraints(); }
  Eigen::VectorXd lowerBounds() const override { return lo_override.size() ? lo_override : lo_; }
  Eigen::VectorXd upperBounds() const override { return hi_override.size() ? hi_override : hi_; }
  Eigen::VectorXd startPoint() const override { return inner_.startPoint(); }
  Eigen::VectorXd constraintLower() const override { return inner_.constraintLower(); }
  Eigen::VectorXd constraintUpper() const override { return inner_.constraintUpper(); }
  std::vector<std::string> constraintNames() const override { return {"prod1", "norm@0"}; }
  bool providesGradients() const override { return true; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    inner_.evaluate(x, want_gradients, out);
    if (!want_gradients || !out.ok) return;
    (row < 0 ? out.gradient[column] : out.jacobian(row, column)) += error;
  }

 private:
  const NlpProblem& inner_;
  Eigen::VectorXd lo_, hi_;
};

const GradientBlockReport& block(const GradientCheckReport& r, const std::string& name) {
  for (const GradientBlockReport& b : r.blocks) {
    if (b.name == name) return b;
  }
  throw std::out_of_range("no block " + name);
}

TEST(GradientCheck, Hs71AnalyticGradientsPassAtOneEMinus8) {
  Hs71 p;
  GradientCheckOptions options;
  options.tolerance = 1e-8;
  for (const Eigen::VectorXd& x : randomPointsInBounds(p, 5, 7, 1.0)) {
    const GradientCheckReport r = checkGradients(p, x, options);
    EXPECT_TRUE(r.passed) << formatGradientReport(r);
    EXPECT_LT(r.worst.relative_error, 1e-8);
    ASSERT_EQ(r.blocks.size(), 2u);  // objective, "g" (default names g0, g1)
    EXPECT_EQ(r.blocks[0].name, "objective");
    EXPECT_EQ(r.blocks[1].name, "g");
    EXPECT_EQ(r.blocks[1].outputs, 2);
    EXPECT_EQ(r.evaluations, 1 + 4 * 7 * 2);  // base + two points per rung, 7 rungs, 4 variables
    EXPECT_TRUE(r.numeric_jacobian.isApprox(r.analytic_jacobian, 1e-8));
  }
}

TEST(GradientCheck, AWrongEntryFailsAndIsNamed) {
  Hs71 hs;
  Altered p(hs);
  p.row = 1;  // ∂(norm)/∂x2 = 2 x2 = 8 at x below, made 8.01
  p.column = 2;
  p.error = 0.01;
  const Eigen::Vector4d x(1.5, 4, 4, 1.5);
  const GradientCheckReport r = checkGradients(p, x);
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.worst.output, "norm@0");
  EXPECT_EQ(r.worst.variable, "x2");
  EXPECT_EQ(r.worst.row, 1);
  EXPECT_EQ(r.worst.column, 2);
  EXPECT_DOUBLE_EQ(r.worst.analytic, 8.01);
  EXPECT_NEAR(r.worst.numeric, 8.0, 1e-8);
  EXPECT_NEAR(r.worst.relative_error, 0.01 / 8.01, 1e-9);
  EXPECT_TRUE(block(r, "objective").passed);
  EXPECT_TRUE(block(r, "prod").passed);
  EXPECT_FALSE(block(r, "norm").passed);
  EXPECT_NE(formatGradientReport(r).find("FAILED"), std::string::npos);
}

TEST(GradientCheck, AWrongObjectiveEntryFailsInTheObjectiveBlock) {
  Hs71 hs;
  Altered p(hs);
  p.row = -1;
  p.column = 3;
  p.error = -1e-3;
  const GradientCheckReport r = checkGradients(p, Eigen::Vector4d(1.5, 4, 4, 1.5));
  EXPECT_FALSE(r.passed);
  EXPECT_FALSE(block(r, "objective").passed);
  EXPECT_EQ(r.worst.output, "objective");
  EXPECT_EQ(r.worst.variable, "x3");
}

/// f = x0 + x1,  g = 1e6 x0 + 1e-6 x1: the finite difference of g along x1 carries rounding
/// noise of eps · 1e6 / h, large against ∂g/∂x1 = 1e-6 but tiny against the block's 1e6.
class Lopsided final : public NlpProblem {
 public:
  std::string name() const override { return "lopsided"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 1; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-10, -10); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(10, 10); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(1.5, 1.0); }
  bool providesGradients() const override { return true; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    out.objective = x[0] + x[1];
    out.constraints = Eigen::VectorXd::Constant(1, 1e6 * x[0] + 1e-6 * x[1]);
    if (!want_gradients) return;
    out.has_gradients = true;
    out.gradient = Eigen::Vector2d(1, 1);
    out.jacobian = Eigen::RowVector2d(1e6, 1e-6);
  }
};

TEST(GradientCheck, TinyEntriesAreJudgedAgainstTheBlockScale) {
  const Lopsided p;
  const GradientCheckReport r = checkGradients(p, p.startPoint(), {1e-8, 0.0, 1});
  EXPECT_TRUE(r.passed) << formatGradientReport(r);
  EXPECT_DOUBLE_EQ(block(r, "g").scale, 1e6);
  EXPECT_NEAR(r.numeric_jacobian(0, 1), 1e-6, 1e-3 * 1e6 * 1e-8);
}

TEST(GradientCheck, StencilsStayInsideTheBounds) {
  Hs71 p;  // start (1, 5, 5, 1): x0, x3 at their lower bounds, x1, x2 at their upper bounds
  const GradientCheckReport r = checkGradients(p, p.startPoint(), {1e-8, 0.0, 1});
  EXPECT_TRUE(r.passed) << formatGradientReport(r);
  EXPECT_EQ(r.steps[0].stencil, VariableStep::Stencil::Forward);
  EXPECT_EQ(r.steps[1].stencil, VariableStep::Stencil::Backward);
  EXPECT_EQ(r.steps[2].stencil, VariableStep::Stencil::Backward);
  EXPECT_EQ(r.steps[3].stencil, VariableStep::Stencil::Forward);
  // Near (not at) a bound, the central stencil is used while it fits.
  const GradientCheckReport near =
      checkGradients(p, Eigen::Vector4d(1.0 + 5e-4, 4, 4, 2), {1e-8, 1e-3, 1});
  EXPECT_EQ(near.steps[0].stencil, VariableStep::Stencil::Forward);
  EXPECT_EQ(near.steps[1].stencil, VariableStep::Stencil::Central);
  EXPECT_TRUE(near.passed) << formatGradientReport(near);
}

TEST(GradientCheck, FixedAndTooNarrowVariablesAreNotDifferenced) {
  Hs71 hs;
  Altered p(hs);
  p.lo_override = Eigen::Vector4d(2, 1, 1, 1);
  p.hi_override = Eigen::Vector4d(2, 5, 5, 1 + 1e-12);
  const GradientCheckReport r = checkGradients(p, Eigen::Vector4d(2, 4, 4, 1), {1e-8, 0.0, 1});
  EXPECT_TRUE(r.passed) << formatGradientReport(r);
  EXPECT_EQ(r.steps[0].stencil, VariableStep::Stencil::None);
  EXPECT_EQ(r.steps[0].note, "fixed by its bounds");
  EXPECT_EQ(r.steps[3].stencil, VariableStep::Stencil::None);
  EXPECT_EQ(r.steps[3].note, "bounds leave no room for a step");
  EXPECT_NE(r.worst.column, 0);
  EXPECT_NE(r.worst.column, 3);
}

TEST(GradientCheck, FailedPerturbedPointsDropTheirRungs) {
  Hs71 p;
  p.fail_above = 1.5 + 2e-4;  // x0 + h fails for the rungs h >= 1e-3 · 1.5
  const GradientCheckReport r = checkGradients(p, Eigen::Vector4d(1.5, 4, 4, 1.5), {1e-8, 0.0, 1});
  EXPECT_TRUE(r.passed) << formatGradientReport(r);
  EXPECT_LE(r.steps[0].step, 1.5e-4);
  EXPECT_NE(r.steps[0].note.find("x0 too large"), std::string::npos) << r.steps[0].note;
  p.fail_above = 1.5;  // every x0 + h fails: the column cannot be checked, which fails the check
  const GradientCheckReport none =
      checkGradients(p, Eigen::Vector4d(1.5, 4, 4, 1.5), {1e-8, 0.0, 1});
  EXPECT_FALSE(none.passed);
  EXPECT_EQ(none.steps[0].stencil, VariableStep::Stencil::None);
}

TEST(GradientCheck, AFailedEvaluationAtXIsReported) {
  Hs71 p;
  p.fail_above = 1.2;
  const GradientCheckReport r = checkGradients(p, Eigen::Vector4d(1.5, 4, 4, 1.5));
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.error.find("x0 too large"), std::string::npos);
}

TEST(GradientCheck, BadInputThrows) {
  Hs71 p;
  p.gradients = false;
  try {
    checkGradients(p, p.startPoint());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("provides no gradients"), std::string::npos) << e.what();
  }
  p.gradients = true;
  EXPECT_THROW(checkGradients(p, Eigen::Vector3d(1, 2, 3)), std::invalid_argument);
  EXPECT_THROW(checkGradients(p, Eigen::Vector4d(0.5, 2, 2, 2)), std::invalid_argument);
  EXPECT_THROW(checkGradients(p, p.startPoint(), {0.0, 0.0, 1}), std::invalid_argument);
  EXPECT_THROW(checkGradients(p, p.startPoint(), {1e-6, -1.0, 1}), std::invalid_argument);
  EXPECT_THROW(checkGradients(p, p.startPoint(), {1e-6, 0.0, 0}), std::invalid_argument);
}

TEST(GradientCheck, ThreadsGiveTheSameReport) {
  Hs71 p;
  const Eigen::Vector4d x(1.5, 4, 4, 1.5);
  const GradientCheckReport serial = checkGradients(p, x, {1e-8, 0.0, 1});
  const GradientCheckReport parallel = checkGradients(p, x, {1e-8, 0.0, 2});
  EXPECT_EQ(serial.numeric_jacobian, parallel.numeric_jacobian);
  EXPECT_EQ(serial.numeric_gradient, parallel.numeric_gradient);
  EXPECT_EQ(serial.worst.relative_error, parallel.worst.relative_error);
}

TEST(GradientCheck, FiniteDifferenceGradientsOfTheParkingProblemPassLoosely) {
  const auto problem = makePlanningProblem(
      loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/diffdrive-parking.yaml",
                      {"simulation.output_dt=0.05", "simulation.constraint_dt=0.05"}));
  // The decorator's step sits above the integrator's noise (rtol 1e-9), like the solvers' fd_step.
  const FiniteDifferenceGradients fd(*problem, {1, 1e-3});
  // Near the start, not at it: the start arrives at the goal, where goal_distance (a norm) has its
  // kink.
  const Eigen::VectorXd x = randomPointsInBounds(fd, 1, 5, 0.02).front();
  const GradientCheckReport r = checkGradients(fd, x, {5e-2, 0.0, 2});
  EXPECT_TRUE(r.passed) << formatGradientReport(r);
  EXPECT_EQ(block(r, "clearance").outputs, 2);
  EXPECT_EQ(block(r, "tau_peak").outputs, 2);
  // A tolerance no finite difference of a simulation meets fails (one step: 2 points a variable).
  const GradientCheckReport strict = checkGradients(fd, x, {1e-12, 1e-2, 2});
  EXPECT_FALSE(strict.passed);
}

TEST(ConstraintGroup, StripsIndicesAndSuffixes) {
  EXPECT_EQ(constraintGroup("q_max1"), "q_max");
  EXPECT_EQ(constraintGroup("tau_peak3"), "tau_peak");
  EXPECT_EQ(constraintGroup("epigraph@120"), "epigraph");
  EXPECT_EQ(constraintGroup("tau1@0.25"), "tau");
  EXPECT_EQ(constraintGroup("clearance[2]"), "clearance");
  EXPECT_EQ(constraintGroup("reach_margin"), "reach_margin");
  EXPECT_EQ(constraintGroup("g_12"), "g");
  EXPECT_EQ(constraintGroup("42"), "42");
}

TEST(RandomPointsInBounds, ReproducibleInsideTheBoxAndNearTheStartForSmallSpread) {
  Hs71 p;
  const auto a = randomPointsInBounds(p, 20, 3);
  const auto b = randomPointsInBounds(p, 20, 3);
  const auto c = randomPointsInBounds(p, 20, 4);
  ASSERT_EQ(a.size(), 20u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (const Eigen::VectorXd& x : a) {
    EXPECT_TRUE((x.array() >= 1.0).all() && (x.array() <= 5.0).all()) << x.transpose();
  }
  for (const Eigen::VectorXd& x : randomPointsInBounds(p, 20, 3, 0.1)) {
    EXPECT_LE((x - p.startPoint()).cwiseAbs().maxCoeff(), 0.1 * 4.0 + 1e-12);
  }
  EXPECT_THROW(randomPointsInBounds(p, -1, 3), std::invalid_argument);
  EXPECT_THROW(randomPointsInBounds(p, 1, 3, 0.0), std::invalid_argument);
}

TEST(RandomPointsInBounds, InfiniteBoundsUseABoxAroundTheStart) {
  Hs71 hs;
  Altered p(hs);
  p.lo_override = Eigen::Vector4d::Constant(-kInfinity);
  p.hi_override = Eigen::Vector4d::Constant(kInfinity);
  for (const Eigen::VectorXd& x : randomPointsInBounds(p, 10, 1, 1.0)) {
    EXPECT_TRUE(x.allFinite());
    EXPECT_LE((x - p.startPoint()).cwiseAbs().maxCoeff(), 5.0 + 1e-12);  // max(1, |s|) = 5
  }
}

}  // namespace
}  // namespace flexplan
