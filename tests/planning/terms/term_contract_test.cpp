// The shared contract of every term in planning/terms (one factory, one parameterized suite):
// consistent rows, values-only evaluations equal to the values of full ones, Jacobians equal to
// central finite differences at random points (inputs are smooth nonlinear functions of x with
// exact Jacobians, support/term_inputs.hpp), no heap allocation inside evaluate(), and one
// hand-computed value per term.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "planning/terms/clearance.hpp"
#include "planning/terms/duration.hpp"
#include "planning/terms/energy.hpp"
#include "planning/terms/goal_pose.hpp"
#include "planning/terms/joint_limits.hpp"
#include "planning/terms/peak.hpp"
#include "planning/terms/term.hpp"
#include "planning/trajectory/trajectory.hpp"

#include "support/allocation_counter.hpp"
#include "support/term_inputs.hpp"

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using std::numbers::pi;
using namespace flexplan::term_inputs;  // SineSignal, MovingPose, MovingTrajectory, ...

// Central differences with step 1e-7: a kink gap of 1e-6 cannot close within one step while the
// gap moves slower than 10 per unit of x, so skipping points with a smaller gap is safe.
constexpr double kStep = 1e-7;
constexpr double kTolerance = 1e-6;   // |J - J_fd| <= kTolerance max(1, |J|) entrywise
constexpr double kKinkMargin = 1e-6;  // points this close to a documented kink are skipped
constexpr int kPoints = 20;           // random points per term

// ---- the factory --------------------------------------------------------------------------------

struct HandCheck {
  std::string what;
  double actual, expected, tolerance;
};

// One term with its inputs: prepare(x) builds the inputs at x (allocating), run() calls only the
// term's evaluate() on them. kink(x): distance of x's inputs to the nearest documented kink.
struct TermCase {
  TermRows rows;
  int n = 0;
  double spread = 1.0;  // random points: x_i uniform in [-spread, spread]
  double step = kStep;  // central-difference step
  std::function<void(const VectorXd&)> prepare;
  std::function<void(TermOutput)> run;
  std::function<double(const VectorXd&)> kink = [](const VectorXd&) { return kInfinity; };
  std::function<std::vector<HandCheck>()> hand;
};

// Smallest gap between the largest and the runner-up of `values` (kInfinity for fewer than two).
double topGap(std::vector<double> values) {
  if (values.size() < 2) return kInfinity;
  std::sort(values.begin(), values.end(), std::greater<>());
  return values[0] - values[1];
}

// Distance of a point to the non-differentiable set of a shape's signed distance (kInfinity for
// a smooth spot), following the list in clearance.hpp.
double shapeKink(const Shape& shape, const Vector3d& p) {
  const double d = std::abs(signedDistance(shape, p).distance);
  if (const auto* s = std::get_if<Sphere>(&shape)) return (p - s->center).norm();
  if (const auto* b = std::get_if<AlignedBox>(&shape)) {
    const Vector3d e = p - b->center;
    const Vector3d q = e.cwiseAbs() - b->half_extents;
    if ((q.array() > 0.0).any()) return d;  // C¹ outside; edges and corners lie on the surface
    std::vector<double> qs(q.data(), q.data() + 3);
    int nearest = static_cast<int>(std::max_element(q.data(), q.data() + 3) - q.data());
    return std::min({d, topGap(qs), std::abs(e[nearest])});
  }
  if (const auto* c = std::get_if<VerticalCylinder>(&shape)) {
    const double r = (p.head<2>() - c->center).norm();
    const double radial = r - c->radius, axial = std::max(c->z_min - p.z(), p.z() - c->z_max);
    const double cone = radial <= 0.0 && axial <= 0.0 ? std::abs(radial - axial) : kInfinity;
    return std::min({d, r, cone});
  }
  return kInfinity;  // half-space
}

using Factory = std::function<TermCase()>;

TermCase jointLimitsCase() {
  auto traj = std::make_shared<MovingTrajectory>(3, 1, 6, 11);
  auto term = std::make_shared<JointLimitsTerm>(
      3, JointLimitsTerm::Limits{{-2, 2}, {-2.5, 2.5}, {-3, 3}}, JointLimitsTerm::Limits{},
      JointLimitsTerm::Limits{{-9, 9}, {-8, 8}, {-7, 7}});
  auto extrema = std::make_shared<std::vector<JointExtrema>>();
  TermCase c;
  c.rows = term->rows();
  c.n = 6;
  // The extrema carry round-off of a few 1e-14 (roots refined by bisection, values up to ~10):
  // a larger step keeps that noise out of the differences.
  c.step = 1e-6;
  c.prepare = [=](const VectorXd& x) {
    QuarticQuinticTrajectory(traj->at(x)).jointExtrema(*extrema);
  };
  c.run = [=](TermOutput out) {
    if (out.withJacobian()) {
      term->evaluate(*extrema, traj->B, out);
    } else {
      term->evaluate(*extrema, out);
    }
  };
  c.hand = [] {
    // Rest-to-rest quintic 0 -> 1 in 2 s: q̇ peaks at 15/8 Δ/T, q̈ at (10/sqrt(3)) Δ/T².
    TrajectoryParameters p;
    p.q0 = VectorXd::Constant(1, 0.0);
    p.q_goal = VectorXd::Constant(1, 1.0);
    p.durations = VectorXd::Constant(1, 2.0);
    const JointLimitsTerm t(1, {{-5, 5}}, {{-5, 5}}, {{-5, 5}});
    TermValue v;
    t.evaluate(QuarticQuinticTrajectory(p).jointExtrema(), v.output(t.size(), 0, false));
    return std::vector<HandCheck>{{"q_max1", v.value[0], 1.0, 1e-12},
                                  {"q_min1", v.value[1], 0.0, 1e-12},
                                  {"qd_max1", v.value[2], 15.0 / 16.0, 1e-12},
                                  {"qdd_max1", v.value[4], 10.0 / std::sqrt(3.0) / 4.0, 1e-12}};
  };
  return c;
}

