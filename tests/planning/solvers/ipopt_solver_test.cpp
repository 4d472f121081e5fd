#include "planning/solvers/ipopt_solver.hpp"

#include <gtest/gtest.h>

#include "support/test_problems.hpp"
#include "planning/solvers/solver_registry.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace flexplan {
namespace {

using testing::Hs71;
using testing::kHs71Optimum;

SolverSpec ipopt(OptionMap options = {}) {
  SolverSpec spec;
  spec.name = "ipopt";
  spec.options = std::move(options);
  return spec;
}

TEST(Ipopt, SolvesHs71) {
  const Hs71 p;
  const SolveResult r = solveWithIpopt(p, ipopt());
  ASSERT_EQ(r.status, SolveStatus::Solved) << r.message;
  EXPECT_NEAR(r.objective, kHs71Optimum, 1e-6);
  EXPECT_LE(r.max_violation, 1e-6);
  EXPECT_NEAR(r.x[0], 1.0, 1e-5);
  EXPECT_NEAR(r.x[1], 4.743, 1e-3);
  EXPECT_EQ(r.optimizer, "ipopt");
  EXPECT_FALSE(r.history.empty());
  EXPECT_EQ(r.history.front().iteration, 0);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.gradient_evaluations, 0);
  EXPECT_GE(r.evaluations, r.gradient_evaluations);
  EXPECT_NE(r.message.find("Solve_Succeeded"), std::string::npos);
}

TEST(Ipopt, SolvesHs71WithoutGradientsByFiniteDifferences) {
  Hs71 p;
  p.gradients = false;
  const SolveResult r = solveWithIpopt(p, ipopt({{"fd_threads", 2L}}));
  ASSERT_EQ(r.status, SolveStatus::Solved) << r.message;
  EXPECT_NEAR(r.objective, kHs71Optimum, 1e-5);
  // Every gradient costs 2n perturbed model evaluations on top of the base point.
  EXPECT_GE(r.evaluations, r.gradient_evaluations * 9);
}

TEST(Ipopt, PassesOptionsThroughByType) {
  const Hs71 p;
  // long for a numeric option and double for an integer one are converted.
  const SolveResult r = solveWithIpopt(p, ipopt({{"max_iter", 3.0}, {"tol", 1L}, {"mu_strategy", std::string("adaptive")},
                                                  {"print_user_options", false}}));
  EXPECT_LE(r.iterations, 3);
  EXPECT_TRUE(r.status == SolveStatus::MaxIterations || r.status == SolveStatus::Feasible ||
              r.status == SolveStatus::Solved) << r.message;
}

TEST(Ipopt, IterationLimitGivesMaxIterationsOrFeasible) {
  const Hs71 p;
  const SolveResult r = solveWithIpopt(p, ipopt({{"max_iter", 2L}}));
  EXPECT_TRUE(r.status == SolveStatus::MaxIterations || r.status == SolveStatus::Feasible) << r.message;
  EXPECT_NE(r.message.find("Maximum_Iterations_Exceeded"), std::string::npos);
  EXPECT_EQ(r.status == SolveStatus::Feasible, r.max_violation <= 1e-6);
}

TEST(Ipopt, RejectedOptionIsInvalidProblemNamingIt) {
  const Hs71 p;
  const SolveResult unknown = solveWithIpopt(p, ipopt({{"no_such_option", 1L}}));
  EXPECT_EQ(unknown.status, SolveStatus::InvalidProblem);
  EXPECT_NE(unknown.message.find("no_such_option"), std::string::npos);
  const SolveResult bad_value = solveWithIpopt(p, ipopt({{"mu_strategy", std::string("wild")}}));
  EXPECT_EQ(bad_value.status, SolveStatus::InvalidProblem);
  EXPECT_NE(bad_value.message.find("mu_strategy"), std::string::npos);
  EXPECT_THROW(validateIpoptOptions({{"max_iter", std::string("many")}}), std::invalid_argument);
  EXPECT_NO_THROW(validateIpoptOptions({{"max_iter", 5L}, {"fd_threads", 2L}}));
}

TEST(Ipopt, IgnoresAnIpoptOptFileInTheWorkingDirectory) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("flexplan_ipopt_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "ipopt.opt") << "max_iter 1\n";
  const std::filesystem::path previous = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  const Hs71 p;
  const SolveResult r = solveWithIpopt(p, ipopt());
  std::filesystem::current_path(previous);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.status, SolveStatus::Solved) << r.message;
}

TEST(Ipopt, ProgressCallbackCanStop) {
  const Hs71 p;
  int calls = 0;
  const SolveResult r = solveWithIpopt(p, ipopt(), [&](const HistoryEntry&) { return ++calls < 2; });
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(r.history.size(), 2u);
  EXPECT_TRUE(r.status == SolveStatus::MaxIterations || r.status == SolveStatus::Feasible) << r.message;
  EXPECT_NE(r.message.find("User_Requested_Stop"), std::string::npos);
}

TEST(Ipopt, FailedEvaluationsInARegionAreAvoided) {
  Hs71 p;
  p.fail_above = 2.5;  // the optimum has x0 = 1
  const SolveResult r = solveWithIpopt(p, ipopt());
  EXPECT_EQ(r.status, SolveStatus::Solved) << r.message;
  EXPECT_NEAR(r.objective, kHs71Optimum, 1e-5);
}

TEST(Ipopt, FailingEverywhereIsReported) {
  Hs71 p;
  p.fail_above = 0.0;
  const SolveResult r = solveWithIpopt(p, ipopt());
  EXPECT_FALSE(isSuccess(r.status));
  EXPECT_EQ(r.status, SolveStatus::EvaluationFailed) << r.message;
  EXPECT_TRUE(std::isnan(r.objective));  // not Ipopt's stale value
  EXPECT_NE(r.message.find("evaluation(s) failed, the first: x0 too large"), std::string::npos) << r.message;
}

TEST(Ipopt, ExceptionFromEvaluatePropagatesAfterIpoptReturns) {
  Hs71 p;
  p.throw_at = 1;  // at the start point already
  EXPECT_THROW(solveWithIpopt(p, ipopt()), std::domain_error);
  Hs71 later;
  later.throw_at = 12;  // a few iterations in
  EXPECT_THROW(solveWithIpopt(later, ipopt()), std::domain_error);
  Hs71 in_fd;
  in_fd.gradients = false;
  in_fd.throw_at = 5;  // inside a finite-difference gradient
  EXPECT_THROW(solveWithIpopt(in_fd, ipopt()), std::domain_error);
}

TEST(Ipopt, BadProblemIsInvalid) {
  struct Crossed : Hs71 {
    Eigen::VectorXd upperBounds() const override { return Eigen::Vector4d(5, 5, 0, 5); }
  } p;
  const SolveResult r = solveWithIpopt(p, ipopt());
  EXPECT_EQ(r.status, SolveStatus::InvalidProblem);
  EXPECT_NE(r.message.find("x2"), std::string::npos);
}

}  // namespace
}  // namespace flexplan
