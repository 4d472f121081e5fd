// The seed planning problem end to end: variables, constraints, evaluation, and the solvers on it.
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_problem.hpp"
#include "planning/solvers/solver_registry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>

#include "planning/io/problem_file.hpp"

namespace flexplan {
namespace {

const std::string kSeed = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";

// The seed case on a coarse mesh and output grid, so a test solve takes seconds.
ProblemSpec coarseSeed(std::vector<std::string> extra = {}) {
  // The direct form unless a test asks for another (the file's SLSQP would pose the epigraph).
  std::vector<std::string> overrides = {"robot.links[0].elements=1", "robot.links[1].elements=1",
                                        "robot.links[2].elements=1", "simulation.output_dt=0.01",
                                        "simulation.rtol=1e-4", "simulation.atol=1e-6", "objective.form=direct"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return loadProblemFile(kSeed, overrides);
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(PlanarFlexibleChainProblem, SeedCaseHasSevenVariablesAndTheSeedConstraints) {
  const PlanarFlexibleChainProblem problem(loadProblemFile(kSeed, {"objective.form=direct"}));
  ASSERT_EQ(problem.numVariables(), 7);
  EXPECT_EQ(problem.variableNames().front(), "goal.phi");
  EXPECT_EQ(problem.variableNames()[1], "via1.q1");
  EXPECT_EQ(problem.variableNames()[6], "via1.qd3");
  // 3 quantities x 3 joints x (max, min) + 3 torque peaks + reachability.
  EXPECT_EQ(problem.numConstraints(), 22);
  const auto names = problem.constraintNames();
  EXPECT_EQ(names.back(), "reach_margin");
  EXPECT_DOUBLE_EQ(problem.constraintUpper()[0], std::numbers::pi);
}

TEST(PlanarFlexibleChainProblem, StartPointIsTheStraightJointLineAndReachesTheGoal) {
  const PlanarFlexibleChainProblem problem(coarseSeed());
  const Eigen::VectorXd x = problem.startPoint();
  const TrajectoryParameters p = problem.trajectoryParameters(x);
  const Eigen::Vector2d tip = rigidEndpointPosition(problem.model(), p.q_goal);
  EXPECT_NEAR(tip.x(), -0.30, 1e-12);
  EXPECT_NEAR(tip.y(), 0.50, 1e-12);
  // Via point on the straight line at half time of a quintic-timed motion.
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(p.via_q(j, 0), 0.5 * (p.q0[j] + p.q_goal[j]), 1e-12);
    EXPECT_NEAR(p.via_qd(j, 0), 1.875 * (p.q_goal[j] - p.q0[j]) / 2.0, 1e-12);
  }
}

TEST(PlanarFlexibleChainProblem, EvaluationGivesObjectiveAndConstraintsConsistentWithTheRecord) {
  const PlanarFlexibleChainProblem problem(coarseSeed());
  const Eigen::VectorXd x = problem.startPoint();
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_GT(eval.objective, 1e-4);
  EXPECT_LT(eval.objective, 0.1);
  const RunRecord rec = problem.record(x);
  ASSERT_TRUE(rec.ok);
  EXPECT_NEAR(rec.metrics.at("objective"), eval.objective, 1e-12);
  EXPECT_NEAR(rec.metrics.at("peak_tip_deflection"), eval.objective, 1e-12);
  EXPECT_EQ(rec.columns.size(), 16u);
  EXPECT_EQ(rec.columns[10], "tau1");
  // Torque peaks on the 10 ms grid never exceed the peaks over the finer output grid.
  const auto names = problem.constraintNames();
  for (int j = 0; j < 3; ++j) {
    const auto it = std::find(names.begin(), names.end(), "tau_peak" + std::to_string(j + 1));
    const double grid_peak = eval.constraints[it - names.begin()];
    EXPECT_LE(grid_peak, rec.metrics.at("peak_abs_tau" + std::to_string(j + 1)) + 1e-12);
    EXPECT_GT(grid_peak, 0.9 * rec.metrics.at("peak_abs_tau" + std::to_string(j + 1)));
  }
  EXPECT_GE(eval.constraints[names.size() - 1], 0.0);  // reachable
}

TEST(PlanarFlexibleChainProblem, UnreachableRedundancyIsAViolatedConstraintNotAFailure) {
  const PlanarFlexibleChainProblem problem(coarseSeed());
  Eigen::VectorXd x = problem.startPoint();
  x[0] = std::atan2(0.5, -0.3) + std::numbers::pi;  // last link pointing away from the goal
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_LT(eval.constraints[problem.numConstraints() - 1], 0.0);
  EXPECT_GT(maxViolation(problem, x, eval), 0.0);
}

TEST(PlanarFlexibleChainProblem, ObjectivesAreSelectable) {
  for (const std::string type : {"rms_tip_deflection", "energy", "duration"}) {
    const PlanarFlexibleChainProblem problem(coarseSeed({"objective.type=" + type}));
    NlpEvaluation eval;
    problem.evaluate(problem.startPoint(), false, eval);
    ASSERT_TRUE(eval.ok) << type << ": " << eval.error;
    EXPECT_GT(eval.objective, 0.0) << type;
  }
  const PlanarFlexibleChainProblem timed(coarseSeed({"objective.type=duration"}));
  NlpEvaluation eval;
  timed.evaluate(timed.startPoint(), false, eval);
  EXPECT_DOUBLE_EQ(eval.objective, 2.0);
  const PlanarFlexibleChainProblem residual(
      coarseSeed({"objective.type=residual_vibration", "objective.settle_time=0.5"}));
  residual.evaluate(residual.startPoint(), false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_GT(eval.objective, 0.0);
  EXPECT_THROW(PlanarFlexibleChainProblem(coarseSeed({"objective.type=residual_vibration"})),
               std::invalid_argument);
}

// f = Σ w_i f_i: the weighted objective is the weighted sum of the single objectives.
TEST(PlanarFlexibleChainProblem, WeightedTermsSumTheSingleObjectives) {
  const std::string window = "objective.settle_time=0.5";
  const auto value = [&](const std::vector<std::string>& sets) {
    const PlanarFlexibleChainProblem problem(coarseSeed(with({window}, sets)));
    NlpEvaluation eval;
    problem.evaluate(problem.startPoint(), false, eval);
    EXPECT_TRUE(eval.ok) << eval.error;
    return eval.objective;
  };
  const double peak = value({"objective.type=peak_tip_deflection"});
  const double residual = value({"objective.type=residual_vibration"});
  const double energy = value({"objective.type=energy"});
  const double both = value({"objective={terms: [{type: peak_tip_deflection, weight: 1}, {type: "
                             "residual_vibration, weight: 3}, {type: energy, weight: 0.5}], window: [0, 2], "
                             "settle_time: 0.5}"});
  EXPECT_GT(residual, 0.0);
  EXPECT_NEAR(both, peak + 3 * residual + 0.5 * energy, 1e-12 * (peak + residual + energy));
  // A residual term without a settling window has nothing to look at.
  EXPECT_THROW(PlanarFlexibleChainProblem(coarseSeed({"objective={terms: [{type: residual_vibration}]}"})),
               std::invalid_argument);
}

// Every record simulates the reporting window after arrival, whatever the objective's window,
// and shades it; evaluate() does not pay for it.
TEST(PlanarFlexibleChainProblem, RecordReportsTheResidualVibrationInItsOwnWindow) {
  const PlanarFlexibleChainProblem problem(coarseSeed({"simulation.residual_window=0.8"}));
  EXPECT_DOUBLE_EQ(problem.simulatedDuration(problem.startPoint()), 2.0);
  const RunRecord rec = problem.record(problem.startPoint());
  ASSERT_TRUE(rec.ok) << rec.message;
  EXPECT_NEAR(rec.table(rec.table.rows() - 1, 0), 2.8, 1e-9);
  EXPECT_NEAR(rec.metrics.at("residual_window"), 0.8, 1e-9);
  const double residual = rec.metrics.at("residual_tip_deflection");
  const Eigen::Index deflection = rec.table.cols() - 1;
  double expected = 0.0;
  for (Eigen::Index k = 0; k < rec.table.rows(); ++k) {
    if (rec.table(k, 0) >= 2.0 - 1e-12) expected = std::max(expected, rec.table(k, deflection));
  }
  EXPECT_GT(residual, 1e-5);  // the straight-line plan leaves the arm vibrating
  EXPECT_DOUBLE_EQ(residual, expected);
  ASSERT_EQ(rec.spans.size(), 1u);
  EXPECT_DOUBLE_EQ(rec.spans[0].t0, 2.0);
  EXPECT_EQ(rec.table_metrics, (std::vector<std::string>{"peak_tip_deflection", "residual_tip_deflection"}));
  // Without a reporting window nothing is simulated after arrival.
  const RunRecord none = PlanarFlexibleChainProblem(coarseSeed({"simulation.residual_window=0"})).record(problem.startPoint());
  EXPECT_NEAR(none.table(none.table.rows() - 1, 0), 2.0, 1e-9);
  EXPECT_TRUE(none.spans.empty());
}

TEST(PlanarFlexibleChainProblem, FreeDurationsAndJointGoalsChangeTheVariables) {
  const PlanarFlexibleChainProblem free_t(coarseSeed({"trajectory.free_durations=true"}));
  EXPECT_EQ(free_t.numVariables(), 9);
  EXPECT_EQ(free_t.variableNames().back(), "T2");
  const PlanarFlexibleChainProblem joint_goal(coarseSeed({"goal={q: [2.0, 0.9, 0.1]}"}));
  EXPECT_EQ(joint_goal.numVariables(), 6);
  EXPECT_EQ(joint_goal.numConstraints(), 21);
}

TEST(PlanarFlexibleChainProblem, InitialGuessNamesAreChecked) {
  const PlanarFlexibleChainProblem ok(coarseSeed({"initial_guess={goal.phi: 1.9}"}));
  EXPECT_DOUBLE_EQ(ok.startPoint()[0], 1.9);
  const PlanarFlexibleChainProblem bad(coarseSeed({"initial_guess={via9.q1: 1.0}"}));
  EXPECT_THROW(bad.startPoint(), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Exact gradients (CVODES forward sensitivities) against central differences of the values.

// Central differences of the problem's values, h_i = step · max(1, |x_i|), and for each entry
// whether the output has a kink at x along that variable (one-sided slopes disagree: e.g. a joint
// velocity's minimum switching between two candidates), where no derivative exists to check.
struct Differences {
  NlpEvaluation central;
  Eigen::VectorXd gradient_jump;  ///< n: |forward − backward slope| of the objective
  Eigen::MatrixXd jacobian_jump;  ///< m x n, of the constraints
};

// Block of an output: the objective, a constraint name up to '@' (all samples of tau1@t form one
// block), so entries are compared at the scale of their block.
std::string blockOf(const std::string& name) { return name.substr(0, name.find('@')); }

Differences centralDifferences(const NlpProblem& problem, const Eigen::VectorXd& x, double step) {
  Differences d;
  NlpEvaluation base, plus, minus;
  problem.evaluate(x, false, base);
  const int n = problem.numVariables(), m = problem.numConstraints();
  d.central = base;
  d.central.gradient.resize(n);
  d.central.jacobian.resize(m, n);
  Eigen::VectorXd gradient_jump(n);
  Eigen::MatrixXd jacobian_jump(m, n);  // |forward − backward| one-sided slopes
  for (int i = 0; i < n; ++i) {
    const double h = step * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    problem.evaluate(xp, false, plus);
    problem.evaluate(xm, false, minus);
    EXPECT_TRUE(plus.ok && minus.ok) << plus.error << minus.error;
    d.central.gradient[i] = (plus.objective - minus.objective) / (2 * h);
    gradient_jump[i] = std::abs(plus.objective - 2 * base.objective + minus.objective) / h;
    d.central.jacobian.col(i) = (plus.constraints - minus.constraints) / (2 * h);
    jacobian_jump.col(i) = (plus.constraints - 2 * base.constraints + minus.constraints).cwiseAbs() / h;
  }
  d.gradient_jump = gradient_jump;
  d.jacobian_jump = jacobian_jump;
  return d;
}

struct GradientReport {
  double worst = 0.0;         ///< over every block but the torques
  std::string where;
  double worst_torque = 0.0;  ///< torque rows (tau_peak*, tau*@t)
  std::string where_torque;
  int kinks = 0;             ///< entries skipped: the output has a kink there
  bool kinks_in_extrema_only = true;
};

// Worst |exact − fd| relative to the block's largest entry, skipping kinks (one-sided slopes
// differing by more than 5 % of the block scale: no derivative exists there).
GradientReport compareGradients(const PlanarFlexibleChainProblem& problem, const Eigen::VectorXd& x, double step) {
  NlpEvaluation exact;
  problem.evaluate(x, true, exact);
  EXPECT_TRUE(exact.ok) << exact.error;
  EXPECT_TRUE(exact.has_gradients);
  const Differences fd = centralDifferences(problem, x, step);
  std::vector<std::string> names = {"objective"};
  for (const auto& c : problem.constraintNames()) names.push_back(c);
  Eigen::MatrixXd A(names.size(), problem.numVariables()), F(A.rows(), A.cols()), J(A.rows(), A.cols());
  A << exact.gradient.transpose(), exact.jacobian;
  F << fd.central.gradient.transpose(), fd.central.jacobian;
  J << fd.gradient_jump.transpose(), fd.jacobian_jump;
  std::map<std::string, double> scale;
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    double& s = scale[blockOf(names[static_cast<std::size_t>(r)])];
    s = std::max({s, A.row(r).cwiseAbs().maxCoeff(), F.row(r).cwiseAbs().maxCoeff()});
  }
  // A block that is zero up to round-off (e.g. a velocity maximum pinned at the rest start) is
  // compared at a floor of 1e-6 of the largest block.
  double largest = 0.0;
  for (const auto& [block, s] : scale) largest = std::max(largest, s);
  GradientReport report;
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    const std::string& name = names[static_cast<std::size_t>(r)];
    const double s = std::max(scale[blockOf(name)], 1e-6 * largest);
    if (s == 0.0) continue;
    for (Eigen::Index i = 0; i < A.cols(); ++i) {
      if (J(r, i) > 5e-2 * s) {
        ++report.kinks;
        // Only the polynomial extrema (max/min over candidate times) have kinks at a generic point.
        if (name.find("_max") == std::string::npos && name.find("_min") == std::string::npos) {
          report.kinks_in_extrema_only = false;
        }
        continue;
      }
      const double e = std::abs(A(r, i) - F(r, i)) / s;
      if (name.rfind("tau", 0) == 0) {
        if (e > report.worst_torque) {
          report.worst_torque = e;
          report.where_torque = name + " / " + problem.variableNames()[static_cast<std::size_t>(i)];
        }
      } else if (e > report.worst) {
        report.worst = e;
        report.where = name + " / " + problem.variableNames()[static_cast<std::size_t>(i)];
      }
    }
  }
  return report;
}

// A point near the start: via values and control points moved by up to 1 % (angles) / 0.5 %
// (rates) of their range, the redundancy by up to 0.05 rad, free durations by up to 10 % (seeded).
Eigen::VectorXd randomPointNear(const PlanarFlexibleChainProblem& problem, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd x = problem.startPoint();
  const Eigen::VectorXd lo = problem.lowerBounds(), hi = problem.upperBounds();
  for (int i = 0; i < problem.numVariables(); ++i) {
    const std::string& name = problem.variables()[static_cast<std::size_t>(i)].name;
    const double range = std::isfinite(hi[i] - lo[i]) ? hi[i] - lo[i] : 1.0;
    if (name.rfind("via", 0) == 0) x[i] += range * u(rng) * (name.find("qd") != std::string::npos ? 0.005 : 0.01);
    if (name.rfind("cp", 0) == 0) x[i] += range * u(rng) * 0.01;  // B-spline control points
    if (name == "goal.phi") x[i] += 0.05 * u(rng);
    if (name.front() == 'T') x[i] *= 1.0 + 0.1 * u(rng);
  }
  const auto& names = problem.variableNames();
  const auto bound = std::find(names.begin(), names.end(), "peak_bound");
  if (bound != names.end()) x[bound - names.begin()] = 1.01 * problem.record(x).metrics.at("objective");
  return x;
}

// Tight integration (BDF5 pays off there) and light damping, so that central differences are
// accurate to well below 1e-5, and the sensitivities in the error test so that they are too.
// `elements` per link: 1 for speed, 4 for the seed mesh.
std::vector<std::string> tight(std::vector<std::string> extra = {}, int elements = 1) {
  std::vector<std::string> overrides = {"simulation.output_dt=0.01", "simulation.rtol=1e-10",
                                        "simulation.atol=1e-12", "simulation.max_order=5",
                                        "simulation.sensitivity.error_control=true",
                                        "simulation.max_steps=2000000", "robot.damping={alpha: 0.5, beta: 1.0e-4}"};
  for (int i = 0; i < 3; ++i) overrides.push_back("robot.links[" + std::to_string(i) + "].elements=" + std::to_string(elements));
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return overrides;
}

void expectGradientsAgree(const PlanarFlexibleChainProblem& problem, const std::vector<unsigned>& seeds,
                          double step = 1e-4) {
  ASSERT_TRUE(problem.providesGradients());
  for (unsigned seed : seeds) {
    const Eigen::VectorXd x = randomPointNear(problem, seed);
    NlpEvaluation values;
    problem.evaluate(x, false, values);
    ASSERT_TRUE(values.ok) << values.error;
    EXPECT_EQ(maxViolation(problem, x, values), 0.0) << "seed " << seed << ": the point should be feasible";
    const GradientReport report = compareGradients(problem, x, step);
    EXPECT_LE(report.worst, 1e-5) << "seed " << seed << ", worst at " << report.where;
    // Torques contain M_qf Φ̈ with Φ̈ ≈ −M_ff⁻¹ K Φ: the stiff K amplifies the integrator's error in
    // the finite-difference reference, so these rows are checked at 5e-5 (measured ≈ 1.3e-5).
    EXPECT_LE(report.worst_torque, 5e-5) << "seed " << seed << ", worst at " << report.where_torque;
    EXPECT_TRUE(report.kinks_in_extrema_only) << "seed " << seed << ": " << report.kinks << " kinks";
  }
}

struct GradientCase {
  std::string label;
  std::vector<std::string> overrides;
  double step = 1e-4;  ///< of the central differences (relative)
};
void PrintTo(const GradientCase& c, std::ostream* os) { *os << c.label; }

class SensitivityGradients : public ::testing::TestWithParam<GradientCase> {};

TEST_P(SensitivityGradients, AgreeWithCentralDifferencesAtARandomFeasiblePoint) {
  expectGradientsAgree(PlanarFlexibleChainProblem(loadProblemFile(kSeed, tight(GetParam().overrides))), {1u},
                       GetParam().step);
}

// The seed mesh (4 elements per link, nf = 24) in the default form (epigraph for SLSQP).
TEST(PlanarFlexibleChainProblem, SeedMeshSensitivityGradientsAgreeWithCentralDifferences) {
  expectGradientsAgree(PlanarFlexibleChainProblem(loadProblemFile(kSeed, tight({}, 4))), {1u, 2u});
}

INSTANTIATE_TEST_SUITE_P(
    Seed, SensitivityGradients,
    ::testing::Values(
        GradientCase{"epigraph_peak", {"objective.form=epigraph"}},
        GradientCase{"direct_peak", {"objective.form=direct"}},
        GradientCase{"energy", {"objective.type=energy"}},
        GradientCase{"rms", {"objective.type=rms_tip_deflection"}},
        GradientCase{"residual", {"objective.type=residual_vibration", "objective.settle_time=0.3",
                                  "objective.form=direct"}},
        GradientCase{"free_durations", {"trajectory.free_durations=true"}},
        GradientCase{"weighted_peak_residual",
                     {"objective={terms: [{type: peak_tip_deflection, weight: 1}, {type: residual_vibration, "
                      "weight: 2}], settle_time: 0.3}"}},
        GradientCase{"weighted_all_free_durations",
                     {"trajectory.free_durations=true",
                      "objective={terms: [{type: rms_tip_deflection, weight: 2}, {type: energy, weight: 0.1}, "
                      "{type: duration, weight: 1e-3}, {type: residual_vibration, weight: 1}], settle_time: 0.2}"}},
        GradientCase{"joint_goal_gravity", {"goal={q: [2.0, 0.9, 0.1]}", "robot.gravity=[0, -9.81]"}},
        GradientCase{"simultaneous", {"simulation.sensitivity.method=simultaneous"}},
        GradientCase{"residual_limit_min_time",
                     {"trajectory.free_durations=true", "objective={type: duration, settle_time: 0.3}",
                      "limits.residual=1e-2"}}),  // loose: the test point must be feasible
    [](const ::testing::TestParamInfo<GradientCase>& c) { return c.param.label; });

// trajectory.form: bspline, fixed and free T, both objective forms, a residual term.
const std::vector<std::string> kBSpline = {"trajectory.form=bspline", "trajectory.via_points=~",
                                           "trajectory.segment_durations=[2.0]"};

INSTANTIATE_TEST_SUITE_P(
    BSpline, SensitivityGradients,
    ::testing::Values(
        GradientCase{"bspline_direct_peak", with(kBSpline, {"objective.form=direct", "trajectory.control_points=9"})},
        GradientCase{"bspline_epigraph_peak", with(kBSpline, {"objective.form=epigraph"})},
        GradientCase{"bspline_free_duration", with(kBSpline, {"trajectory.free_durations=true", "trajectory.degree=4"})},
        GradientCase{"bspline_free_duration_peak_residual",
                     with(kBSpline, {"trajectory.free_durations=true", "trajectory.control_points=10",
                                     "objective={terms: [{type: peak_tip_deflection, weight: 1}, {type: "
                                     "residual_vibration, weight: 2}], settle_time: 0.3}",
                                     "limits.residual=1e-2"}),
                     // The residual peak's differences at 1e-4 carry a truncation error of 1.2e-5
                     // here (the exact gradient and the differences at 3e-5 agree within 1e-5).
                     3e-5}),
    [](const ::testing::TestParamInfo<GradientCase>& c) { return c.param.label; });

// CVODES' own difference-quotient sensitivity rhs (kept for comparison) gives the same gradients.
TEST(PlanarFlexibleChainProblem, DifferenceQuotientSensitivitiesAgreeWithExactOnes) {
  const std::vector<std::string> base = {"simulation.rtol=1e-7", "simulation.atol=1e-9", "simulation.max_order=5"};
  const PlanarFlexibleChainProblem exact(coarseSeed(base));
  const PlanarFlexibleChainProblem quotient(coarseSeed(with(base, {"simulation.sensitivity.rhs=difference_quotient"})));
  const Eigen::VectorXd x = randomPointNear(exact, 3);
  NlpEvaluation a, b;
  exact.evaluate(x, true, a);
  quotient.evaluate(x, true, b);
  ASSERT_TRUE(a.ok && b.ok) << a.error << b.error;
  ASSERT_TRUE(a.has_gradients && b.has_gradients);
  EXPECT_LE((a.gradient - b.gradient).cwiseAbs().maxCoeff(), 1e-3 * a.gradient.cwiseAbs().maxCoeff());
  for (Eigen::Index r = 0; r < a.jacobian.rows(); ++r) {
    const double scale = std::max(a.jacobian.row(r).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LE((a.jacobian.row(r) - b.jacobian.row(r)).cwiseAbs().maxCoeff(), 1e-3 * scale)
        << exact.constraintNames()[static_cast<std::size_t>(r)];
  }
}

// limits.residual: one last row, the peak on [T, T + settle_time], the record's own peak there.
TEST(PlanarFlexibleChainProblem, ResidualLimitIsTheLastRowThePeakOnTheSettlingWindow) {
  const PlanarFlexibleChainProblem plain(coarseSeed({"objective.settle_time=0.4", "objective.form=direct"}));
  const PlanarFlexibleChainProblem limited(
      coarseSeed({"objective.settle_time=0.4", "objective.form=direct", "limits.residual=2e-5"}));
  ASSERT_EQ(limited.numConstraints(), plain.numConstraints() + 1);
  EXPECT_EQ(limited.constraintNames().back(), "residual_peak");
  const Eigen::VectorXd x = limited.startPoint();
  NlpEvaluation eval;
  limited.evaluate(x, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  const RunRecord rec = limited.record(x);
  const double T = rec.metrics.at("motion_duration");
  double peak = 0.0;
  const Eigen::Index tip = rec.table.cols() - 1;
  for (Eigen::Index k = 0; k < rec.table.rows(); ++k) {
    if (rec.table(k, 0) >= T - 1e-12 && rec.table(k, 0) <= T + 0.4 + 1e-12) peak = std::max(peak, rec.table(k, tip));
  }
  EXPECT_NEAR(eval.constraints[eval.constraints.size() - 1], peak, 1e-9);
  EXPECT_DOUBLE_EQ(limited.constraintUpper()[limited.numConstraints() - 1], 2e-5);
}

TEST(PlanarFlexibleChainProblem, ResidualLimitNeedsASettlingWindow) {
  EXPECT_THROW(PlanarFlexibleChainProblem(coarseSeed({"objective.settle_time=0", "limits.residual=1e-5"})),
               std::invalid_argument);
}

TEST(PlanarFlexibleChainProblem, EpigraphFormAddsTheBoundAndItsRows) {
  const PlanarFlexibleChainProblem problem(coarseSeed({"objective.form=epigraph"}));
  ASSERT_EQ(problem.objectiveForm(), PlanarFlexibleChainProblem::ObjectiveForm::Epigraph);
  EXPECT_EQ(problem.numVariables(), 8);
  EXPECT_EQ(problem.variableNames().back(), "peak_bound");
  const auto names = problem.constraintNames();
  // 18 extrema + 3 torques x 201 grid samples + margin + 201 window samples (10 ms output grid).
  EXPECT_EQ(problem.numConstraints(), 18 + 3 * 201 + 1 + 201);
  EXPECT_EQ(names[18], "tau1@0");
  EXPECT_EQ(names.back(), "tip_bound@2");
  // The start is feasible, s just above the direct peak, and the bound's rows are (d² − s²)/(2 s₀).
  const Eigen::VectorXd x = problem.startPoint();
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_EQ(maxViolation(problem, x, eval), 0.0);
  const double peak = problem.record(x).metrics.at("objective");
  EXPECT_NEAR(eval.objective, 1.01 * peak, 1e-8);
  const double worst_row = eval.constraints.tail(201).maxCoeff();
  EXPECT_NEAR(worst_row, (peak * peak - eval.objective * eval.objective) / (2 * eval.objective), 1e-12);
}

TEST(PlanarFlexibleChainProblem, AutoFormIsEpigraphOnlyForGradientSolversOnPeaks) {
  using Form = PlanarFlexibleChainProblem::ObjectiveForm;
  const auto form = [](const std::string& set) {
    const ProblemSpec spec = coarseSeed({"objective.form=auto", set});
    return PlanarFlexibleChainProblem(spec, formulationFor(spec.optimizer.name)).objectiveForm();
  };
  EXPECT_EQ(form("optimizer.name=ipopt"), Form::Direct);
  EXPECT_EQ(form("optimizer.name=nlopt:LD_SLSQP"), Form::Epigraph);
  EXPECT_EQ(form("optimizer.name=nlopt:AUGLAG:LD_LBFGS"), Form::Epigraph);
  EXPECT_EQ(form("optimizer.name=ga"), Form::Direct);
  EXPECT_EQ(form("optimizer.name=nlopt:LN_COBYLA"), Form::Direct);
  EXPECT_EQ(form("objective.type=energy"), Form::Direct);
  EXPECT_EQ(form("trajectory.free_durations=true"), Form::Direct);
  EXPECT_THROW(PlanarFlexibleChainProblem(coarseSeed({"objective.form=epigraph", "objective.type=energy"})),
               std::invalid_argument);
  EXPECT_THROW(PlanarFlexibleChainProblem(coarseSeed({"objective.form=epigraph", "trajectory.free_durations=true"})),
               std::invalid_argument);
}

TEST(PlanarFlexibleChainProblem, FiniteDifferenceSettingLeavesGradientsToTheSolvers) {
  const PlanarFlexibleChainProblem problem(coarseSeed({"simulation.gradient=finite_difference"}));
  EXPECT_FALSE(problem.providesGradients());
  NlpEvaluation eval;
  problem.evaluate(problem.startPoint(), true, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  EXPECT_FALSE(eval.has_gradients);
}

// Each solver, on a small budget, must improve on the straight joint-space line and respect
// every limit; SLSQP (the default) must cut the peak deflection by 20 % — the seed's finding
// that the straight line is far from the best.
struct SolverCase {
  std::string label;
  std::vector<std::string> overrides;
  double required_ratio;  ///< end objective < ratio x start objective
};

void PrintTo(const SolverCase& c, std::ostream* os) { *os << c.label; }

class SolverOnSeed : public ::testing::TestWithParam<SolverCase> {};

TEST_P(SolverOnSeed, ImprovesOnTheStraightLineWithinLimits) {
  const ProblemSpec spec = coarseSeed(GetParam().overrides);
  const PlanarFlexibleChainProblem problem(spec, formulationFor(spec.optimizer.name));
  const Eigen::VectorXd x0 = problem.startPoint();
  NlpEvaluation start;
  problem.evaluate(x0, false, start);
  ASSERT_TRUE(start.ok);
  ASSERT_EQ(maxViolation(problem, x0, start), 0.0);
  const double start_peak = problem.record(x0).metrics.at("objective");  // the direct max
  const SolveResult result = solve(problem, problem.spec().optimizer);
  ASSERT_EQ(result.x.size(), problem.numVariables());
  NlpEvaluation end;
  problem.evaluate(result.x, false, end);
  ASSERT_TRUE(end.ok) << end.error;
  const double end_peak = problem.record(result.x).metrics.at("objective");
  EXPECT_LT(end_peak, GetParam().required_ratio * start_peak) << result.message;
  EXPECT_LE(maxViolation(problem, result.x, end), 1e-5) << result.message;
  // With sensitivities the solver's values may come from a run whose steps the sensitivities'
  // error control chose: the same x then agrees to the integration tolerance, not bitwise.
  // Without sensitivities the same x gives the same simulation, bit for bit.
  const bool sensitivities = problem.providesGradients() && usesGradients(problem.spec().optimizer.name);
  const double agreement = sensitivities ? 1e-3 * std::abs(end.objective) : 1e-9;
  EXPECT_NEAR(result.objective, end.objective, agreement);
  if (problem.objectiveForm() == PlanarFlexibleChainProblem::ObjectiveForm::Epigraph) {
    // The bound sits on the peak it bounds (within the solver's feasibility tolerance).
    EXPECT_NEAR(result.objective, end_peak, 2e-3 * end_peak) << result.message;
  }
}

const std::vector<std::string> kFiniteDifferences = {"simulation.gradient=finite_difference",
                                                     "objective.form=direct"};

INSTANTIATE_TEST_SUITE_P(
    Budgets, SolverOnSeed,
    ::testing::Values(
        SolverCase{"ipopt_fd", with(kFiniteDifferences, {"optimizer.name=ipopt",
                    "optimizer.options={max_iter: 10, fd_threads: 2, fd_step: 1.0e-3, obj_scaling_factor: 100.0}"}),
                   1.0},
        SolverCase{"slsqp_fd", with(kFiniteDifferences, {"optimizer.options={maxeval: 60, fd_threads: 2, fd_step: 1.0e-3}"}), 0.8},
        SolverCase{"ipopt_sensitivity_direct", {"objective.form=auto", "optimizer.name=ipopt", "optimizer.options={max_iter: 15, obj_scaling_factor: 100.0}"}, 0.9},
        SolverCase{"slsqp_sensitivity_epigraph", {"objective.form=auto", "optimizer.options={maxeval: 30}"}, 0.8},
        SolverCase{"slsqp_sensitivity_direct", {"objective.form=direct", "optimizer.options={maxeval: 30}"}, 1.0},
        SolverCase{"cobyla", {"optimizer.name=nlopt:LN_COBYLA", "optimizer.options={maxeval: 100}"}, 1.0},
        SolverCase{"ga", {"optimizer.name=ga", "optimizer.options={population: 16, generations: 10}"}, 1.0}),
    [](const ::testing::TestParamInfo<SolverCase>& c) { return c.param.label; });

// ---------------------------------------------------------------------------------------------
// trajectory.form: bspline on the seed (8 control points: 2 interior per joint).

TEST(PlanarFlexibleChainProblem, BSplineFormHasControlPointVariablesAndHullRows) {
  const PlanarFlexibleChainProblem problem(coarseSeed(kBSpline));
  ASSERT_EQ(problem.numVariables(), 7);
  const auto& names = problem.variableNames();
  EXPECT_EQ(names[0], "goal.phi");
  EXPECT_EQ(names[1], "cp3.q1");
  EXPECT_EQ(names[6], "cp4.q3");
  EXPECT_DOUBLE_EQ(problem.lowerBounds()[1], -std::numbers::pi);  // limits.q
  // Per joint the hull points that move: q 3..5, qd 2..4, qdd 1..4; then 3 torque peaks, reach.
  ASSERT_EQ(problem.numConstraints(), 3 * (3 + 3 + 4) + 3 + 1);
  const auto rows = problem.constraintNames();
  EXPECT_EQ(rows[0], "q1_hull3");
  EXPECT_EQ(rows[2], "q1_hull5");
  EXPECT_EQ(rows[9], "qd1_hull2");
  EXPECT_EQ(rows[29], "qdd3_hull4");
  EXPECT_EQ(rows[30], "tau_peak1");
  EXPECT_DOUBLE_EQ(problem.constraintUpper()[9], 8.0);
  EXPECT_DOUBLE_EQ(problem.constraintLower()[9], -8.0);
  EXPECT_THROW(problem.trajectoryParameters(problem.startPoint()), std::logic_error);
  const PlanarFlexibleChainProblem free_t(coarseSeed(with(kBSpline, {"trajectory.free_durations=true"})));
  EXPECT_EQ(free_t.variableNames().back(), "T1");
  EXPECT_DOUBLE_EQ(free_t.startPoint()[free_t.numVariables() - 1], 2.0);
}

TEST(PlanarFlexibleChainProblem, BSplineStartPointIsRestToRestAlongTheStraightJointLine) {
  const PlanarFlexibleChainProblem problem(coarseSeed(with(kBSpline, {"trajectory.control_points=11"})));
  const PlanarFlexibleChainTrajectory motion = problem.trajectory(problem.startPoint());
  ASSERT_NE(motion.bspline(), nullptr);
  ASSERT_DOUBLE_EQ(motion.duration(), 2.0);
  const Eigen::VectorXd q0 = problem.spec().start_q, q1 = motion.goal();
  const Eigen::Vector2d tip = rigidEndpointPosition(problem.model(), q1);
  EXPECT_NEAR(tip.x(), -0.30, 1e-12);
  EXPECT_NEAR(tip.y(), 0.50, 1e-12);
  Eigen::VectorXd q(3), qd(3), qdd(3);
  for (const double t : {0.0, 2.0}) {
    motion.evaluate(t, q, qd, qdd);
    EXPECT_EQ(q, t == 0.0 ? q0 : q1) << t;
    EXPECT_EQ(qd.cwiseAbs().maxCoeff(), 0.0) << t;
    EXPECT_EQ(qdd.cwiseAbs().maxCoeff(), 0.0) << t;
  }
  // Every control point on the straight line q0 + λ (q1 - q0), λ increasing: a monotone motion.
  const Eigen::MatrixXd& c = motion.bspline()->controlPoints();
  const Eigen::VectorXd d = q1 - q0;
  double previous = 0.0;
  for (Eigen::Index i = 0; i < c.cols(); ++i) {
    const double lambda = (c(0, i) - q0[0]) / d[0];
    EXPECT_LE((c.col(i) - q0 - lambda * d).cwiseAbs().maxCoeff(), 1e-12) << i;
    EXPECT_GE(lambda, previous) << i;
    previous = lambda;
  }
  EXPECT_DOUBLE_EQ(previous, 1.0);
}

// The hull rows are sufficient conditions: every sampled q, q̇, q̈ of the record lies within the
// hull points' range (with the rest values at the ends, whose constant rows are left out).
TEST(PlanarFlexibleChainProblem, BSplineHullRowsContainTheRecordsExtremes) {
  const PlanarFlexibleChainProblem problem(coarseSeed(with(kBSpline, {"trajectory.control_points=10"})));
  const Eigen::VectorXd x = randomPointNear(problem, 7);
  NlpEvaluation eval;
  problem.evaluate(x, false, eval);
  ASSERT_TRUE(eval.ok) << eval.error;
  const RunRecord rec = problem.record(x);
  ASSERT_TRUE(rec.ok) << rec.message;
  const auto names = problem.constraintNames();
  const Eigen::VectorXd q0 = problem.spec().start_q;
  int r = 0;
  for (const std::string quantity : {"q", "qd", "qdd"}) {
    for (int j = 0; j < 3; ++j) {
      const std::string prefix = quantity + std::to_string(j + 1) + "_hull";
      double lo = r == 0 ? q0[j] : 0.0, hi = lo;
      int rows = 0;
      for (std::size_t k = 0; k < names.size(); ++k) {
        if (names[k].rfind(prefix, 0) != 0) continue;
        lo = std::min(lo, eval.constraints[static_cast<Eigen::Index>(k)]);
        hi = std::max(hi, eval.constraints[static_cast<Eigen::Index>(k)]);
        ++rows;
      }
      EXPECT_GT(rows, 0) << prefix;
      const Eigen::VectorXd sampled = rec.table.col(1 + 3 * r + j);
      EXPECT_GE(sampled.minCoeff(), lo - 1e-12) << prefix;
      EXPECT_LE(sampled.maxCoeff(), hi + 1e-12) << prefix;
      // Conservative, not loose: the hull spans at most a few times the sampled range.
      EXPECT_LE(hi - lo, 3.0 * (sampled.maxCoeff() - sampled.minCoeff())) << prefix;
    }
    ++r;
  }
}

TEST(PlanarFlexibleChainProblem, BSplineSolveOnASmallBudgetGivesAFiniteObjective) {
  const ProblemSpec spec = coarseSeed(with(kBSpline, {"objective.form=auto", "optimizer.options={maxeval: 5}"}));
  const PlanarFlexibleChainProblem problem(spec, formulationFor(spec.optimizer.name));
  const SolveResult result = solve(problem, spec.optimizer);
  ASSERT_EQ(result.x.size(), problem.numVariables());
  EXPECT_TRUE(std::isfinite(result.objective)) << result.message;
  const RunRecord rec = problem.record(result.x);
  ASSERT_TRUE(rec.ok) << rec.message;
  EXPECT_TRUE(std::isfinite(rec.metrics.at("peak_tip_deflection")));
  EXPECT_DOUBLE_EQ(rec.metrics.at("motion_duration"), 2.0);
}

}  // namespace
}  // namespace flexplan