// The common shape of the sampled-signal cases: one SineSignal, the term called on its view.
template <class Run>
TermCase signalCase(const TermRows& rows, int n, std::shared_ptr<SineSignal> signal, Run run,
                    bool stacked = false) {
  auto values = std::make_shared<SignalValues>();
  values->stacked = stacked;
  TermCase c;
  c.rows = rows;
  c.n = n;
  c.prepare = [=](const VectorXd& x) {
    signal->evaluate(x, values->values, values->jacobians);
    stack(*values);
  };
  c.run = [=](TermOutput out) { run(view(*signal, *values), out); };
  return c;
}

// Signal values at x, for kink functions.
MatrixXd valuesAt(const SineSignal& s, const VectorXd& x) {
  SignalValues v;
  s.evaluate(x, v.values, v.jacobians);
  return v.values;
}

// Signal with given values (c x K) and Jacobians (each c x n), for hand checks.
struct FixedSignal {
  std::vector<double> times;
  MatrixXd values;
  std::vector<MatrixXd> jacobians;
  SampledSignal signal() const { return SampledSignal(times, viewOf(values), jacobians); }
};

TermCase peakAbsCase() {
  auto signal = std::make_shared<SineSignal>(3, 15, 6, 6, 21);
  const std::vector<Eigen::Index> grid = constraintGrid(15, 0.02, 0.01);
  auto term = std::make_shared<PeakAbsTerm>("tau_peak", std::vector<double>{1.0, 2.0, kInfinity});
  TermCase c = signalCase(term->rows(), 6, signal, [=](const SampledSignal& s, TermOutput out) {
    term->evaluate(s, grid, out);
  });
  c.kink = [=](const VectorXd& x) {
    const MatrixXd v = valuesAt(*signal, x);
    double gap = kInfinity;
    for (int ch = 0; ch < 3; ++ch) {
      std::vector<double> a;
      for (const Eigen::Index k : grid) a.push_back(std::abs(v(ch, k)));
      gap = std::min({gap, topGap(a), *std::max_element(a.begin(), a.end())});
    }
    return gap;
  };
  c.hand = [] {
    FixedSignal f{{0.0, 0.1, 0.2}, MatrixXd(1, 3), std::vector<MatrixXd>(3, MatrixXd(1, 2))};
    f.values << 0.5, -2.0, 1.5;
    for (int k = 0; k < 3; ++k) f.jacobians[static_cast<std::size_t>(k)] << k + 1.0, 10.0 * k;
    const PeakAbsTerm t("tau_peak", {3.0});
    TermValue v;
    const std::vector<Eigen::Index> all{0, 1, 2};
    t.evaluate(f.signal(), all, v.output(1, 2, true));
    return std::vector<HandCheck>{{"peak |v|", v.value[0], 2.0, 0.0},
                                  {"∂peak/∂x0 = -∂v_1/∂x0", v.jacobian(0, 0), -2.0, 0.0},
                                  {"∂peak/∂x1", v.jacobian(0, 1), -10.0, 0.0}};
  };
  return c;
}

// The Jacobians come stacked, (K c) x n.
TermCase sampleBoundsCase() {
  auto signal = std::make_shared<SineSignal>(2, 10, 6, 6, 22);
  auto term = std::make_shared<SampleBoundsTerm>(
      "tau", std::vector<double>{1.5, 3.0}, std::vector<Eigen::Index>{1, 4, 9}, signal->times());
  TermCase c = signalCase(
      term->rows(), 6, signal,
      [=](const SampledSignal& s, TermOutput out) { term->evaluate(s, out); }, true);
  c.hand = [] {
    const std::vector<double> times{0.0, 0.25, 0.5};
    FixedSignal f{times, MatrixXd(2, 3), std::vector<MatrixXd>(3, MatrixXd::Zero(2, 1))};
    f.values << 1, 2, 3, 4, 5, 6;
    const SampleBoundsTerm t("tau", {1.0, 1.0}, {2}, times);
    TermValue v;
    t.evaluate(f.signal(), v.output(2, 1, false));
    return std::vector<HandCheck>{{"tau1@0.5", v.value[0], 3.0, 0.0},
                                  {"tau2@0.5", v.value[1], 6.0, 0.0}};
  };
  return c;
}

