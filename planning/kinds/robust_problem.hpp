#pragma once
// A planning problem evaluated on every variant of the model (the problem file's robustness
// section): the same decision vector x (n) poses one member problem per variant, all of the
// same kind and with the same variables.
//   objective  worst: f = max_k f_k (gradient of the first argmax, a one-sided derivative where
//              the argmax switches); mean: f = Σ_k f_k / N (smooth)
//   constraints the members' rows stacked, variant-major (m × N rows, named <row>@v<k+1>): a
//              plan is feasible only when it is feasible on every variant
//   gradients  exact when every member provides its own (the stacked Jacobians, the objective's
//              rule above); members are evaluated in parallel threads
// The epigraph form of a peak objective composes into the min-max: the members share the bound
// variable s, so s bounds the peak of every variant and f = max_k s = s.
// record(x) is the nominal problem's (the document's own values) with the worst (largest) value
// over the variants of each of its table metrics added as "worst_<metric>".
#include <memory>
#include <string>
#include <vector>

#include "planning/kinds/planning_problem.hpp"

namespace flexplan {

class RobustPlanningProblem final : public PlanningProblem {
 public:
  /// spec: the document (its robustness section says how to combine); nominal: the problem of
  /// the document's own values; members: one per spec.robustness.variants entry, in that order.
  /// Throws std::invalid_argument when there are no members, or a member's variables or
  /// constraint rows differ from the nominal's (a varied key that changes the problem's shape).
  RobustPlanningProblem(const ProblemSpec& spec, std::unique_ptr<PlanningProblem> nominal,
                        std::vector<std::unique_ptr<PlanningProblem>> members);

  const std::vector<DecisionVariable>& variables() const override { return nominal_->variables(); }
  int numConstraints() const override { return static_cast<int>(members_.size()) * rows_; }
  Eigen::VectorXd constraintLower() const override { return lower_; }
  Eigen::VectorXd constraintUpper() const override { return upper_; }
  std::vector<std::string> constraintNames() const override { return names_; }
  bool providesGradients() const override { return gradients_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;
  RunRecord record(const Eigen::VectorXd& x) const override;

  int variantCount() const { return static_cast<int>(members_.size()); }
  const PlanningProblem& member(int k) const { return *members_[static_cast<std::size_t>(k)]; }

 private:
  void requireSameShape(const PlanningProblem& member, int k) const;
  void combineObjective(const std::vector<NlpEvaluation>& evaluations, bool gradients, NlpEvaluation& out) const;

  std::unique_ptr<PlanningProblem> nominal_;
  std::vector<std::unique_ptr<PlanningProblem>> members_;
  bool worst_ = true;
  bool gradients_ = false;
  int rows_ = 0;  ///< rows per member
  Eigen::VectorXd lower_, upper_;
  std::vector<std::string> names_;
};

}  // namespace flexplan
