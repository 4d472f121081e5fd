#pragma once
// Analytic NLPs with known optima shared by the solver tests.
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "planning/nlp/nlp.hpp"

namespace flexplan::testing {

constexpr double kHs71Optimum = 17.0140173;

// min (x0 - 1)^2 + (x1 - 2)^2  s.t.  x0 + x1 <= 2 (default bounds: g <= 0 form), box [-5, 5]^2.
// Optimum (0.5, 1.5), f = 0.5.
class Simple : public NlpProblem {
 public:
  std::string name() const override { return "simple"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 1; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-5, -5); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(5, 5); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(0, 0); }
  bool providesGradients() const override { return true; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    out.objective = std::pow(x[0] - 1, 2) + std::pow(x[1] - 2, 2);
    out.constraints = Eigen::VectorXd::Constant(1, x[0] + x[1] - 2);
    if (!want_gradients) return;
    out.has_gradients = true;
    out.gradient = Eigen::Vector2d(2 * (x[0] - 1), 2 * (x[1] - 2));
    out.jacobian = Eigen::MatrixXd::Ones(1, 2);
  }
};

// Hock–Schittkowski 71: min x0 x3 (x0 + x1 + x2) + x2  s.t.  x0 x1 x2 x3 >= 25,  Σ x² = 40,
// 1 <= x <= 5, start (1, 5, 5, 1). Optionally without gradients, failing for x0 > fail_above,
// or throwing from the throw_at-th call on.
class Hs71 : public NlpProblem {
 public:
  bool gradients = true;
  double fail_above = kInfinity;
  int throw_at = -1;
  mutable std::atomic<int> calls{0}, gradient_calls{0};

  std::string name() const override { return "hs071"; }
  int numVariables() const override { return 4; }
  int numConstraints() const override { return 2; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector4d::Constant(1.0); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector4d::Constant(5.0); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector4d(1, 5, 5, 1); }
  Eigen::VectorXd constraintLower() const override { return Eigen::Vector2d(25, 40); }
  Eigen::VectorXd constraintUpper() const override { return Eigen::Vector2d(kInfinity, 40); }
  bool providesGradients() const override { return gradients; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    if (++calls >= throw_at && throw_at > 0) throw std::domain_error("hs071 exploded");
    if (x[0] > fail_above) {
      out.ok = false;
      out.error = "x0 too large";
      return;
    }
    out.objective = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    out.constraints = Eigen::Vector2d(x.prod(), x.squaredNorm());
    if (!want_gradients || !gradients) return;
    ++gradient_calls;
    out.has_gradients = true;
    out.gradient = Eigen::Vector4d(x[3] * (2 * x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1,
                                   x[0] * (x[0] + x[1] + x[2]));
    out.jacobian.resize(2, 4);
    out.jacobian.row(0) << x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2];
    out.jacobian.row(1) = 2 * x.transpose();
  }
};

}  // namespace flexplan::testing