TermCase normPeakCase(int channels) {
  auto signal = std::make_shared<SineSignal>(channels, 12, 6, 6, 23 + channels);
  std::vector<Eigen::Index> window;
  for (Eigen::Index k = 2; k <= 10; ++k) window.push_back(k);
  auto term = std::make_shared<NormPeakTerm>("peak_tip_deflection");
  TermCase c = signalCase(term->rows(), 6, signal, [=](const SampledSignal& s, TermOutput out) {
    term->evaluate(s, window, out);
  });
  c.kink = [=](const VectorXd& x) {
    const MatrixXd v = valuesAt(*signal, x);
    std::vector<double> norms;
    for (const Eigen::Index k : window) norms.push_back(v.col(k).norm());
    return std::min(topGap(norms), *std::max_element(norms.begin(), norms.end()));
  };
  c.hand = [] {
    FixedSignal f{{0.0, 1.0}, MatrixXd(2, 2), std::vector<MatrixXd>(2, MatrixXd::Identity(2, 2))};
    f.values << 3, 1, 4, 1;
    const NormPeakTerm t("peak");
    TermValue v;
    const std::vector<Eigen::Index> all{0, 1};
    t.evaluate(f.signal(), all, v.output(1, 2, true));
    return std::vector<HandCheck>{{"max |(3,4)|, |(1,1)|", v.value[0], 5.0, 1e-15},
                                  {"∂/∂x0 = 3/5", v.jacobian(0, 0), 0.6, 1e-15}};
  };
  return c;
}

TermCase normRmsCase() {
  auto signal = std::make_shared<SineSignal>(2, 9, 6, 6, 26);
  std::vector<Eigen::Index> window{0, 1, 2, 3, 4, 5, 6, 7, 8};
  auto term = std::make_shared<NormRmsTerm>("rms_tip_deflection");
  TermCase c = signalCase(term->rows(), 6, signal, [=](const SampledSignal& s, TermOutput out) {
    term->evaluate(s, window, out);
  });
  c.hand = [] {
    FixedSignal f{{0.0, 1.0}, MatrixXd::Zero(2, 2), std::vector<MatrixXd>(2, MatrixXd::Zero(2, 1))};
    f.values.col(0) << 3, 4;
    const NormRmsTerm t("rms");
    TermValue v;
    const std::vector<Eigen::Index> all{0, 1};
    t.evaluate(f.signal(), all, v.output(1, 1, false));
    return std::vector<HandCheck>{{"sqrt((25 + 0) / 2)", v.value[0], std::sqrt(12.5), 1e-15}};
  };
  return c;
}

// s = x[6]; with narrow = true the signal's Jacobians have 6 columns (s beyond them), else 7.
TermCase normEpigraphCase(int channels, bool narrow) {
  auto signal = std::make_shared<SineSignal>(channels, 10, 6, narrow ? 6 : 7, 27 + channels, 0.3);
  auto term = std::make_shared<NormEpigraphTerm>("tip_bound", std::vector<Eigen::Index>{0, 3, 5, 8},
                                                 signal->times(), 0.7, 6);
  auto values = std::make_shared<SignalValues>();
  auto s = std::make_shared<double>(0.0);
  TermCase c;
  c.rows = term->rows();
  c.n = 7;
  c.prepare = [=](const VectorXd& x) {
    signal->evaluate(x, values->values, values->jacobians);
    *s = x[6];
  };
  c.run = [=](TermOutput out) { term->evaluate(view(*signal, *values), *s, out); };
  c.hand = [] {
    const std::vector<double> times{0.0};
    FixedSignal f{times, MatrixXd(2, 1), std::vector<MatrixXd>(1, MatrixXd::Zero(2, 1))};
    f.values << 3, 4;
    const NormEpigraphTerm t("tip_bound", {0}, times, 0.5, 1);
    TermValue v;
    t.evaluate(f.signal(), 2.0, v.output(1, 2, true));
    return std::vector<HandCheck>{{"0.5 (25 - 4)", v.value[0], 10.5, 0.0},
                                  {"∂/∂s = -2 0.5 2", v.jacobian(0, 1), -2.0, 0.0}};
  };
  return c;
}

TermCase energyCase(bool whole) {
  auto signal = std::make_shared<SineSignal>(3, 12, 6, 6, 31);
  const double end = whole ? kInfinity : signal->times()[7];
  auto term = std::make_shared<EnergyTerm>();
  TermCase c = signalCase(
      term->rows(), 6, signal,
      [=](const SampledSignal& s, TermOutput out) { term->evaluate(s, end, out); }, whole);
  c.hand = [] {
    // τ = t on 0, 0.5, 1: trapezoid of t² = 0.5 (0 + 0.25) 0.5 + 0.5 (0.25 + 1) 0.5 = 0.375.
    FixedSignal f{{0.0, 0.5, 1.0}, MatrixXd(1, 3), std::vector<MatrixXd>(3, MatrixXd::Zero(1, 1))};
    f.values << 0.0, 0.5, 1.0;
    const EnergyTerm t;
    TermValue all, half;
    t.evaluate(f.signal(), kInfinity, all.output(1, 1, false));
    t.evaluate(f.signal(), 0.5, half.output(1, 1, false));
    return std::vector<HandCheck>{{"∫ t² on [0, 1]", all.value[0], 0.375, 1e-15},
                                  {"∫ t² on [0, 0.5]", half.value[0], 0.0625, 1e-15}};
  };
  return c;
}

