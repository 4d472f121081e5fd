#include "flexplan/planning/flexible_arm_problem.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "flexplan/planning/planar_redundancy.hpp"

namespace flexplan {
namespace {

constexpr double kPi = std::numbers::pi;

const FlexibleChainParams& chainParams(const ProblemSpec& spec) {
  const auto* params = std::get_if<FlexibleChainParams>(&spec.robot);
  if (params == nullptr) {
    throw std::invalid_argument("robot: a flexible-arm problem needs robot.type planar_flexible_chain");
  }
  return *params;
}

std::string joint(const char* prefix, int j) { return prefix + std::to_string(j + 1); }

std::pair<double, double> limitOr(const std::vector<std::pair<double, double>>& limits, int j,
                                  std::pair<double, double> fallback) {
  return limits.empty() ? fallback : limits[static_cast<std::size_t>(j)];
}

// Rest-to-rest quintic timing s(τ), τ ∈ [0, 1]: the straight joint-space line used as the start.
double quinticShape(double tau) { return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau); }
double quinticShapeRate(double tau) { return 30 * tau * tau * (1 - tau) * (1 - tau); }

Eigen::VectorXd linkLengths(const FlexibleChainModel& model) {
  Eigen::VectorXd lengths(model.nq());
  for (int i = 0; i < model.nq(); ++i) lengths[i] = model.params().links[i].length;
  return lengths;
}

// Samples of `values` at times within [t0, t1].
template <class Fn>
void forWindow(const std::vector<double>& times, double t0, double t1, Fn&& fn) {
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (times[k] >= t0 - 1e-12 && times[k] <= t1 + 1e-12) fn(k);
  }
}

}  // namespace

FlexibleArmProblem::FlexibleArmProblem(const ProblemSpec& spec)
    : PlanningProblem(spec), model_(chainParams(spec)) {
  const SimulationSpec& sim = spec.simulation;
  integrator_.rtol = sim.rtol;
  integrator_.atol = sim.atol;
  integrator_.max_steps = sim.max_steps;
  // BDF2 is A-stable on the undamped high-frequency element modes (see IntegratorOptions).
  integrator_.max_order = 2;
  integrator_.validate();
  if (spec.goal.kind == GoalSpec::Kind::None) {
    throw std::invalid_argument("goal: planning needs a goal section ({q: [...]} or {position: [x, y]})");
  }
  if (spec.objective.type == "residual_vibration" && !(spec.objective.settle_time > 0.0)) {
    throw std::invalid_argument(
        "objective.settle_time: residual_vibration needs a settling window > 0 s after arrival");
  }
  buildVariables();
  buildConstraints();
}

void FlexibleArmProblem::buildVariables() {
  const ProblemSpec& s = spec();
  const int n = model_.nq();
  const int vias = s.trajectory.via_points;
  if (s.goal.kind == GoalSpec::Kind::Cartesian) {
    if (!s.goal.redundancy) {
      redundancy_index_ = static_cast<int>(variables_.size());
      // Pointing the last link at the goal keeps the wrist deep inside the workspace.
      const double toward_goal = std::atan2(s.goal.position.y(), s.goal.position.x());
      variables_.push_back({"goal.phi", "rad", "absolute angle of the last link at the goal", -kPi,
                            kPi, toward_goal});
    }
    if (s.goal.elbow == GoalSpec::Elbow::Free) {
      elbow_index_ = static_cast<int>(variables_.size());
      variables_.push_back({"goal.elbow", "-", "elbow branch at the goal: up if >= 0, else down",
                            -1.0, 1.0, s.start_q[1] >= 0 ? 0.5 : -0.5});
    }
  }
  const Eigen::VectorXd durations = Eigen::Map<const Eigen::VectorXd>(
      s.trajectory.segment_durations.data(),
      static_cast<Eigen::Index>(s.trajectory.segment_durations.size()));
  Eigen::VectorXd goal_starts(static_cast<Eigen::Index>(variables_.size()));
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    goal_starts[static_cast<Eigen::Index>(i)] = variables_[i].start;
  }
  const Eigen::VectorXd q_goal = goalPosture(goal_starts).q;
  const double total = durations.sum();
  via_index_ = static_cast<int>(variables_.size());
  double t_via = 0.0;
  for (int k = 0; k < vias; ++k) {
    t_via += durations[k];
    const double tau = t_via / total;
    const std::string via = "via" + std::to_string(k + 1) + ".";
    for (int j = 0; j < n; ++j) {
      const auto [lo, hi] = limitOr(s.limits.q, j, {-2 * kPi, 2 * kPi});
      const double start = s.start_q[j] + (q_goal[j] - s.start_q[j]) * quinticShape(tau);
      variables_.push_back({via + joint("q", j), "rad", "joint angle at via point", lo, hi,
                            std::clamp(start, lo, hi)});
    }
    for (int j = 0; j < n; ++j) {
      const auto [lo, hi] = limitOr(s.limits.qd, j, {-10.0, 10.0});
      const double start = (q_goal[j] - s.start_q[j]) * quinticShapeRate(tau) / total;
      variables_.push_back({via + joint("qd", j), "rad/s", "joint velocity at via point", lo, hi,
                            std::clamp(start, lo, hi)});
    }
  }
  if (s.trajectory.free_durations) {
    duration_index_ = static_cast<int>(variables_.size());
    const auto [lo, hi] = s.trajectory.duration_bounds;
    for (int k = 0; k <= vias; ++k) {
      variables_.push_back({"T" + std::to_string(k + 1), "s", "segment duration", lo, hi,
                            std::clamp(durations[k], lo, hi)});
    }
  }
}

