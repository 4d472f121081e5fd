// The hexapod's planning problems: the circle's time law and the point-to-point motion, their
// constraints, records and the forward-dynamics replay of the planned forces.
#include "planning/robots/gough_stewart/gough_stewart_problem.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "planning/io/problem_file.hpp"

namespace flexplan {
namespace {

const std::string kCircle = std::string(FLEXPLAN_TEST_PROBLEMS) + "/palida-circle.yaml";
const std::string kPointToPoint =
    std::string(FLEXPLAN_TEST_PROBLEMS) + "/palida-point-to-point.yaml";

TEST(GoughStewartProblem, CircleRunsRoundThePathAtRestAtBothEnds) {
  const ProblemSpec spec = loadProblemFile(kCircle);
  const GoughStewartProblem problem(spec, Formulation{});
  const Eigen::VectorXd x = problem.startPoint();
  const GoughStewartMotion m = problem.sample(x);
  const auto K = static_cast<Eigen::Index>(m.times.size());
  EXPECT_LT((m.pose.col(0) - m.pose.col(K - 1)).norm(), 1e-12);
  EXPECT_LT(m.twist.col(0).norm() + m.twist.col(K - 1).norm(), 1e-12);
  const GoughStewartRobotSpec& robot = goughStewartSpec(spec);
  for (Eigen::Index k = 0; k < K; ++k) {
    const Eigen::Vector3d offset = m.pose.col(k).head<3>() - robot.path.center;
    EXPECT_NEAR(offset.norm(), robot.path.radius, 1e-12);
    // In the inclined plane: the normal is Rx(inclination) e_z.
    const Eigen::Vector3d normal(0.0, -std::sin(robot.path.inclination),
                                 std::cos(robot.path.inclination));
    EXPECT_NEAR(offset.dot(normal), 0.0, 1e-12);
  }
  NlpEvaluation out;
  problem.evaluate(x, false, out);
  ASSERT_TRUE(out.ok) << out.error;
  EXPECT_NEAR(out.objective, m.times.back(), 1e-12);
  const std::vector<std::string> names = problem.constraintNames();
  const auto speed = std::find(names.begin(), names.end(), "speed_peak") - names.begin();
  EXPECT_NEAR(out.constraints(speed), m.speed.maxCoeff(), 1e-12);
}

TEST(GoughStewartProblem, PointToPointRecordReplaysThePlannedForces) {
  const ProblemSpec spec = loadProblemFile(
      kPointToPoint, {"simulation.output_dt=0.01", "simulation.constraint_dt=0.01"});
  const GoughStewartProblem problem(spec, Formulation{});
  const Eigen::VectorXd x = problem.startPoint();
  const RunRecord record = problem.record(x);
  EXPECT_TRUE(record.message.empty()) << record.message;
  EXPECT_EQ(record.columns, goughStewartRecordColumns());
  EXPECT_EQ(record.table.cols(), static_cast<Eigen::Index>(record.columns.size()));
  EXPECT_LT(record.metrics.at("replay_error"), 1e-5);
  EXPECT_FALSE(record.planar);
  EXPECT_EQ(record.frames.size(), 6u);
  // Q = inertial + gravity + friction in every row.
  const int q = 1 + 12 + 24;
  const Eigen::MatrixXd parts = record.table.middleCols(q + 6, 6) +
                                record.table.middleCols(q + 12, 6) +
                                record.table.middleCols(q + 18, 6);
  EXPECT_LT((record.table.middleCols(q, 6) - parts).cwiseAbs().maxCoeff(), 1e-9);
  NlpEvaluation out;
  problem.evaluate(x, false, out);
  ASSERT_TRUE(out.ok) << out.error;
  EXPECT_NEAR(out.objective, spec.objective.scale * record.metrics.at("objective"), 1e-9);
}

}  // namespace
}  // namespace flexplan