TermCase absIntegralCase() {
  auto signal = std::make_shared<SineSignal>(2, 12, 6, 6, 32);
  const double end = signal->times()[9];
  auto term = std::make_shared<AbsIntegralTerm>("path_length");
  TermCase c = signalCase(term->rows(), 6, signal, [=](const SampledSignal& s, TermOutput out) {
    term->evaluate(s, end, out);
  });
  c.kink = [=](const VectorXd& x) {
    return valuesAt(*signal, x).leftCols(10).cwiseAbs().minCoeff();
  };
  c.hand = [] {
    FixedSignal f{{0.0, 1.0, 2.0}, MatrixXd(1, 3), std::vector<MatrixXd>(3, MatrixXd::Zero(1, 1))};
    f.values << 1.0, -1.0, 2.0;
    const AbsIntegralTerm t("path_length");
    TermValue v;
    t.evaluate(f.signal(), kInfinity, v.output(1, 1, false));
    return std::vector<HandCheck>{{"0.5 (1 + 1) + 0.5 (1 + 2)", v.value[0], 2.5, 0.0}};
  };
  return c;
}

TermCase absolutePowerCase() {
  auto tau = std::make_shared<SineSignal>(3, 12, 6, 6, 33),
       qd = std::make_shared<SineSignal>(3, 12, 6, 6, 34);
  auto term = std::make_shared<AbsolutePowerTerm>();
  auto tv = std::make_shared<SignalValues>(), qv = std::make_shared<SignalValues>();
  TermCase c;
  c.rows = term->rows();
  c.n = 6;
  c.prepare = [=](const VectorXd& x) {
    tau->evaluate(x, tv->values, tv->jacobians);
    qd->evaluate(x, qv->values, qv->jacobians);
  };
  c.run = [=](TermOutput out) { term->evaluate(view(*tau, *tv), view(*tau, *qv), kInfinity, out); };
  c.kink = [=](const VectorXd& x) {
    return valuesAt(*tau, x).cwiseProduct(valuesAt(*qd, x)).cwiseAbs().minCoeff();
  };
  c.hand = [] {
    const std::vector<double> times{0.0, 2.0};
    FixedSignal t{times, MatrixXd(1, 2), std::vector<MatrixXd>(2, MatrixXd::Zero(1, 1))}, w = t;
    t.values << 1.0, 2.0;
    w.values << -3.0, 1.0;
    TermValue v;
    AbsolutePowerTerm().evaluate(t.signal(), w.signal(), kInfinity, v.output(1, 1, false));
    return std::vector<HandCheck>{{"0.5 (|1 (-3)| + |2 1|) 2", v.value[0], 5.0, 0.0}};
  };
  return c;
}

TermCase durationCase(bool fixed) {
  auto term = std::make_shared<DurationTerm>(fixed ? DurationTerm::fixed({1.0, 2.5})
                                                   : DurationTerm({1, 3, 4}));
  auto x = std::make_shared<VectorXd>();
  TermCase c;
  c.rows = term->rows();
  c.n = 6;
  c.prepare = [=](const VectorXd& at) { *x = at; };
  c.run = [=](TermOutput out) { term->evaluate(*x, out); };
  c.hand = [fixed] {
    VectorXd at(6);
    at << 0.0, 0.5, 0.0, 1.25, 2.0, 0.0;
    TermValue v;
    (fixed ? DurationTerm::fixed({1.0, 2.5}) : DurationTerm({1, 3, 4}))
        .evaluate(at, v.output(1, 6, true));
    return std::vector<HandCheck>{{"duration", v.value[0], fixed ? 3.5 : 3.75, 0.0},
                                  {"∂/∂x3", v.jacobian(0, 3), fixed ? 0.0 : 1.0, 0.0}};
  };
  return c;
}

