// Input-shaping baselines of the seed arm: every shaper at every posture is simulated with the
// problem's model; shaping on the posture's own mode leaves less residual vibration than the
// unshaped quintic, and a plan's row reproduces the record of the same x.
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_baselines.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "planning/io/problem_file.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_problem.hpp"

namespace flexplan {
namespace {

const std::string kSeed = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";

ProblemSpec coarse(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets = {"robot.links[0].elements=2", "robot.links[1].elements=2",
                                   "robot.links[2].elements=2", "simulation.output_dt=0.005",
                                   "simulation.rtol=1e-6",      "simulation.atol=1e-8",
                                   "objective.form=direct"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return loadProblemFile(kSeed, sets);
}

const BaselineRun& named(const BaselineReport& r, const std::string& name) {
  const auto it = std::find_if(r.runs.begin(), r.runs.end(),
                               [&](const BaselineRun& b) { return b.name == name; });
  if (it == r.runs.end()) throw std::out_of_range(name);
  return *it;
}

TEST(PlanarFlexibleChainBaselines, ShapersCutTheResidualVibrationOfTheQuintic) {
  const BaselineReport r = armBaselines(coarse(), {});
  ASSERT_EQ(r.runs.size(), 13u);  // quintic + 4 shapers x 3 postures
  ASSERT_EQ(r.columns[1].key, "residual_tip_deflection");
  const BaselineRun& quintic = named(r, "quintic");
  ASSERT_TRUE(quintic.ok) << quintic.message;
  EXPECT_DOUBLE_EQ(quintic.values[2], 2.0);
  const double unshaped = quintic.values[1];
  EXPECT_GT(unshaped, 1e-5);
  for (const char* type : {"ZV", "ZVD", "ZVDD", "EI"}) {
    // At the goal posture the arm rests in after arrival, the designed mode is the one left.
    const BaselineRun& goal = named(r, std::string(type) + "@goal");
    ASSERT_TRUE(goal.ok) << goal.name << ": " << goal.message;
    EXPECT_GT(goal.values[2], 2.0) << goal.name << ": a shaper delays the arrival";
    EXPECT_LT(goal.values[1], unshaped) << goal.name;
  }
  // Shapers add delay in the order ZV < ZVD = EI < ZVDD.
  EXPECT_LT(named(r, "ZV@mid").values[2], named(r, "ZVD@mid").values[2]);
  EXPECT_DOUBLE_EQ(named(r, "ZVD@mid").values[2], named(r, "EI@mid").values[2]);
  EXPECT_LT(named(r, "ZVD@mid").values[2], named(r, "ZVDD@mid").values[2]);
  EXPECT_EQ(quintic.t.size(), quintic.signal.size());
  EXPECT_NEAR(quintic.t[quintic.t.size() - 1], 3.0, 1e-9);  // arrival + the 1 s window
}

TEST(PlanarFlexibleChainBaselines, ThePlanRowAgreesWithTheRecordOfItsPoint) {
  const ProblemSpec spec = coarse({"simulation.residual_window=0.5"});
  const PlanarFlexibleChainProblem problem(spec);
  Eigen::VectorXd x = problem.startPoint();
  x[1] += 0.05;  // any plan other than the start
  BaselineQuery q;
  q.plan_x = x;
  q.modes = 2;
  const BaselineReport r = armBaselines(spec, q);
  const BaselineRun& plan = r.runs.back();
  EXPECT_EQ(plan.name, "optimized");
  const RunRecord rec = problem.record(x);
  EXPECT_NEAR(plan.values[0], rec.metrics.at("peak_tip_deflection"), 1e-12);
  EXPECT_NEAR(plan.values[1], rec.metrics.at("residual_tip_deflection"), 1e-12);
  EXPECT_NEAR(plan.values[3], rec.metrics.at("peak_abs_tau1"), 1e-12);
  // Two-mode shapers are the convolution: ZV on two modes has four impulses.
  EXPECT_NE(named(r, "ZV@mid").description.find("4 impulses"), std::string::npos)
      << named(r, "ZV@mid").description;
}

TEST(PlanarFlexibleChainBaselines, BadQueriesAreRefused) {
  BaselineQuery q;
  q.modes = 0;
  EXPECT_THROW(armBaselines(coarse(), q), std::invalid_argument);
  q.modes = 1;
  q.plan_x = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(armBaselines(coarse(), q), std::invalid_argument);
  EXPECT_THROW(armBaselines(coarse({"simulation.residual_window=0"}), {}), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