void FlexibleArmProblem::buildConstraints() {
  const ProblemSpec& s = spec();
  const int n = model_.nq();
  std::vector<double> lo, hi;
  auto add = [&](std::string name, double l, double h) {
    constraint_names_.push_back(std::move(name));
    lo.push_back(l);
    hi.push_back(h);
  };
  const std::pair<const char*, const std::vector<std::pair<double, double>>*> quantities[] = {
      {"q", &s.limits.q}, {"qd", &s.limits.qd}, {"qdd", &s.limits.qdd}};
  for (const auto& [name, limits] : quantities) {
    if (limits->empty()) continue;
    for (int j = 0; j < n; ++j) {
      const auto [l, h] = (*limits)[static_cast<std::size_t>(j)];
      add(std::string(name) + "_max" + std::to_string(j + 1), -kInfinity, h);
      add(std::string(name) + "_min" + std::to_string(j + 1), l, kInfinity);
    }
  }
  for (std::size_t j = 0; j < s.limits.tau.size(); ++j) {
    add("tau_peak" + std::to_string(j + 1), -kInfinity, s.limits.tau[j]);
  }
  if (s.goal.kind == GoalSpec::Kind::Cartesian) add("reach_margin", 0.0, kInfinity);
  g_lower_ = Eigen::Map<Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  g_upper_ = Eigen::Map<Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
}

FlexibleArmProblem::GoalPosture FlexibleArmProblem::goalPosture(const Eigen::VectorXd& x) const {
  const GoalSpec& goal = spec().goal;
  if (goal.kind == GoalSpec::Kind::Joint) return {goal.q, kInfinity};
  const PlanarRedundantArm arm(linkLengths(model_));
  const double phi = redundancy_index_ >= 0 ? x[redundancy_index_] : goal.redundancy.value_or(0.0);
  ElbowBranch branch = goal.elbow == GoalSpec::Elbow::Down ? ElbowBranch::Down : ElbowBranch::Up;
  if (elbow_index_ >= 0) branch = x[elbow_index_] >= 0.0 ? ElbowBranch::Up : ElbowBranch::Down;
  const PlanarIkResult ik = arm.inverse(goal.position.x(), goal.position.y(), phi, branch);
  return {ik.q, ik.margin};
}

TrajectoryParameters FlexibleArmProblem::trajectoryParameters(const Eigen::VectorXd& x) const {
  if (x.size() != numVariables()) {
    throw std::invalid_argument("decision vector: expected " + std::to_string(numVariables()) +
                                " entries, got " + std::to_string(x.size()));
  }
  const ProblemSpec& s = spec();
  const int n = model_.nq();
  const int vias = s.trajectory.via_points;
  TrajectoryParameters p;
  p.q0 = s.start_q;
  p.via_q.resize(n, vias);
  p.via_qd.resize(n, vias);
  for (int k = 0; k < vias; ++k) {
    p.via_q.col(k) = x.segment(via_index_ + 2 * n * k, n);
    p.via_qd.col(k) = x.segment(via_index_ + 2 * n * k + n, n);
  }
  p.q_goal = goalPosture(x).q;
  p.durations.resize(vias + 1);
  for (int k = 0; k <= vias; ++k) {
    p.durations[k] = duration_index_ >= 0 ? x[duration_index_ + k]
                                          : s.trajectory.segment_durations[static_cast<std::size_t>(k)];
  }
  return p;
}

