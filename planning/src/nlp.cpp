#include "flexplan/planning/nlp.hpp"

#include <cmath>
#include <stdexcept>
#include <string_view>

#include "flexplan/planning/ga_solver.hpp"
#include "flexplan/planning/ipopt_solver.hpp"
#include "flexplan/planning/nlopt_solver.hpp"
#include "flexplan/planning/nlp_tools.hpp"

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

constexpr std::string_view kNloptPrefix = "nlopt:";

bool isNlopt(const std::string& name) { return name.rfind(kNloptPrefix, 0) == 0; }

std::string validNames() {
  std::string names = "ipopt, ga, nlopt:<ALGORITHM> with <ALGORITHM> one of";
  for (const std::string& a : nloptAlgorithmNames()) names += " " + a;
  return names + " (AUGLAG, AUGLAG_EQ, G_MLSL and G_MLSL_LDS take a local one: nlopt:AUGLAG:LD_LBFGS)";
}

[[noreturn]] void throwUnknownName(const std::string& name) {
  throw std::invalid_argument("unknown optimizer '" + name + "'; valid names: " + validNames());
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

void SolverSpec::validate() const {
  if (!(max_violation >= 0.0) || !std::isfinite(max_violation)) {
    throw std::invalid_argument("solver '" + name + "': max_violation must be finite and >= 0, got " +
                                std::to_string(max_violation));
  }
  if (name == "ipopt") {
    validateIpoptOptions(options);
  } else if (name == "ga") {
    GaOptions::fromOptions(options);
  } else if (isNlopt(name)) {
    validateNloptSpec(*this);  // throws for an unknown algorithm as well
  } else {
    throwUnknownName(name);
  }
}

bool usesGradients(const std::string& optimizer_name) {
  if (optimizer_name == "ipopt") return true;
  if (!isNlopt(optimizer_name)) return false;
  // "nlopt:LD_SLSQP", "nlopt:AUGLAG:LD_LBFGS", "nlopt:G_MLSL_LDS:LD_MMA": any gradient part.
  for (std::size_t at = optimizer_name.find(':'); at != std::string::npos;
       at = optimizer_name.find(':', at + 1)) {
    const std::string part = optimizer_name.substr(at + 1, 3);
    if (part == "LD_" || part == "GD_") return true;
  }
  return false;
}

SolveResult solve(const NlpProblem& problem, const SolverSpec& spec, const ProgressCallback& progress) {
  if (spec.name == "ipopt") return solveWithIpopt(problem, spec, progress);
  if (spec.name == "ga") return solveWithGa(problem, spec, progress);
  // Throws std::invalid_argument listing the NLopt algorithms for an unknown one.
  if (isNlopt(spec.name)) return solveWithNlopt(problem, spec, progress);
  throwUnknownName(spec.name);
}

}  // namespace flexplan
