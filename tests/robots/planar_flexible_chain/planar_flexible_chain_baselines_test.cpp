// Input-shaping baselines of the seed arm: every shaper at every posture is simulated with the
// problem's model; shaping on the posture's own mode leaves less residual vibration than the
// unshaped quintic, and a plan's row reproduces the record of the same x.
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_baselines.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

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

// One link of one element at a small angle: a single lightly coupled mode (3.6 Hz; the second at
// 79 Hz is barely excited), where a shaper's analytic property holds.
ProblemSpec singleModeArm() {
  return loadProblemText(R"(name: one-link
robot:
  type: planar_flexible_chain
  gravity: [0, 0]
  damping: {alpha: 0, beta: 0}
  joints: [{hub_inertia: 2.0e-3}]
  links:
    - {length: 0.5, elements: 1, youngs_modulus: 7.1e10, shear_modulus: 2.7e10, density: 2700,
       section: {in_plane: 0.004, out_of_plane: 0.012}, tip_mass: 0.2, tip_inertia: 0}
  payload: {mass: 0, inertia: 0}
start: {q: [0.0]}
goal: {q: [0.05]}
trajectory: {via_points: 0, segment_durations: [2.0]}
simulation: {rtol: 1.0e-9, atol: 1.0e-12, output_dt: 0.001, method: adams}
)",
                         "one-link.yaml");
}

TEST(PlanarFlexibleChainBaselines, EqualDurationShapersLastThePlansDurationAndZvdCancelsItsMode) {
  BaselineQuery q;
  q.equal_duration = true;
  const BaselineReport r = armBaselines(singleModeArm(), q);
  const double unshaped = named(r, "quintic").values[1];
  ASSERT_GT(unshaped, 1e-6);
  for (const char* type : {"ZV", "ZVD", "ZVDD", "EI"}) {
    const BaselineRun& run = named(r, std::string(type) + "@equal");
    ASSERT_TRUE(run.ok) << run.name << ": " << run.message;
    EXPECT_NEAR(run.values[2], 2.0, 1e-12) << run.name;
    EXPECT_TRUE(run.plotted) << run.name;
    EXPECT_FALSE(named(r, std::string(type) + "@mid").plotted) << "the fair rows replace them in the plot";
  }
  EXPECT_LE(named(r, "ZVD@equal").values[1], 0.01 * unshaped);
  EXPECT_LE(named(r, "ZV@equal").values[1], 0.01 * unshaped);
}

TEST(PlanarFlexibleChainBaselines, AnEqualDurationShaperLongerThanThePlanIsReportedNotRun) {
  BaselineQuery q;
  q.equal_duration = true;
  const BaselineReport r = armBaselines(coarse({"trajectory.segment_durations=[0.15, 0.15]"}), q);
  const BaselineRun& zvd = named(r, "ZVD@equal");  // ZVD's delay is 0.4 s at 2.5 Hz
  EXPECT_FALSE(zvd.ok);
  EXPECT_NE(zvd.message.find("leaves no time"), std::string::npos) << zvd.message;
  EXPECT_TRUE(named(r, "ZV@equal").ok);  // 0.2 s of delay: 0.1 s left for its quintic
}

TEST(PlanarFlexibleChainBaselines, MinTimeShapersAreWithinTheLimitsAndTheResidualLimit) {
  BaselineQuery q;
  q.min_time = true;
  const double limit = 5e-5;
  const BaselineReport loose = armBaselines(coarse({"objective.settle_time=1"}), q);
  const BaselineReport strict =
      armBaselines(coarse({"objective.settle_time=1", "limits.residual=" + std::to_string(limit)}), q);
  for (const char* type : {"ZV", "ZVD", "ZVDD", "EI"}) {
    const std::string name = std::string(type) + "@min-time";
    const BaselineRun& a = named(loose, name);
    const BaselineRun& b = named(strict, name);
    ASSERT_TRUE(a.ok && b.ok) << name << ": " << a.message << b.message;
    EXPECT_TRUE(a.limits_respected && b.limits_respected) << name << ": " << a.violations << b.violations;
    EXPECT_LE(b.values[1], limit) << name;
    EXPECT_LE(a.values[2], b.values[2] + 1e-3) << name << ": the residual limit can only lengthen it";
    EXPECT_LT(a.values[2], 2.0) << name << ": the seed's limits allow faster shaped motions";
  }
}