double FlexibleArmProblem::simulatedDuration(const Eigen::VectorXd& x) const {
  const double motion = trajectoryParameters(x).durations.sum();
  double end = motion + spec().objective.settle_time;
  if (spec().objective.window) end = std::max(end, spec().objective.window->second);
  return end;
}

ArmResponse FlexibleArmProblem::simulate(const Eigen::VectorXd& x,
                                         const std::vector<double>& times) const {
  const QuarticQuinticTrajectory trajectory(trajectoryParameters(x));
  const JointMotionFn motion = [&trajectory](double t, Eigen::Ref<Eigen::VectorXd> q,
                                             Eigen::Ref<Eigen::VectorXd> qd,
                                             Eigen::Ref<Eigen::VectorXd> qdd) {
    trajectory.evaluate(t, q, qd, qdd);
  };
  return simulatePrescribedMotion(model_, motion, times, integrator_);
}

double FlexibleArmProblem::objectiveValue(const ArmResponse& r, double motion_end) const {
  const ObjectiveSpec& obj = spec().objective;
  const std::string& type = obj.type;
  if (type == "duration") return motion_end;
  if (type == "energy") {
    double sum = 0.0;
    for (std::size_t k = 1; k < r.times.size() && r.times[k] <= motion_end + 1e-12; ++k) {
      sum += 0.5 * (r.tau.col(k).squaredNorm() + r.tau.col(k - 1).squaredNorm()) *
             (r.times[k] - r.times[k - 1]);
    }
    return sum;
  }
  double t0 = 0.0, t1 = motion_end;
  if (type == "residual_vibration") {
    t0 = motion_end;
    t1 = motion_end + obj.settle_time;
  } else if (obj.window) {
    std::tie(t0, t1) = *obj.window;
  }
  double peak = 0.0, sum_sq = 0.0;
  int count = 0;
  forWindow(r.times, t0, t1, [&](std::size_t k) {
    peak = std::max(peak, r.tip_deflection_norm[static_cast<Eigen::Index>(k)]);
    sum_sq += std::pow(r.tip_deflection_norm[static_cast<Eigen::Index>(k)], 2);
    ++count;
  });
  if (type == "rms_tip_deflection") return count > 0 ? std::sqrt(sum_sq / count) : 0.0;
  return peak;  // peak_tip_deflection, residual_vibration
}

