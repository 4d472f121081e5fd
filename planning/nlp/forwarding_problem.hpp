#pragma once
// The base of NLP decorators (a problem that wraps another: a different start, a trace of the
// evaluated points, finite-difference gradients, a lock released around evaluations, ...): every
// NlpProblem method forwards to the inner problem, so a decorator overrides only what it
// changes. Non-owning: the inner problem must outlive the decorator.
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/nlp/nlp.hpp"

namespace flexplan {

class ForwardingProblem : public NlpProblem {
 public:
  explicit ForwardingProblem(const NlpProblem& inner) : inner_(&inner) {}
  /// Throws std::invalid_argument for a null `inner`, naming `decorator`.
  ForwardingProblem(const NlpProblem* inner, const char* decorator) : inner_(inner) {
    if (inner_ == nullptr) throw std::invalid_argument(std::string(decorator) + ": null inner problem");
  }

  std::string name() const override { return inner_->name(); }
  int numVariables() const override { return inner_->numVariables(); }
  int numConstraints() const override { return inner_->numConstraints(); }
  Eigen::VectorXd lowerBounds() const override { return inner_->lowerBounds(); }
  Eigen::VectorXd upperBounds() const override { return inner_->upperBounds(); }
  Eigen::VectorXd startPoint() const override { return inner_->startPoint(); }
  Eigen::VectorXd constraintLower() const override { return inner_->constraintLower(); }
  Eigen::VectorXd constraintUpper() const override { return inner_->constraintUpper(); }
  std::vector<std::string> variableNames() const override { return inner_->variableNames(); }
  std::vector<std::string> constraintNames() const override { return inner_->constraintNames(); }
  bool providesGradients() const override { return inner_->providesGradients(); }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    inner_->evaluate(x, want_gradients, out);
  }

  /// The problem this one decorates.
  const NlpProblem& inner() const { return *inner_; }

 private:
  const NlpProblem* inner_;
};

/// A decorator that reads the inner problem's bounds once, at construction, and answers them
/// from that copy (what a decorator evaluating many points needs for violations anyway).
class BoundedForwardingProblem : public ForwardingProblem {
 public:
  explicit BoundedForwardingProblem(const NlpProblem& inner)
      : ForwardingProblem(inner), bounds_(ProblemBounds::of(inner)) {}
  BoundedForwardingProblem(const NlpProblem* inner, const char* decorator)
      : ForwardingProblem(inner, decorator), bounds_(ProblemBounds::of(*inner)) {}

  Eigen::VectorXd lowerBounds() const override { return bounds_.x_lo; }
  Eigen::VectorXd upperBounds() const override { return bounds_.x_hi; }
  Eigen::VectorXd constraintLower() const override { return bounds_.g_lo; }
  Eigen::VectorXd constraintUpper() const override { return bounds_.g_hi; }
  const ProblemBounds& bounds() const { return bounds_; }

 private:
  ProblemBounds bounds_;
};

}  // namespace flexplan
