// The contract every robot kind keeps, checked on every registered kind and every named problem
// file (a factory-style matrix): the file loads, its problem poses and evaluates at the start,
// gradients agree with finite differences where the kind provides them, the record has the kind's
// documented columns, the run folder gets its plots, and a 2-iteration solve by each optimizer
// returns a status.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/io/problem_search.hpp"
#include "planning/io/run_output.hpp"
#include "planning/nlp/gradient_check.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/kinds/inspection.hpp"

namespace flexplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::vector<std::string> problemNames() { return listProblems({FLEXPLAN_TEST_PROBLEMS}); }

ProblemSpec load(const std::string& name, const std::vector<std::string>& sets = {}) {
  return loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/" + name + ".yaml", sets);
}

class ProblemContract : public ::testing::TestWithParam<std::string> {};

TEST_P(ProblemContract, LoadsPosesAndEvaluatesTheStart) {
  const ProblemSpec spec = load(GetParam());
  const RobotKind& kind = robotKind(spec.robot_type);
  const auto problem = makePlanningProblem(spec);
  const int n = problem->numVariables(), m = problem->numConstraints();
  EXPECT_EQ(problem->lowerBounds().size(), n);
  EXPECT_EQ(problem->upperBounds().size(), n);
  EXPECT_EQ(problem->constraintNames().size(), static_cast<std::size_t>(m));
  EXPECT_EQ(problem->constraintLower().size(), m);
  EXPECT_TRUE((problem->constraintLower().array() <= problem->constraintUpper().array()).all());
  const Eigen::VectorXd x0 = problem->startPoint();
  EXPECT_TRUE((x0.array() >= problem->lowerBounds().array()).all());
  EXPECT_TRUE((x0.array() <= problem->upperBounds().array()).all());
  NlpEvaluation eval;
  problem->evaluate(x0, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_TRUE(std::isfinite(eval.objective));
  EXPECT_EQ(eval.constraints.size(), m);
  EXPECT_TRUE(std::find(kind.rules.objectives.begin(), kind.rules.objectives.end(), spec.objective.type) !=
              kind.rules.objectives.end());
}

TEST_P(ProblemContract, OwnGradientsAgreeWithFiniteDifferences) {
  const ProblemSpec spec = load(GetParam());
  const auto problem = makePlanningProblem(spec);
  if (!problem->providesGradients()) GTEST_SKIP() << spec.robot_type << " leaves gradients to the solvers";
  const RobotKind& kind = robotKind(spec.robot_type);
  ASSERT_TRUE(kind.gradientCheckOverrides) << "a kind with gradients says how to check them cheaply";
  const auto checked = makePlanningProblem(load(GetParam(), kind.gradientCheckOverrides(spec)));
  // A contract check: it catches a wrong derivative (errors of order one). The kinds' own tests
  // hold the precise tolerances. 1e-2, not tighter: on the B-spline settle problem the worst entry
  // (a torque sample outside the perturbed control point's support, moved only through the
  // elastic response) is 1.8e-4 against a block scale of 3.5, where the check's 1e-6 step turns
  // the integrator's 1e-10 relative noise into 1e-5 of difference error: e = 3.3e-3.
  GradientCheckOptions options;
  options.tolerance = 1e-2;
  options.threads = 2;
  const GradientCheckReport report = checkGradients(*checked, checked->startPoint(), options);
  EXPECT_TRUE(report.passed) << formatGradientReport(report);
}

TEST_P(ProblemContract, RecordHasTheKindsColumnsAndTheRunFolderItsPlots) {
  const ProblemSpec spec = load(GetParam());
  const RobotKind& kind = robotKind(spec.robot_type);
  const auto problem = makePlanningProblem(spec);
  const RunRecord record = problem->record(problem->startPoint());
  ASSERT_TRUE(record.ok) << record.message;
  EXPECT_EQ(record.columns, kind.recordColumns(spec));
  EXPECT_EQ(record.table.cols(), static_cast<Eigen::Index>(record.columns.size()));
  EXPECT_GT(record.table.rows(), 1);
  EXPECT_EQ(record.planar, kind.rules.planar);
  const fs::path dir = fs::temp_directory_path() / ("flexplan_contract_" + GetParam());
  fs::remove_all(dir);
  SolveResult result;
  result.status = SolveStatus::Feasible;
  result.x = problem->startPoint();
  const PlotReport plots = writeSolveRunFolder(dir, spec, *problem, result, record, true);
  EXPECT_TRUE(plots.warnings.empty()) << plots.warnings.front();
  for (const char* file : {"trajectory.csv", "summary.json", "history.csv", "joint1.png", "frames.png"}) {
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  }
  fs::remove_all(dir);
}

bool registered(const std::string& optimizer) {
  try {
    solverBackend(optimizer);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

struct Budget {
  std::string optimizer;
  std::string options;
};

TEST_P(ProblemContract, ATwoIterationSolveByEachOptimizerReturnsAStatus) {
  for (const Budget& b : {Budget{"ipopt", "{max_iter: 2}"}, Budget{"nlopt:LD_SLSQP", "{maxeval: 2}"},
                          Budget{"nlopt:LN_COBYLA", "{maxeval: 4}"},
                          Budget{"ga", "{population: 4, generations: 2, threads: 1}"},
                          Budget{"pagmo:sga", "{population: 4, generations: 2}"},
                          Budget{"pagmo:gaco", "{population: 4, generations: 2}"},
                          Budget{"hybrid:ga+nlopt:LD_SLSQP", "{global.population: 4, global.generations: 1, "
                                                             "global.threads: 1, local.maxeval: 2, starts: 1}"}}) {
    if (!registered(b.optimizer)) continue;  // an optional back-end flexplan was built without
    SCOPED_TRACE(b.optimizer);
    const ProblemSpec spec = load(GetParam(), {"optimizer.name=" + b.optimizer, "optimizer.options=" + b.options});
    const auto problem = makePlanningProblem(spec);
    const SolveResult result = solve(*problem, spec.optimizer);
    EXPECT_NE(result.status, SolveStatus::InvalidProblem) << result.message;
    EXPECT_NE(result.status, SolveStatus::SolverError) << result.message;
    EXPECT_EQ(result.x.size(), problem->numVariables());
    EXPECT_GT(result.evaluations, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(NamedProblems, ProblemContract, ::testing::ValuesIn(problemNames()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           std::string name = param_info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace flexplan
