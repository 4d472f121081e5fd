#include "planning/robots/hybrid_serial_parallel/hybrid_redundancy_problem.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "planning/io/problem_file.hpp"

namespace flexplan {
namespace {

ProblemSpec load() {
  return loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/iwr-accuracy.yaml");
}

TEST(HybridRedundancyProblem, TheSplineInterpolatesItsKnots) {
  const HybridRedundancyProblem problem(load());
  const int M = problem.knots();
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(4 * M, 0.1, 0.9);
  const double L = hybridRobotSpec(problem.spec()).seam.length();
  for (int j = 0; j < M; ++j) {
    EXPECT_LT((problem.carriageAt(x, L * j / (M - 1)) - x.segment(4 * j, 4)).norm(), 1e-14) << j;
  }
  // C1 at an inner knot.
  const double s = L / (M - 1), h = 1e-6;
  const Eigen::VectorXd left = (problem.carriageAt(x, s) - problem.carriageAt(x, s - h)) / h;
  const Eigen::VectorXd right = (problem.carriageAt(x, s + h) - problem.carriageAt(x, s)) / h;
  EXPECT_LT((left - right).norm(), 1e-4);
}

TEST(HybridRedundancyProblem, TheStartHoldsThePlatformAtHomeAndEvaluates) {
  const HybridRedundancyProblem problem(load());
  const Eigen::VectorXd x0 = problem.startPoint();
  EXPECT_EQ(x0, problem.carriageFollows());
  const std::vector<HybridSeamSample> samples = problem.seamSamples(x0);
  ASSERT_EQ(static_cast<int>(samples.size()), problem.samples());
  // The seam's start is reachable with the platform exactly at home.
  EXPECT_LT((samples.front().platform.position - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-6);
  NlpEvaluation eval;
  problem.evaluate(x0, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_EQ(eval.constraints.size(), 19 * problem.samples());
  double mean = 0.0;
  for (const HybridSeamSample& s : samples) mean += s.pose_variance / samples.size();
  EXPECT_NEAR(eval.objective, mean, 1e-12 * mean);
  EXPECT_GT(mean, 0.0);
  const RunRecord record = problem.record(x0);
  ASSERT_TRUE(record.ok) << record.message;
  EXPECT_TRUE(record.metrics.count("carriage_follows_objective"));
  EXPECT_NEAR(record.metrics.at("carriage_follows_objective"), eval.objective, 1e-12 * mean);
  // At the start the result is the "carriage follows" resolution: no reduction, equal columns.
  EXPECT_NEAR(record.metrics.at("error_reduction_vs_carriage_follows"), 0.0, 1e-12);
  EXPECT_NEAR(record.metrics.at("carriage_follows_mean_pose_variance"), mean, 1e-12 * mean);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(record.columns.begin(), record.columns.end(), name);
    EXPECT_NE(it, record.columns.end()) << name;
    return record.table.col(it - record.columns.begin());
  };
  EXPECT_LT((col("sigma_p") - col("follows_sigma_p")).norm(), 1e-15);
  EXPECT_NEAR(col("sigma_p").maxCoeff(), record.metrics.at("max_tool_position_std"), 1e-15);
  // The parked carriage leaves the seam to the hexapod: a different error along it.
  EXPECT_GT((col("sigma_p") - col("parked_sigma_p")).norm(), 1e-6);
  // The torch is horizontal along the seam (hexapod axis along −y, its stiff direction): the
  // largest tool position error is vertical, along z.
  EXPECT_EQ(record.metrics.at("largest_tool_position_axis"), 2.0);
  EXPECT_GT(col("sigma_z").minCoeff(), col("sigma_y").maxCoeff());
}

TEST(HybridRedundancyProblem, ASingularGoughStewartIsAFailedEvaluationNotAThrow) {
  const HybridRedundancyProblem problem(load());
  Eigen::VectorXd x = problem.startPoint();
  x.setConstant(std::nan(""));
  NlpEvaluation eval;
  EXPECT_NO_THROW(problem.evaluate(x, false, eval));
  EXPECT_FALSE(eval.ok);
}

}  // namespace
}  // namespace flexplan
