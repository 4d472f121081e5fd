#include "planning/robots/hybrid_serial_parallel/hybrid_accuracy_study.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <numbers>
#include <string>

#include "planning/io/problem_file.hpp"

namespace flexplan {
namespace {

ProblemSpec load() {
  return loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/iwr-accuracy.yaml");
}

TEST(HybridAccuracyStudy, FirstOrderHoldsAtTheRealMagnitudesAndFadesAtLargeOnes) {
  const HybridAccuracyResult r = hybridAccuracyStudy(load(), 8, 3, 20);
  ASSERT_EQ(r.samples.size(), 8u);
  ASSERT_EQ(r.monte_carlo.size(), 4u);
  EXPECT_LT(r.monte_carlo[0].relative_deviation, 1e-2);
  EXPECT_NEAR(r.monte_carlo[0].rms_ratio, 1.0, 0.3);  // 160 draws
  // The neglected terms grow with the errors: the relative deviation scales about linearly.
  for (std::size_t i = 1; i < r.monte_carlo.size(); ++i) {
    EXPECT_GT(r.monte_carlo[i].relative_deviation, r.monte_carlo[i - 1].relative_deviation);
  }
  EXPECT_NEAR(r.monte_carlo[1].relative_deviation / r.monte_carlo[0].relative_deviation, 10.0, 3.0);
  EXPECT_GT(r.carriage_share_position, 0.0);
  EXPECT_LT(r.carriage_share_position, 1.0);
  for (const HybridAccuracySample& s : r.samples) {
    EXPECT_LT((s.first_order.tool - s.first_order.carriage_at_tool - s.first_order.hexapod).norm(),
              1e-18);
    EXPECT_LT((s.exact.tool - s.first_order.tool).norm(), 1e-2 * s.first_order.tool.norm());
    // Independent sources: the variances add.
    EXPECT_NEAR(s.tool_std.squaredNorm(),
                s.carriage_at_tool_std.squaredNorm() + s.hexapod_std.squaredNorm(),
                1e-12 * s.tool_std.squaredNorm());
  }
}

TEST(HybridAccuracyStudy, ReportsTheGoughStewartInItsOwnFrameAndTheAxisMargin) {
  // At the start configuration the carriage end frame is (x, y, z)_own = (x, z, −y)_base, so the
  // hexapod's own-frame deviations are its base-frame ones with y and z swapped.
  Eigen::VectorXd q(10);
  q << 0.2, 0.2, std::numbers::pi / 2, std::numbers::pi / 2, Eigen::VectorXd::Constant(6, 0.5274);
  const HybridAccuracySample s = hybridAccuracyAt(load(), q);
  const Vector6d& own = s.hexapod_own_frame_std;
  const Vector6d& base = s.hexapod_std;
  const double tol = 1e-6 * base.norm();
  EXPECT_NEAR(own(0), base(0), tol);
  EXPECT_NEAR(own(1), base(2), tol);
  EXPECT_NEAR(own(2), base(1), tol);
  EXPECT_NEAR(own(4), base(5), tol);
  // The steep legs make the hexapod stiffest along its own axis.
  EXPECT_LT(own(2), 0.5 * std::min(own(0), own(1)));

  const HybridAccuracyResult r = hybridAccuracyStudy(load(), 6, 2, 1);
  const Eigen::Vector3d p = r.rms_tool_std.head<3>();
  EXPECT_EQ(p(r.largest_axis), p.maxCoeff());
  EXPECT_NEAR(r.largest_axis_margin, 1.0 - p.minCoeff() / p.maxCoeff(), 1e-15);
  EXPECT_GT(r.rms_hexapod_own_frame_std.norm(), 0.0);
}

TEST(HybridAccuracyStudy, WritesItsTablesAndIsReproducible) {
  const ProblemSpec spec = load();
  const HybridAccuracyResult a = hybridAccuracyStudy(spec, 3, 5, 2),
                             b = hybridAccuracyStudy(spec, 3, 5, 2);
  EXPECT_EQ(a.samples[2].q, b.samples[2].q);
  const auto dir = std::filesystem::temp_directory_path() / "flexplan_hybrid_accuracy_test";
  std::filesystem::remove_all(dir);
  writeHybridAccuracy(dir, a);
  for (const char* file : {"samples.csv", "summary.json", "plots.gp"})
    EXPECT_TRUE(std::filesystem::exists(dir / file)) << file;
  EXPECT_FALSE(hybridAccuracySummary(a).empty());
  std::filesystem::remove_all(dir);
  EXPECT_THROW(hybridAccuracyStudy(spec, 0, 1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
