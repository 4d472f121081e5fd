#include "planning/robots/hybrid_serial_parallel/hybrid_accuracy_study.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "planning/io/problem_file.hpp"

namespace flexplan {
namespace {

ProblemSpec load() {
  return loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/iwr-accuracy.yaml", {});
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