// Goal pose error: Components + RotationVector, or Distance + Angle; `small` puts the goal at the
// pose of x = 0 and the points within 1e-4 of it (the log map's small-angle branch).
TermCase goalPoseCase(bool distance_angle, bool small) {
  auto pose = std::make_shared<MovingPose>(6, 41, 0.5);
  Pose3 goal;
  if (small) {
    MatrixXd J;
    pose->evaluate(VectorXd::Zero(6), goal, J);
  } else {
    goal.position = Vector3d(0.3, -0.2, 0.5);
    goal.rotation = rotZ(0.4) * rotY(-0.3) * rotX(0.2);
  }
  GoalPoseTerm::Options options;
  options.position_tolerance = 1e-3;
  options.orientation_tolerance = 1e-2;
  if (distance_angle) {
    options.position = GoalPoseTerm::PositionError::Distance;
    options.orientation = GoalPoseTerm::OrientationError::Angle;
  }
  auto term = std::make_shared<GoalPoseTerm>(goal, options);
  auto reached = std::make_shared<Pose3>();
  auto J = std::make_shared<MatrixXd>();
  TermCase c;
  c.rows = term->rows();
  c.n = 6;
  c.spread = small ? 1e-4 : 1.0;
  c.prepare = [=](const VectorXd& x) { pose->evaluate(x, *reached, *J); };
  c.run = [=](TermOutput out) { term->evaluate(*reached, *J, out); };
  c.kink = [=](const VectorXd& x) {
    Pose3 p;
    MatrixXd jac;
    pose->evaluate(x, p, jac);
    const double angle = rotationLog(goal.rotation.transpose() * p.rotation).norm();
    if (!distance_angle) return pi - angle;
    return std::min({pi - angle, angle, (p.position - goal.position).norm()});
  };
  c.hand = [] {
    // A turn of 0.7 rad about (1, 2, 2)/3 from the identity: φ = 0.7 (1, 2, 2)/3.
    Pose3 at;
    at.position = Vector3d(1.0, 2.0, 3.0);
    at.rotation = Eigen::AngleAxisd(0.7, Vector3d(1, 2, 2) / 3.0).toRotationMatrix();
    Pose3 target;
    target.position = Vector3d(1.0, 2.0, 2.5);
    const GoalPoseTerm t(target, {});
    TermValue v;
    t.evaluate(at, v.output(t.size(), 0, false));
    return std::vector<HandCheck>{{"goal_z", v.value[2], 0.5, 1e-15},
                                  {"goal_rx", v.value[3], 0.7 / 3.0, 1e-15},
                                  {"goal_ry", v.value[4], 1.4 / 3.0, 1e-15},
                                  {"goal_rz", v.value[5], 1.4 / 3.0, 1e-15}};
  };
  return c;
}

// The error rotation near a half turn (|φ| about 3.0 to 3.1 rad, below π): J_l⁻¹ where sin θ -> 0.
TermCase goalPoseHalfTurnCase() {
  auto pose = std::make_shared<MovingPose>(6, 43, 0.02);
  Pose3 goal;
  MatrixXd J0;
  pose->evaluate(VectorXd::Zero(6), goal, J0);
  goal.rotation =
      goal.rotation * Eigen::AngleAxisd(3.05, Vector3d(2, -1, 2) / 3.0).toRotationMatrix();
  auto term = std::make_shared<GoalPoseTerm>(goal, GoalPoseTerm::Options{});
  auto reached = std::make_shared<Pose3>();
  auto J = std::make_shared<MatrixXd>();
  TermCase c;
  c.rows = term->rows();
  c.n = 6;
  c.prepare = [=](const VectorXd& x) { pose->evaluate(x, *reached, *J); };
  c.run = [=](TermOutput out) { term->evaluate(*reached, *J, out); };
  c.kink = [=](const VectorXd& x) {
    Pose3 p;
    MatrixXd jac;
    pose->evaluate(x, p, jac);
    return pi - rotationLog(goal.rotation.transpose() * p.rotation).norm();
  };
  c.hand = [] {
    // A half turn about z: |φ| = π along ±z.
    Pose3 at;
    at.rotation = rotZ(pi);
    const GoalPoseTerm t(Pose3{}, {GoalPoseTerm::PositionError::None,
                                   GoalPoseTerm::OrientationError::Angle, 0.0, 0.1});
    TermValue v;
    t.evaluate(at, v.output(1, 0, false));
    return std::vector<HandCheck>{{"goal_angle of a half turn", v.value[0], pi, 1e-15}};
  };
  return c;
}

TermCase planarGoalCase(bool components) {
  auto pose = std::make_shared<SineSignal>(3, 1, 6, 6, 42);
  const Eigen::Vector3d goal(0.2, -0.1, 2.9);
  PlanarGoalTerm::Options options;
  options.position = components ? PlanarGoalTerm::PositionError::Components
                                : PlanarGoalTerm::PositionError::Distance;
  options.position_tolerance = 0.01;
  options.heading_tolerance = 0.02;
  auto term = std::make_shared<PlanarGoalTerm>(goal, options);
  auto values = std::make_shared<SignalValues>();
  TermCase c;
  c.rows = term->rows();
  c.n = 6;
  c.prepare = [=](const VectorXd& x) { pose->evaluate(x, values->values, values->jacobians); };
  c.run = [=](TermOutput out) { term->evaluate(values->values.col(0), values->jacobians[0], out); };
  c.kink = [=](const VectorXd& x) {
    const Eigen::Vector3d p = valuesAt(*pose, x).col(0);
    const double a = p[2] - goal[2];
    return std::min(pi - std::abs(std::atan2(std::sin(a), std::cos(a))),
                    (p.head<2>() - goal.head<2>()).norm());
  };
  c.hand = [] {
    const PlanarGoalTerm t(Eigen::Vector3d(0.0, 0.0, -pi + 0.1),
                           {PlanarGoalTerm::PositionError::Distance, 1.0, 1.0});
    TermValue v;
    t.evaluate(Eigen::Vector3d(3.0, 4.0, pi - 0.1), v.output(2, 0, false));
    return std::vector<HandCheck>{{"goal_distance", v.value[0], 5.0, 0.0},
                                  {"goal_heading wraps", v.value[1], -0.2, 1e-12}};
  };
  return c;
}

