#include "planning/nlp/nlp.hpp"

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
  }
  return "Unknown";
}

bool isSuccess(SolveStatus status) {
  return status == SolveStatus::Solved || status == SolveStatus::Feasible;
}

}  // namespace flexplan
