#include "planning/nlp/nlp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string_view>

#include "planning/nlp/nlp_tools.hpp"

namespace flexplan {

Eigen::VectorXd NlpProblem::constraintLower() const {
  return Eigen::VectorXd::Constant(numConstraints(), -kInfinity);
}

Eigen::VectorXd NlpProblem::constraintUpper() const {
  return Eigen::VectorXd::Zero(numConstraints());
}

namespace {

std::vector<std::string> numberedNames(const char* prefix, int count) {
  std::vector<std::string> names;
  names.reserve(size_t(std::max(count, 0)));
  for (int i = 0; i < count; ++i) names.push_back(prefix + std::to_string(i));
  return names;
}

}  // namespace

std::vector<std::string> NlpProblem::variableNames() const {
  return numberedNames("x", numVariables());
}

std::vector<std::string> NlpProblem::constraintNames() const {
  return numberedNames("g", numConstraints());
}

ProblemBounds ProblemBounds::of(const NlpProblem& problem) {
  return {problem.lowerBounds(), problem.upperBounds(), problem.constraintLower(),
          problem.constraintUpper()};
}

double ProblemBounds::violation(const Eigen::VectorXd& x, const NlpEvaluation& eval) const {
  constexpr double inf = kInfinity;
  if (!eval.ok || eval.constraints.size() != g_lo.size() || x.size() != x_lo.size()) return inf;
  double worst = 0.0;
  // Written so that a NaN anywhere makes the point infinitely violated (NaN comparisons are false).
  auto account = [&worst](double below, double above) {
    if (std::isnan(below) || std::isnan(above)) worst = inf;
    worst = std::max({worst, below, above});
  };
  for (Eigen::Index i = 0; i < x.size(); ++i) account(x_lo[i] - x[i], x[i] - x_hi[i]);
  for (Eigen::Index j = 0; j < g_lo.size(); ++j) {
    const double g = eval.constraints[j];
    if (std::isnan(g)) return inf;
    account(std::isfinite(g_lo[j]) ? g_lo[j] - g : 0.0, std::isfinite(g_hi[j]) ? g - g_hi[j] : 0.0);
  }
  return worst;
}

double maxViolation(const NlpProblem& problem, const Eigen::VectorXd& x, const NlpEvaluation& eval) {
  return ProblemBounds::of(problem).violation(x, eval);
}

const char* toString(SolveStatus status) {
  switch (status) {
    case SolveStatus::Solved: return "Solved";
    case SolveStatus::Feasible: return "Feasible";
    case SolveStatus::MaxIterations: return "MaxIterations";
    case SolveStatus::Infeasible: return "Infeasible";
    case SolveStatus::EvaluationFailed: return "EvaluationFailed";
    case SolveStatus::InvalidProblem: return "InvalidProblem";
    case SolveStatus::SolverError: return "SolverError";
    case SolveStatus::Stalled: return "Stalled";
  }
  return "Unknown";
}

bool isSuccess(SolveStatus status) {
  return status == SolveStatus::Solved || status == SolveStatus::Feasible;
}

}  // namespace flexplan