// Points around the obstacles: p_k = base_k + 0.5 sin(...), base on a line through `through`.
std::shared_ptr<SineSignal> pointSignal(int channels, const Vector3d& through, unsigned seed) {
  auto s = std::make_shared<SineSignal>(channels, 12, 6, 6, seed, 0.5);
  MatrixXd base(channels, 12);
  for (int k = 0; k < 12; ++k) {
    const Vector3d p = through + (k - 5.5) * 0.25 * Vector3d(1.0, 0.6, 0.3);
    base.col(k) = p.head(channels);
  }
  s->setOffsets(base);
  return s;
}

Vector3d pointOf(const MatrixXd& values, Eigen::Index k) {
  Vector3d p = Vector3d::Zero();
  p.head(values.rows()) = values.col(k);
  return p;
}

TermCase clearanceCase(std::vector<Obstacle> obstacles, int channels,
                       ClearanceTerm::Minimum minimum, const Vector3d& through, unsigned seed) {
  auto signal = pointSignal(channels, through, seed);
  const std::vector<Eigen::Index> grid = constraintGrid(12, 0.02, 0.01);
  auto term = std::make_shared<ClearanceTerm>(obstacles, 0.25, 0.05, minimum);
  TermCase c = signalCase(term->rows(), 6, signal, [=](const SampledSignal& s, TermOutput out) {
    term->evaluate(s, grid, out);
  });
  c.kink = [=](const VectorXd& x) {
    const MatrixXd v = valuesAt(*signal, x);
    double gap = kInfinity;
    for (const Obstacle& o : obstacles) {
      std::vector<double> d;  // minus the clearance, so that the top gap is the argmin's
      for (const Eigen::Index k : grid)
        d.push_back(-signedDistance(o.shape, pointOf(v, k)).distance);
      gap = std::min(gap, topGap(d));
      const auto at = static_cast<std::size_t>(std::max_element(d.begin(), d.end()) - d.begin());
      for (std::size_t g = at == 0 ? 0 : at - 1; g <= std::min(at + 1, d.size() - 1); ++g) {
        gap = std::min(gap, shapeKink(o.shape, pointOf(v, grid[g])));
      }
      if (minimum == ClearanceTerm::Minimum::Refined && at > 0 && at + 1 < d.size()) {
        gap = std::min(gap, std::abs(d[at - 1] - 2 * d[at] + d[at + 1]));
      }
    }
    return gap;
  };
  c.hand = [] {
    const ClearanceTerm t({{Sphere{Vector3d::Zero(), 1.0}, ""},
                           {AlignedBox{Vector3d::Zero(), Vector3d::Ones()}, "box"},
                           {VerticalCylinder{Eigen::Vector2d::Zero(), 1.0, 0.0, 1.0}, "can"}},
                          0.25, 0.05);
    const std::vector<double> times{0.0, 1.0};
    FixedSignal f{times, MatrixXd(3, 2), std::vector<MatrixXd>(2, MatrixXd::Zero(3, 1))};
    f.values.col(0) << 2.0, 2.0, 2.0;  // the nearer sample for every obstacle
    f.values.col(1) << 3.0, 4.0, 5.0;
    TermValue v, far;
    const std::vector<Eigen::Index> both{0, 1}, second{1};
    t.evaluate(f.signal(), both, v.output(3, 1, false));
    t.evaluate(f.signal(), second, far.output(3, 1, false));
    const double rim0 =
        std::sqrt(std::pow(std::sqrt(8.0) - 1.0, 2) + 1.0);  // radial sqrt(8) - 1, axial 1
    return std::vector<HandCheck>{
        {"sphere: 2 sqrt(3) - 1 - R", v.value[0], 2.0 * std::sqrt(3.0) - 1.0 - 0.3, 1e-15},
        {"box corner: sqrt(3) - R", v.value[1], std::sqrt(3.0) - 0.3, 1e-15},
        {"cylinder rim at sample 0", v.value[2], rim0 - 0.3, 1e-15},
        {"cylinder rim at (3, 4, 5): sqrt(4² + 4²) - R", far.value[2], std::sqrt(32.0) - 0.3,
         1e-14}};
  };
  return c;
}

