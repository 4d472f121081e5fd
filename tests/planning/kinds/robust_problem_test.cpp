// A problem evaluated on model variants (the robustness section), on the flagship arm: the
// loader's grid of variant problems, the stacked constraints, the worst / mean objective equal
// to the variants' own, exact gradients against central differences, the record's worst
// metrics, and variants that change the problem's shape refused.
#include "planning/kinds/robust_problem.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_kind.hpp"
#include "planning/robots/robot_registry.hpp"
#include "support/problem_file_errors.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

const std::string kSeed = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";

ProblemSpec coarseRobust(const std::string& robustness, std::vector<std::string> extra = {}) {
  std::vector<std::string> sets = {"robot.links[0].elements=1", "robot.links[1].elements=1",
                                   "robot.links[2].elements=1", "simulation.output_dt=0.01",
                                   "simulation.rtol=1e-9",      "simulation.atol=1e-11",
                                   "objective.form=direct",     "robustness=" + robustness};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return loadProblemFile(kSeed, sets);
}

const std::string kPayloads = "{vary: {robot.payload.mass: [0.08, 0.12]}}";

NlpEvaluation evaluated(const NlpProblem& problem, const Eigen::VectorXd& x, bool gradients) {
  NlpEvaluation e;
  problem.evaluate(x, gradients, e);
  EXPECT_TRUE(e.ok) << e.error;
  return e;
}

TEST(RobustProblem, TheLoaderBuildsOneVariantPerGridPoint) {
  const ProblemSpec spec =
      coarseRobust("{vary: {robot.payload.mass: [0.08, 0.1, 0.12], robot.damping.alpha: [0, 0.5]}, combine: mean}");
  ASSERT_EQ(spec.robustness.variants.size(), 6u);
  EXPECT_EQ(spec.robustness.combine, "mean");
  EXPECT_EQ(spec.robustness.variant_values[3], (std::vector<double>{0.1, 0.5}));
  const FlexibleChainParams& fourth = flexibleChainParams(*spec.robustness.variants[3]);
  EXPECT_DOUBLE_EQ(fourth.payload_mass, 0.1);
  EXPECT_DOUBLE_EQ(fourth.damping_alpha, 0.5);
  EXPECT_TRUE(spec.robustness.variants[3]->robustness.empty());
  EXPECT_DOUBLE_EQ(flexibleChainParams(spec).payload_mass, 0.10);  // the document's own value
}

TEST(RobustProblem, BadSectionsAreErrorsAtTheirKeys) {
  using flexplan::testing::loadFileError;
  EXPECT_EQ(loadFileError(kSeed, {"robustness={vary: {robot.payload.mass: []}}"}).key_path,
            "robustness.vary.robot.payload.mass");
  EXPECT_EQ(loadFileError(kSeed, {"robustness={combine: mean}"}).key_path, "robustness.vary");
  EXPECT_EQ(loadFileError(kSeed, {"robustness={vary: {a: [1]}, combine: best}"}).key_path, "robustness.combine");
  const ProblemFileError typo = loadFileError(kSeed, {"robustness={vary: {robot.payload.mas: [0.1]}}"});
  EXPECT_THAT(typo.what(), HasSubstr("robustness.vary"));
  const ProblemFileError negative = loadFileError(kSeed, {"robustness={vary: {robot.payload.mass: [-1]}}"});
  EXPECT_THAT(negative.what(), HasSubstr("robustness.vary robot.payload.mass: -1"));
}

