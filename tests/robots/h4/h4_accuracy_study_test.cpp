// The H4 accuracy study behind `flexplan accuracy`: the table's shape and the redundant sensor's
// effect on a small Monte Carlo budget.
#include "planning/robots/h4/h4_accuracy_study.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "planning/io/problem_file.hpp"

namespace flexplan {
namespace {

const std::string kAccuracy = std::string(FLEXPLAN_TEST_PROBLEMS) + "/h4-accuracy.yaml";

std::map<std::string, double> metrics(const AccuracyReport& r) {
  return {r.metrics.begin(), r.metrics.end()};
}

TEST(H4AccuracyStudy, RedundantSensorCutsTheThetaErrorAndTheQuadraticError) {
  AccuracyQuery query;
  query.samples = 40;
  query.robots = 3;
  const AccuracyReport report = h4AccuracyStudy(loadProblemFile(kAccuracy), query);
  ASSERT_EQ(report.tables.size(), 1u);
  const AccuracyTable& t = report.tables[0];
  EXPECT_EQ(t.values.rows(), 5);
  EXPECT_EQ(t.values.cols(), 8);
  EXPECT_EQ(report.samples.values.rows(), 120);
  // θ row: the redundant loop's sum of squares is far below the usual one.
  EXPECT_LT(t.values(3, 6), 0.1 * t.values(3, 2));
  const auto m = metrics(report);
  EXPECT_GT(m.at("quadratic_error_fall_percent"), 0.0);
  EXPECT_GT(m.at("theta_quadratic_error_fall_percent"), 90.0);
  EXPECT_LT(m.at("theta_rms_factor_seen"), 0.2);
}

TEST(H4AccuracyStudy, OneConfigurationAndSeedsAreReproducible) {
  const ProblemSpec spec = loadProblemFile(kAccuracy);
  AccuracyQuery query;
  query.q = Eigen::Vector4d(2.3, 2.3, 2.2, 2.2);
  query.robots = 2;
  const AccuracyReport a = h4AccuracyStudy(spec, query), b = h4AccuracyStudy(spec, query);
  EXPECT_EQ(a.samples.values.rows(), 2);
  EXPECT_EQ(a.samples.values, b.samples.values);
  query.seed = 99;
  EXPECT_NE(h4AccuracyStudy(spec, query).samples.values, a.samples.values);
  query.q = Eigen::Vector3d(1, 2, 3);
  EXPECT_THROW(h4AccuracyStudy(spec, query), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