TermCase sampleClearanceCase() {
  const std::vector<Obstacle> obstacles{
      {Sphere{Vector3d(0.2, 0.1, 0.0), 0.6}, ""},
      {AlignedBox{Vector3d(-0.3, 0.0, 0.1), Vector3d(0.5, 0.4, 0.3)}, ""},
      {VerticalCylinder{Eigen::Vector2d(0.5, -0.2), 0.4, -0.2, 0.3}, ""},
      {HalfSpace{Vector3d(0.0, 0.6, 0.8), -0.5}, "floor"}};
  auto signal = pointSignal(3, Vector3d(0.0, 0.0, 0.0), 51);
  auto term = std::make_shared<SampleClearanceTerm>(
      obstacles, 0.1, 0.0, std::vector<Eigen::Index>{0, 2, 5, 6, 7, 11}, signal->times());
  TermCase c = signalCase(term->rows(), 6, signal,
                          [=](const SampledSignal& s, TermOutput out) { term->evaluate(s, out); });
  c.kink = [=](const VectorXd& x) {
    const MatrixXd v = valuesAt(*signal, x);
    double gap = kInfinity;
    for (const Eigen::Index k : {0, 2, 5, 6, 7, 11}) {
      for (const Obstacle& o : obstacles) gap = std::min(gap, shapeKink(o.shape, pointOf(v, k)));
    }
    return gap;
  };
  c.hand = [] {
    // Inside the unit cube at (0.5, 0, 0): depth 0.5 through the +x face; above a floor z >= -1.
    const std::vector<double> times{0.0};
    FixedSignal f{times, MatrixXd(3, 1), std::vector<MatrixXd>(1, MatrixXd::Zero(3, 1))};
    f.values << 0.5, 0.0, 0.0;
    const SampleClearanceTerm t({{AlignedBox{Vector3d::Zero(), Vector3d::Ones()}, ""},
                                 {HalfSpace{Vector3d::UnitZ(), -1.0}, "floor"},
                                 {VerticalCylinder{Eigen::Vector2d(3.0, 4.0), 1.0}, ""}},
                                0.0, 0.0, {0}, times);
    TermValue v;
    t.evaluate(f.signal(), v.output(3, 1, false));
    return std::vector<HandCheck>{{"inside box", v.value[0], -0.5, 0.0},
                                  {"floor", v.value[1], 1.0, 0.0},
                                  {"infinite cylinder: |(2.5, 4)| - 1", v.value[2],
                                   std::sqrt(2.5 * 2.5 + 4.0 * 4.0) - 1.0, 1e-15}};
  };
  return c;
}

const std::map<std::string, Factory>& factories() {
  static const std::map<std::string, Factory> all = {
      {"joint_limits", jointLimitsCase},
      {"peak_abs", peakAbsCase},
      {"sample_bounds", sampleBoundsCase},
      {"norm_peak_2d", [] { return normPeakCase(2); }},
      {"norm_peak_3d", [] { return normPeakCase(3); }},
      {"norm_rms", normRmsCase},
      {"norm_epigraph_narrow", [] { return normEpigraphCase(2, true); }},
      {"norm_epigraph_3d", [] { return normEpigraphCase(3, false); }},
      {"energy_window", [] { return energyCase(false); }},
      {"energy_whole", [] { return energyCase(true); }},
      {"abs_integral", absIntegralCase},
      {"absolute_power", absolutePowerCase},
      {"duration_free", [] { return durationCase(false); }},
      {"duration_fixed", [] { return durationCase(true); }},
      {"goal_pose_components", [] { return goalPoseCase(false, false); }},
      {"goal_pose_distance_angle", [] { return goalPoseCase(true, false); }},
      {"goal_pose_small_angle", [] { return goalPoseCase(false, true); }},
      {"goal_pose_half_turn", [] { return goalPoseHalfTurnCase(); }},
      {"planar_goal_distance", [] { return planarGoalCase(false); }},
      {"planar_goal_components", [] { return planarGoalCase(true); }},
      {"clearance_sphere",
       [] {
         return clearanceCase({{Sphere{Vector3d(0.1, 0.0, 0.1), 0.5}, ""}}, 3,
                              ClearanceTerm::Minimum::Sampled, Vector3d(0.0, 0.2, 0.0), 61);
       }},
      {"clearance_box",
       [] {
         return clearanceCase({{AlignedBox{Vector3d(0.0, 0.1, 0.0), Vector3d(0.6, 0.3, 0.4)}, ""}},
                              3, ClearanceTerm::Minimum::Sampled, Vector3d(0.1, 0.0, 0.0), 62);
       }},
      {"clearance_cylinder_refined",
       [] {
         return clearanceCase({{VerticalCylinder{Eigen::Vector2d(0.2, 0.1), 0.4, -0.3, 0.2}, ""}},
                              3, ClearanceTerm::Minimum::Refined, Vector3d(0.0, 0.0, 0.0), 63);
       }},
      {"clearance_planar_refined",
       [] {
         return clearanceCase({{VerticalCylinder{Eigen::Vector2d(0.3, 0.0), 0.3}, ""},
                               {VerticalCylinder{Eigen::Vector2d(-0.6, 0.5), 0.2}, ""},
                               {HalfSpace{Vector3d::UnitX(), -1.0}, "workspace_xmin"},
                               {HalfSpace{-Vector3d::UnitY(), -1.2}, "workspace_ymax"}},
                              2, ClearanceTerm::Minimum::Refined, Vector3d(0.0, 0.0, 0.0), 64);
       }},
      {"sample_clearance", sampleClearanceCase},
  };
  return all;
}