TEST(RobustProblem, ConstraintsStackAndTheWorstObjectiveIsTheLargestVariants) {
  const ProblemSpec spec = coarseRobust(kPayloads);
  const auto robust = makePlanningProblem(spec);
  const auto light = makePlanningProblem(*spec.robustness.variants[0]);
  const auto heavy = makePlanningProblem(*spec.robustness.variants[1]);
  ASSERT_EQ(robust->numConstraints(), 2 * light->numConstraints());
  EXPECT_EQ(robust->constraintNames().front(), light->constraintNames().front() + "@v1");
  EXPECT_EQ(robust->constraintNames().back(), light->constraintNames().back() + "@v2");
  const Eigen::VectorXd x = robust->startPoint();
  const NlpEvaluation r = evaluated(*robust, x, false);
  const NlpEvaluation a = evaluated(*light, x, false), b = evaluated(*heavy, x, false);
  EXPECT_DOUBLE_EQ(r.objective, std::max(a.objective, b.objective));
  EXPECT_EQ(r.constraints.head(a.constraints.size()), a.constraints);
  EXPECT_EQ(r.constraints.tail(b.constraints.size()), b.constraints);
  const auto mean = makePlanningProblem(coarseRobust("{vary: {robot.payload.mass: [0.08, 0.12]}, combine: mean}"));
  EXPECT_DOUBLE_EQ(evaluated(*mean, x, false).objective, 0.5 * (a.objective + b.objective));
}

TEST(RobustProblem, GradientsAgreeWithCentralDifferences) {
  for (const char* combine : {"worst", "mean"}) {
    // The kind's own settings for a derivative check (BDF5, sensitivities in the error test).
    const auto problem = makePlanningProblem(
        coarseRobust(std::string("{vary: {robot.payload.mass: [0.06, 0.14]}, combine: ") + combine + "}",
                     {"simulation.rtol=1e-10", "simulation.atol=1e-12", "simulation.method=bdf",
                      "simulation.max_order=5", "simulation.sensitivity.error_control=true"}));
    ASSERT_TRUE(problem->providesGradients());
    Eigen::VectorXd x = problem->startPoint();
    x[1] += 0.05;
    const NlpEvaluation e = evaluated(*problem, x, true);
    ASSERT_TRUE(e.has_gradients);
    for (int i = 0; i < problem->numVariables(); ++i) {
      const double h = 1e-6;
      Eigen::VectorXd up = x, down = x;
      up[i] += h;
      down[i] -= h;
      const NlpEvaluation p = evaluated(*problem, up, false), m = evaluated(*problem, down, false);
      const double fd = (p.objective - m.objective) / (2 * h);
      EXPECT_NEAR(e.gradient[i], fd, 1e-3 * std::max(std::abs(fd), 1e-6)) << combine << " x" << i;
      const Eigen::VectorXd column = (p.constraints - m.constraints) / (2 * h);
      const double scale = std::max(column.cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LE((e.jacobian.col(i) - column).cwiseAbs().maxCoeff(), 1e-3 * scale) << combine << " x" << i;
    }
  }
}

TEST(RobustProblem, TheRecordIsTheNominalsWithTheWorstOverTheVariants) {
  const ProblemSpec spec = coarseRobust(kPayloads);
  const auto robust = makePlanningProblem(spec);
  const Eigen::VectorXd x = robust->startPoint();
  const RunRecord rec = robust->record(x);
  const RunRecord light = makePlanningProblem(*spec.robustness.variants[0])->record(x);
  const RunRecord heavy = makePlanningProblem(*spec.robustness.variants[1])->record(x);
  EXPECT_DOUBLE_EQ(rec.metrics.at("worst_residual_tip_deflection"),
                   std::max(light.metrics.at("residual_tip_deflection"), heavy.metrics.at("residual_tip_deflection")));
  EXPECT_DOUBLE_EQ(rec.metrics.at("v2_residual_tip_deflection"), heavy.metrics.at("residual_tip_deflection"));
  EXPECT_DOUBLE_EQ(rec.metrics.at("robustness_variants"), 2.0);
  EXPECT_NE(std::find(rec.table_metrics.begin(), rec.table_metrics.end(), "worst_residual_tip_deflection"),
            rec.table_metrics.end());
}

TEST(RobustProblem, VariantsThatChangeTheProblemsShapeAreRefused) {
  // The epigraph form has one row per sample of the window: a longer settling window adds rows.
  EXPECT_THROW(makePlanningProblem(coarseRobust("{vary: {objective.settle_time: [0, 0.5]}}", {"objective.form=epigraph"})),
               std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