// The robustness study: on the unchanged model the plan's row is its run record's residual,
// bit for bit; a heavier payload lowers the frequency; with baselines every motion is a row.
TEST(PlanarFlexibleChainRobustness, TheNominalVariantReproducesTheRecordExactly) {
  const ProblemSpec spec = coarse();
  const PlanarFlexibleChainProblem problem(spec);
  Eigen::VectorXd x = problem.startPoint();
  x[1] += 0.05;
  RobustnessQuery q;
  q.plan_x = x;
  const RobustnessReport r = armRobustness(spec, {{{0.10}, spec}, {{0.14}, coarse({"robot.payload.mass=0.14"})}}, q);
  ASSERT_EQ(r.rows.size(), 2u);
  ASSERT_TRUE(r.rows[0].ok) << r.rows[0].message;
  const RunRecord rec = problem.record(x);
  EXPECT_DOUBLE_EQ(r.rows[0].residual, rec.metrics.at("residual_tip_deflection"));
  EXPECT_DOUBLE_EQ(r.rows[0].peak, rec.metrics.at("peak_tip_deflection"));
  EXPECT_DOUBLE_EQ(r.rows[0].frequency_ratio, 1.0);
  EXPECT_LT(r.rows[1].frequency_ratio, 1.0);
  EXPECT_NE(r.rows[1].residual, r.rows[0].residual);
  EXPECT_TRUE(std::isnan(r.reference_residual));
}

TEST(PlanarFlexibleChainRobustness, WithBaselinesEveryMotionIsARowAndTheReferenceIsTheQuintics) {
  const ProblemSpec spec = coarse();
  RobustnessQuery q;
  q.plan_x = PlanarFlexibleChainProblem(spec).startPoint();
  q.baselines = true;
  const RobustnessReport r = armRobustness(spec, {{{0.10}, spec}}, q);
  EXPECT_EQ(r.motions, (std::vector<std::string>{"plan", "quintic", "ZV", "ZVD", "ZVDD", "EI"}));
  ASSERT_EQ(r.rows.size(), 6u);
  EXPECT_DOUBLE_EQ(r.reference_residual, r.rows[1].residual);
  EXPECT_LT(r.rows[3].residual, 0.1 * r.rows[1].residual);  // ZVD on the model it was designed on
  const BaselineReport b = armBaselines(spec, {});
  EXPECT_DOUBLE_EQ(r.rows[3].residual, named(b, "ZVD@mid").values[1]);
}

TEST(PlanarFlexibleChainRobustness, EqualDurationShapersArriveWithThePlan) {
  const ProblemSpec spec = coarse();
  RobustnessQuery q;
  q.plan_x = PlanarFlexibleChainProblem(spec).startPoint();
  q.baselines = true;
  q.equal_duration = true;
  const RobustnessReport r = armRobustness(spec, {{{0.10}, spec}}, q);
  EXPECT_EQ(r.motions, (std::vector<std::string>{"plan", "quintic", "ZV@equal", "ZVD@equal", "ZVDD@equal", "EI@equal"}));
  BaselineQuery equal;
  equal.equal_duration = true;
  const BaselineReport b = armBaselines(spec, equal);
  for (std::size_t m = 2; m < r.rows.size(); ++m) {
    EXPECT_NEAR(r.rows[m].duration, 2.0, 1e-12) << r.rows[m].motion;
    EXPECT_DOUBLE_EQ(r.rows[m].residual, named(b, r.rows[m].motion).values[1]) << r.rows[m].motion;
  }
}

TEST(PlanarFlexibleChainRobustness, BadStudiesAreRefused) {
  const ProblemSpec spec = coarse();
  RobustnessQuery q;
  q.plan_x = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(armRobustness(spec, {{{0.1}, spec}}, q), std::invalid_argument);
  q.plan_x = PlanarFlexibleChainProblem(spec).startPoint();
  EXPECT_THROW(armRobustness(spec, {}, q), std::invalid_argument);
}

// A B-spline plan is re-simulated as itself (not as a quartic/quintic) by both verbs.
TEST(PlanarFlexibleChainBaselines, ABSplinePlanIsSimulatedAsItsOwnTrajectory) {
  const ProblemSpec spec = coarse({"trajectory.form=bspline", "trajectory.via_points=~",
                                   "trajectory.segment_durations=[2.0]", "trajectory.control_points=9",
                                   "simulation.residual_window=0.5"});
  const PlanarFlexibleChainProblem problem(spec);
  Eigen::VectorXd x = problem.startPoint();
  x[1] += 0.05;  // cp3.q1: any plan other than the start
  const RunRecord rec = problem.record(x);
  BaselineQuery b;
  b.plan_x = x;
  const BaselineReport baselines = armBaselines(spec, b);
  const BaselineRun& plan = baselines.runs.back();
  EXPECT_EQ(plan.description, "the optimized B-spline plan (degree 5, 9 control points)");
  EXPECT_NEAR(plan.values[0], rec.metrics.at("peak_tip_deflection"), 1e-12);
  EXPECT_NEAR(plan.values[1], rec.metrics.at("residual_tip_deflection"), 1e-12);
  EXPECT_NEAR(plan.values[2], 2.0, 1e-12);
  RobustnessQuery r;
  r.plan_x = x;
  const RobustnessReport robustness = armRobustness(spec, {{{0.10}, spec}}, r);
  ASSERT_TRUE(robustness.rows[0].ok) << robustness.rows[0].message;
  EXPECT_DOUBLE_EQ(robustness.rows[0].residual, rec.metrics.at("residual_tip_deflection"));
  EXPECT_DOUBLE_EQ(robustness.rows[0].peak, rec.metrics.at("peak_tip_deflection"));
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