std::vector<std::string> caseNames() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : factories()) names.push_back(name);
  return names;
}

// ---- the contract -------------------------------------------------------------------------------

class TermContract : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { term_ = factories().at(GetParam())(); }

  VectorXd randomPoint(std::mt19937& rng) const {
    std::uniform_real_distribution<double> u(-term_.spread, term_.spread);
    return VectorXd::NullaryExpr(term_.n, [&] { return u(rng); });
  }
  TermValue evaluate(const VectorXd& x, bool with_jacobian) const {
    term_.prepare(x);
    TermValue v;
    term_.run(v.output(term_.rows.size(), term_.n, with_jacobian));
    return v;
  }

  TermCase term_;
};

TEST_P(TermContract, RowsAreConsistent) {
  const TermRows& rows = term_.rows;
  ASSERT_GT(rows.size(), 0);
  EXPECT_EQ(rows.lower.size(), rows.size());
  EXPECT_EQ(rows.upper.size(), rows.size());
  const std::set<std::string> unique(rows.names.begin(), rows.names.end());
  EXPECT_EQ(static_cast<int>(unique.size()), rows.size()) << "row names repeat";
  for (int r = 0; r < rows.size(); ++r) {
    EXPECT_FALSE(rows.names[static_cast<std::size_t>(r)].empty());
    EXPECT_LE(rows.lower[r], rows.upper[r]) << rows.names[static_cast<std::size_t>(r)];
  }
  const TermValue v = evaluate(VectorXd::Zero(term_.n), true);
  EXPECT_EQ(v.value.size(), rows.size());
  EXPECT_EQ(v.jacobian.rows(), rows.size());
  EXPECT_EQ(v.jacobian.cols(), term_.n);
}

TEST_P(TermContract, ValuesOnlyEqualTheValuesOfFullEvaluations) {
  std::mt19937 rng(7);
  for (int i = 0; i < 5; ++i) {
    const VectorXd x = randomPoint(rng);
    const TermValue full = evaluate(x, true), values = evaluate(x, false);
    EXPECT_EQ(values.jacobian.size(), 0);
    ASSERT_EQ(values.value.size(), full.value.size());
    for (Eigen::Index r = 0; r < full.value.size(); ++r) EXPECT_EQ(values.value[r], full.value[r]);
  }
}

TEST_P(TermContract, JacobianMatchesCentralDifferences) {
  std::mt19937 rng(2024);
  double worst = 0.0;
  int checked = 0;
  for (int i = 0; i < kPoints; ++i) {
    const VectorXd x = randomPoint(rng);
    if (term_.kink(x) < kKinkMargin) continue;
    const TermValue at = evaluate(x, true);
    ASSERT_TRUE(at.value.allFinite() && at.jacobian.allFinite());
    for (int j = 0; j < term_.n; ++j) {
      VectorXd xp = x, xm = x;
      xp[j] += term_.step;
      xm[j] -= term_.step;
      const VectorXd fd =
          (evaluate(xp, false).value - evaluate(xm, false).value) / (2.0 * term_.step);
      for (Eigen::Index r = 0; r < fd.size(); ++r) {
        const double error =
            std::abs(at.jacobian(r, j) - fd[r]) / std::max(1.0, std::abs(at.jacobian(r, j)));
        worst = std::max(worst, error);
        EXPECT_LE(error, kTolerance)
            << term_.rows.names[static_cast<std::size_t>(r)] << " / x" << j << ": analytic "
            << at.jacobian(r, j) << ", central difference " << fd[r];
      }
    }
    ++checked;
  }
  EXPECT_GE(checked, kPoints * 3 / 4) << "too many points near kinks";
  RecordProperty("worst_relative_error", std::to_string(worst));
  std::cout << "[ worst FD ] " << GetParam() << ": " << worst << " over " << checked << " points\n";
}

TEST_P(TermContract, EvaluateDoesNotAllocate) {
#if FLEXPLAN_COUNTS_ALLOCATIONS
  std::mt19937 rng(5);
  term_.prepare(randomPoint(rng));
  for (const bool with_jacobian : {false, true}) {
    TermValue v;
    const TermOutput out = v.output(term_.rows.size(), term_.n, with_jacobian);
    g_allocations = 0;
    g_counting = true;
    term_.run(out);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << (with_jacobian ? "with" : "without") << " Jacobian";
  }
#else
  GTEST_SKIP() << "allocation counting needs glibc without sanitizers";
#endif
}

TEST_P(TermContract, HandComputedValues) {
  for (const HandCheck& h : term_.hand()) EXPECT_NEAR(h.actual, h.expected, h.tolerance) << h.what;
}

INSTANTIATE_TEST_SUITE_P(AllTerms, TermContract, ::testing::ValuesIn(caseNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace flexplan