void FlexibleArmProblem::evaluate(const Eigen::VectorXd& x, bool /*want_gradients*/,
                                  NlpEvaluation& out) const {
  out.ok = true;
  out.error.clear();
  out.has_gradients = false;
  out.constraints.resize(numConstraints());
  try {
    const ProblemSpec& s = spec();
    const int n = model_.nq();
    const TrajectoryParameters params = trajectoryParameters(x);
    const QuarticQuinticTrajectory trajectory(params);
    const std::vector<JointExtrema> extrema = trajectory.jointExtrema();
    int g = 0;
    const std::pair<const std::vector<std::pair<double, double>>*,
                    const TrajectoryQuantityExtrema JointExtrema::*>
        quantities[] = {{&s.limits.q, &JointExtrema::position},
                        {&s.limits.qd, &JointExtrema::velocity},
                        {&s.limits.qdd, &JointExtrema::acceleration}};
    for (const auto& [limits, member] : quantities) {
      if (limits->empty()) continue;
      for (int j = 0; j < n; ++j) {
        const TrajectoryQuantityExtrema& e = extrema[static_cast<std::size_t>(j)].*member;
        out.constraints[g++] = e.max.value;
        out.constraints[g++] = e.min.value;
      }
    }
    const double motion_end = params.durations.sum();
    const ArmResponse r = simulate(x, uniformTimes(simulatedDuration(x), s.simulation.output_dt));
    if (!r.ok()) {
      out.ok = false;
      out.error = "simulation failed: " + r.integration.message;
      return;
    }
    if (!s.limits.tau.empty()) {
      // Torque limits on the constraint grid: every stride-th output sample.
      const int stride = std::max(1, static_cast<int>(std::lround(s.simulation.constraint_dt /
                                                                  s.simulation.output_dt)));
      Eigen::VectorXd peak = Eigen::VectorXd::Zero(n);
      for (Eigen::Index k = 0; k < r.tau.cols(); k += stride) {
        peak = peak.cwiseMax(r.tau.col(k).cwiseAbs());
      }
      peak = peak.cwiseMax(r.tau.rightCols(1).cwiseAbs());
      for (int j = 0; j < n; ++j) out.constraints[g++] = peak[j];
    }
    if (s.goal.kind == GoalSpec::Kind::Cartesian) out.constraints[g++] = goalPosture(x).margin;
    out.objective = objectiveValue(r, motion_end);
    if (!std::isfinite(out.objective) || !out.constraints.allFinite()) {
      out.ok = false;
      out.error = "objective or constraints not finite";
    }
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
}

RunRecord FlexibleArmProblem::record(const Eigen::VectorXd& x) const {
  const ProblemSpec& s = spec();
  const int n = model_.nq();
  RunRecord rec;
  const TrajectoryParameters params = trajectoryParameters(x);
  const double motion_end = params.durations.sum();
  const ArmResponse r = simulate(x, uniformTimes(simulatedDuration(x), s.simulation.output_dt));
  rec.ok = r.ok();
  rec.message = r.integration.message;
  rec.stats = r.integration.stats;
  rec.columns = {"t"};
  for (const char* prefix : {"q", "qd", "qdd", "tau"}) {
    for (int j = 0; j < n; ++j) rec.columns.push_back(joint(prefix, j));
  }
  for (const char* c : {"tip_dx", "tip_dy", "tip_deflection"}) rec.columns.push_back(c);
  const Eigen::Index K = static_cast<Eigen::Index>(r.times.size());
  rec.table.resize(K, static_cast<Eigen::Index>(rec.columns.size()));
  for (Eigen::Index k = 0; k < K; ++k) {
    rec.table(k, 0) = r.times[static_cast<std::size_t>(k)];
    rec.table.block(k, 1, 1, n) = r.q.col(k).transpose();
    rec.table.block(k, 1 + n, 1, n) = r.qd.col(k).transpose();
    rec.table.block(k, 1 + 2 * n, 1, n) = r.qdd.col(k).transpose();
    rec.table.block(k, 1 + 3 * n, 1, n) = r.tau.col(k).transpose();
    rec.table(k, 1 + 4 * n) = r.tip_deflection(0, k);
    rec.table(k, 2 + 4 * n) = r.tip_deflection(1, k);
    rec.table(k, 3 + 4 * n) = r.tip_deflection_norm[k];
  }
  for (int j = 0; j < n; ++j) {
    const auto lim = [&](const std::vector<std::pair<double, double>>& v, const char* p) {
      if (!v.empty()) rec.column_limits[joint(p, j)] = v[static_cast<std::size_t>(j)];
    };
    lim(s.limits.q, "q");
    lim(s.limits.qd, "qd");
    lim(s.limits.qdd, "qdd");
    if (!s.limits.tau.empty()) {
      const double t = s.limits.tau[static_cast<std::size_t>(j)];
      rec.column_limits[joint("tau", j)] = {-t, t};
    }
  }
  if (K > 0) {
    for (int j = 0; j < n; ++j) rec.metrics["peak_abs_" + joint("tau", j)] = r.tau.row(j).cwiseAbs().maxCoeff();
    rec.metrics["peak_tip_deflection"] = r.tip_deflection_norm.maxCoeff();
    rec.metrics["objective"] = objectiveValue(r, motion_end);
    double residual = 0.0;
    forWindow(r.times, motion_end, r.times.back(),
              [&](std::size_t k) { residual = std::max(residual, r.tip_deflection_norm[static_cast<Eigen::Index>(k)]); });
    rec.metrics["residual_tip_deflection"] = residual;
  }
  rec.metrics["motion_duration"] = motion_end;
  rec.metrics["simulated_duration"] = r.times.empty() ? 0.0 : r.times.back();
  const int frames = 9;
  for (int f = 0; f < frames && K > 0; ++f) {
    const double t = motion_end * f / (frames - 1);
    const auto it = std::lower_bound(r.times.begin(), r.times.end(), t - 1e-12);
    if (it == r.times.end()) break;
    const Eigen::Index k = it - r.times.begin();
    rec.frames.push_back({r.times[static_cast<std::size_t>(k)], {armShape(model_, r.q.col(k), r.phi.col(k))}});
  }
  rec.targets.push_back(rigidEndpointPosition(model_, s.start_q));
  rec.targets.push_back(rigidEndpointPosition(model_, params.q_goal));
  return rec;
}

std::vector<double> flexibleChainModes(const ProblemSpec& spec, const Eigen::VectorXd& q,
                                       JointCondition condition) {
  const FlexibleChainModel model(chainParams(spec));
  return naturalFrequencies(model, q, condition);
}

}  // namespace flexplan
