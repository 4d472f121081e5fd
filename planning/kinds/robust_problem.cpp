#include "planning/kinds/robust_problem.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <thread>

namespace flexplan {

RobustPlanningProblem::RobustPlanningProblem(const ProblemSpec& spec, std::unique_ptr<PlanningProblem> nominal,
                                             std::vector<std::unique_ptr<PlanningProblem>> members)
    : PlanningProblem(spec), nominal_(std::move(nominal)), members_(std::move(members)) {
  if (!nominal_ || members_.empty()) throw std::invalid_argument("robustness: no model variants to evaluate");
  worst_ = spec.robustness.combine != "mean";
  rows_ = nominal_->numConstraints();
  gradients_ = true;
  const std::vector<std::string> rows = nominal_->constraintNames();
  lower_.resize(numConstraints());
  upper_.resize(numConstraints());
  for (int k = 0; k < variantCount(); ++k) {
    requireSameShape(*members_[static_cast<std::size_t>(k)], k);
    gradients_ = gradients_ && members_[static_cast<std::size_t>(k)]->providesGradients();
    lower_.segment(k * rows_, rows_) = members_[static_cast<std::size_t>(k)]->constraintLower();
    upper_.segment(k * rows_, rows_) = members_[static_cast<std::size_t>(k)]->constraintUpper();
    for (const std::string& row : rows) names_.push_back(fmt::format("{}@v{}", row, k + 1));
  }
}

void RobustPlanningProblem::requireSameShape(const PlanningProblem& member, int k) const {
  if (member.variableNames() != nominal_->variableNames()) {
    throw std::invalid_argument(fmt::format(
        "robustness.vary: variant {} has other decision variables than the problem ({} against {}); vary "
        "model values, not the task's shape",
        k + 1, member.numVariables(), nominal_->numVariables()));
  }
  if (member.constraintNames() != nominal_->constraintNames()) {
    throw std::invalid_argument(fmt::format(
        "robustness.vary: variant {} has other constraint rows than the problem ({} against {}); vary model "
        "values, not the task's shape",
        k + 1, member.numConstraints(), nominal_->numConstraints()));
  }
}

void RobustPlanningProblem::combineObjective(const std::vector<NlpEvaluation>& evaluations, bool gradients,
                                             NlpEvaluation& out) const {
  if (worst_) {
    const auto worst = std::max_element(evaluations.begin(), evaluations.end(),
                                        [](const NlpEvaluation& a, const NlpEvaluation& b) {
                                          return a.objective < b.objective;
                                        });
    out.objective = worst->objective;
    if (gradients) out.gradient = worst->gradient;
    return;
  }
  const double n = static_cast<double>(evaluations.size());
  out.objective = 0.0;
  if (gradients) out.gradient.setZero(numVariables());
  for (const NlpEvaluation& e : evaluations) {
    out.objective += e.objective / n;
    if (gradients) out.gradient += e.gradient / n;
  }
}

void RobustPlanningProblem::evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const {
  std::vector<NlpEvaluation> evaluations(members_.size());
  {
    // The calling thread takes the first variant; the others run beside it. jthreads join on
    // scope exit, and evaluate() never throws (NlpProblem's contract), so nothing escapes them.
    std::vector<std::jthread> threads;
    for (std::size_t k = 1; k < members_.size(); ++k) {
      threads.emplace_back([&, k] { members_[k]->evaluate(x, want_gradients, evaluations[k]); });
    }
    members_[0]->evaluate(x, want_gradients, evaluations[0]);
  }
  out.ok = true;
  out.error.clear();
  out.constraints.resize(numConstraints());
  bool gradients = want_gradients && gradients_;
  for (std::size_t k = 0; k < evaluations.size(); ++k) {
    const NlpEvaluation& e = evaluations[k];
    if (!e.ok) {
      out.ok = false;
      out.error = fmt::format("robustness variant {}: {}", k + 1, e.error);
      out.has_gradients = false;
      return;
    }
    gradients = gradients && e.has_gradients;
    out.constraints.segment(static_cast<Eigen::Index>(k) * rows_, rows_) = e.constraints;
  }
  if (gradients) {
    out.jacobian.resize(numConstraints(), numVariables());
    for (std::size_t k = 0; k < evaluations.size(); ++k) {
      out.jacobian.middleRows(static_cast<Eigen::Index>(k) * rows_, rows_) = evaluations[k].jacobian;
    }
  }
  combineObjective(evaluations, gradients, out);
  out.has_gradients = gradients;
}

RunRecord RobustPlanningProblem::record(const Eigen::VectorXd& x) const {
  nominal_->setDrawing(drawing());
  RunRecord rec = nominal_->record(x);
  const std::vector<std::string> metrics = rec.table_metrics;
  for (std::size_t k = 0; k < members_.size(); ++k) {
    const RunRecord variant = members_[k]->record(x);
    for (const std::string& metric : metrics) {
      const auto it = variant.metrics.find(metric);
      if (it == variant.metrics.end()) continue;
      double& worst = rec.metrics.try_emplace("worst_" + metric, it->second).first->second;
      worst = std::max(worst, it->second);
    }
    for (const auto& [name, value] : variant.metrics) {
      if (std::find(metrics.begin(), metrics.end(), name) != metrics.end()) {
        rec.metrics[fmt::format("v{}_{}", k + 1, name)] = value;
      }
    }
  }
  for (const std::string& metric : metrics) {
    if (rec.metrics.count("worst_" + metric) > 0) rec.table_metrics.push_back("worst_" + metric);
  }
  rec.metrics["robustness_variants"] = static_cast<double>(members_.size());
  return rec;
}

}  // namespace flexplan
