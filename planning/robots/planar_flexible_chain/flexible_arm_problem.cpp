#include "planning/robots/planar_flexible_chain/flexible_arm_problem.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "planning/robots/planar_flexible_chain/planar_flexible_chain_kind.hpp"
#include "planning/robots/planar_flexible_chain/planar_redundancy.hpp"

namespace flexplan {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr const char* kPeakBoundName = "peak_bound";

SensitivityOptions sensitivityOptions(const SensitivitySpec& spec) {
  SensitivityOptions o;
  o.method = spec.method == "simultaneous" ? SensitivityMethod::Simultaneous : SensitivityMethod::Staggered;
  o.rhs = spec.rhs == "difference_quotient" ? SensitivityRhs::DifferenceQuotient : SensitivityRhs::Exact;
  o.error_control = spec.error_control;
  o.rtol = spec.rtol;
  o.atol = spec.atol;
  o.validate();
  return o;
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

FlexibleArmProblem::FlexibleArmProblem(const ProblemSpec& spec, const Formulation& formulation)
    : PlanningProblem(spec), model_(flexibleChainParams(spec)) {
  const SimulationSpec& sim = spec.simulation;
  integrator_.rtol = sim.rtol;
  integrator_.atol = sim.atol;
  integrator_.max_steps = sim.max_steps;
  // BDF2 is A-stable on the undamped high-frequency element modes (see IntegratorOptions).
  integrator_.max_order = sim.max_order;
  integrator_.validate();
  if (!spec.environment.empty()) {
    throw std::invalid_argument("environment: obstacles and workspaces are not supported for a flexible arm yet");
  }
  if (spec.goal.kind == GoalSpec::Kind::None) {
    throw std::invalid_argument("goal: planning needs a goal section ({q: [...]} or {position: [x, y]})");
  }
  if (spec.objective.type == "residual_vibration" && !(spec.objective.settle_time > 0.0)) {
    throw std::invalid_argument(
        "objective.settle_time: residual_vibration needs a settling window > 0 s after arrival");
  }
  exact_gradients_ = sim.gradient == "sensitivity";
  sensitivity_ = sensitivityOptions(sim.sensitivity);
  buildVariables();
  for (int i = 0; i < static_cast<int>(variables_.size()); ++i) {
    if (i != elbow_index_) sensitivity_variables_.push_back(i);  // the branch is discrete
  }
  chooseObjectiveForm(formulation);
  if (form_ == ObjectiveForm::Epigraph) addPeakBoundVariable();
  buildConstraints();
}

void FlexibleArmProblem::chooseObjectiveForm(const Formulation& formulation) {
  const ProblemSpec& s = spec();
  const bool peak = s.objective.type == "peak_tip_deflection" || s.objective.type == "residual_vibration";
  const bool fixed_durations = !s.trajectory.free_durations;
  if (s.objective.form == "epigraph") {
    if (!peak) {
      throw std::invalid_argument("objective.form: epigraph needs a peak objective (peak_tip_deflection or "
                                  "residual_vibration), got " + s.objective.type);
    }
    if (!fixed_durations) {
      throw std::invalid_argument("objective.form: epigraph needs fixed segment durations "
                                  "(trajectory.free_durations: false): its sample count must not depend on x");
    }
    form_ = ObjectiveForm::Epigraph;
  } else if (s.objective.form == "auto") {
    // The solver registry says which optimizers the smooth form helps (SQP-type methods; not
    // Ipopt, whose log barrier over the thousands of epigraph rows pushes s up at every iterate).
    form_ = peak && fixed_durations && formulation.smooth_peaks ? ObjectiveForm::Epigraph : ObjectiveForm::Direct;
  } else {
    form_ = ObjectiveForm::Direct;
  }
  if (form_ != ObjectiveForm::Epigraph) return;
  const auto& durations = s.trajectory.segment_durations;
  double motion_end = 0.0;
  for (double T : durations) motion_end += T;
  epigraph_times_ = uniformTimes(simulatedEnd(motion_end), s.simulation.output_dt);
  const auto [t0, t1] = objectiveWindow(motion_end);
  forWindow(epigraph_times_, t0, t1, [&](std::size_t k) { window_samples_.push_back(static_cast<Eigen::Index>(k)); });
  torque_samples_ = constraintGridSamples(static_cast<Eigen::Index>(epigraph_times_.size()));
}

// s starts just above the start point's peak, so the start is feasible for the epigraph rows.
void FlexibleArmProblem::addPeakBoundVariable() {
  bound_index_ = static_cast<int>(variables_.size());
  variables_.push_back({kPeakBoundName, "m", "epigraph bound on the peak tip deflection (minimized)", 0.0,
                        kInfinity, 0.0});
  const Eigen::VectorXd x0 = PlanningProblem::startPoint();
  double start = 1.0;  // fallback when the start cannot be simulated: any s >= 0 is a valid start
  const ArmResponse r = simulate(x0, epigraph_times_);
  if (r.ok()) start = 1.01 * objectiveValue(r, trajectoryParameters(x0).durations.sum()) + 1e-9;
  variables_.back().start = start;
  // Rows (d² − s²)/(2 s_ref) ≈ d − s in metres near the optimum: a feasibility tolerance of 1e-6
  // then means 1 µm, above the integrator's noise and below any deflection that matters.
  epigraph_scale_ = 1.0 / (2.0 * start);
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
  if (form_ == ObjectiveForm::Epigraph) {
    for (Eigen::Index k : torque_samples_) {
      const std::string at = fmt::format("@{:.4g}", epigraph_times_[static_cast<std::size_t>(k)]);
      for (std::size_t j = 0; j < s.limits.tau.size(); ++j) {
        add("tau" + std::to_string(j + 1) + at, -s.limits.tau[j], s.limits.tau[j]);
      }
    }
  } else {
    for (std::size_t j = 0; j < s.limits.tau.size(); ++j) {
      add("tau_peak" + std::to_string(j + 1), -kInfinity, s.limits.tau[j]);
    }
  }
  if (s.goal.kind == GoalSpec::Kind::Cartesian) add("reach_margin", 0.0, kInfinity);
  if (form_ == ObjectiveForm::Epigraph) {
    for (Eigen::Index k : window_samples_) {
      add(fmt::format("tip_bound@{:.4g}", epigraph_times_[static_cast<std::size_t>(k)]), -kInfinity, 0.0);
    }
  }
  g_lower_ = Eigen::Map<Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  g_upper_ = Eigen::Map<Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
}

FlexibleArmProblem::GoalPosture FlexibleArmProblem::goalPosture(const Eigen::VectorXd& x) const {
  const GoalSpec& goal = spec().goal;
  if (goal.kind == GoalSpec::Kind::Joint) return {goal.q, kInfinity, Eigen::VectorXd::Zero(goal.q.size()), 0.0};
  const PlanarRedundantArm arm(linkLengths(model_));
  const double phi = redundancy_index_ >= 0 ? x[redundancy_index_] : goal.redundancy.value_or(0.0);
  ElbowBranch branch = goal.elbow == GoalSpec::Elbow::Down ? ElbowBranch::Down : ElbowBranch::Up;
  if (elbow_index_ >= 0) branch = x[elbow_index_] >= 0.0 ? ElbowBranch::Up : ElbowBranch::Down;
  const PlanarIkResult ik = arm.inverse(goal.position.x(), goal.position.y(), phi, branch);
  return {ik.q, ik.margin, ik.dq_dphi, ik.dmargin_dphi};
}

void FlexibleArmProblem::checkSize(const Eigen::VectorXd& x) const {
  if (x.size() != numVariables()) {
    throw std::invalid_argument("decision vector: expected " + std::to_string(numVariables()) +
                                " entries, got " + std::to_string(x.size()));
  }
}

TrajectoryParameters FlexibleArmProblem::trajectoryParameters(const Eigen::VectorXd& x) const {
  checkSize(x);
  return trajectoryParameters(x, goalPosture(x));
}

TrajectoryParameters FlexibleArmProblem::trajectoryParameters(const Eigen::VectorXd& x,
                                                              const GoalPosture& goal) const {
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
  p.q_goal = goal.q;
  p.durations.resize(vias + 1);
  for (int k = 0; k <= vias; ++k) {
    p.durations[k] = duration_index_ >= 0 ? x[duration_index_ + k]
                                          : s.trajectory.segment_durations[static_cast<std::size_t>(k)];
  }
  return p;
}

double FlexibleArmProblem::simulatedDuration(const Eigen::VectorXd& x) const {
  return simulatedEnd(trajectoryParameters(x).durations.sum());
}

double FlexibleArmProblem::simulatedEnd(double motion_end) const {
  double end = motion_end + spec().objective.settle_time;
  if (spec().objective.window) end = std::max(end, spec().objective.window->second);
  return end;
}

std::pair<double, double> FlexibleArmProblem::objectiveWindow(double motion_end) const {
  const ObjectiveSpec& obj = spec().objective;
  if (obj.type == "residual_vibration") return {motion_end, motion_end + obj.settle_time};
  if (obj.window) return *obj.window;
  return {0.0, motion_end};
}

std::vector<Eigen::Index> FlexibleArmProblem::constraintGridSamples(Eigen::Index count) const {
  const SimulationSpec& sim = spec().simulation;
  const Eigen::Index stride = std::max<Eigen::Index>(1, std::lround(sim.constraint_dt / sim.output_dt));
  std::vector<Eigen::Index> samples;
  for (Eigen::Index k = 0; k < count; k += stride) samples.push_back(k);
  if (count > 0 && samples.back() != count - 1) samples.push_back(count - 1);
  return samples;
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
  const auto [t0, t1] = objectiveWindow(motion_end);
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

// One evaluate() call: the trajectory, its response and, with gradients, ∂p/∂x and the
// sensitivities of the recorded histories (columns = sensitivity_variables_).
struct FlexibleArmProblem::Evaluation {
  Evaluation(const Eigen::VectorXd& point, bool with_gradients) : x(point), gradients(with_gradients) {}
  const Eigen::VectorXd& x;
  bool gradients = false;
  GoalPosture goal;  ///< the IK at x, computed once
  TrajectoryParameters params;
  double motion_end = 0.0;
  Eigen::MatrixXd P;  ///< ∂p/∂x, parameterCount() x Ns
  ArmResponse response;
  ArmSensitivities sensitivities;
};

Eigen::MatrixXd FlexibleArmProblem::trajectoryJacobian(const GoalPosture& goal) const {
  const int n = model_.nq();
  const TrajectoryParameterLayout layout{n, spec().trajectory.via_points};
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(layout.size(), static_cast<Eigen::Index>(sensitivity_variables_.size()));
  for (Eigen::Index c = 0; c < P.cols(); ++c) {
    const int i = sensitivity_variables_[static_cast<std::size_t>(c)];
    if (i == redundancy_index_) {
      for (int j = 0; j < n; ++j) P(layout.goal(j), c) = goal.dq_dphi[j];
    } else if (duration_index_ >= 0 && i >= duration_index_) {
      P(layout.duration(i - duration_index_), c) = 1.0;
    } else {
      const int k = (i - via_index_) / (2 * n);
      const int w = (i - via_index_) % (2 * n);
      P(w < n ? layout.viaPosition(k, w) : layout.viaVelocity(k, w - n), c) = 1.0;
    }
  }
  return P;
}

ArmResponse FlexibleArmProblem::simulateWithSensitivities(const TrajectoryParameters& params,
                                                          const Eigen::MatrixXd& P,
                                                          const std::vector<double>& times,
                                                          ArmSensitivities& sensitivities) const {
  const QuarticQuinticTrajectory trajectory(params);
  const int n = model_.nq();
  const TrajectoryParameterLayout layout{n, params.viaPoints()};
  const Eigen::VectorXd p0 = layout.pack(params);
  // Scratch reused by every callback of this one simulation (single-threaded, no allocation).
  Eigen::MatrixXd dq_dp(n, P.rows()), dqd_dp(n, P.rows()), dqdd_dp(n, P.rows());
  Eigen::VectorXd sigma;
  std::optional<QuarticQuinticTrajectory> perturbed;

  ParametricJointMotion motion;
  motion.parameters = static_cast<int>(P.cols());
  motion.values = [&](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                      Eigen::Ref<Eigen::VectorXd> qdd) { trajectory.evaluate(t, q, qd, qdd); };
  motion.with_derivatives = [&](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::MatrixXd> dq,
                                Eigen::Ref<Eigen::MatrixXd> dqd, Eigen::Ref<Eigen::MatrixXd> dqdd) {
    trajectory.evaluateWithDerivatives(t, q, qd, qdd, dq_dp, dqd_dp, dqdd_dp);
    dq.noalias() = dq_dp * P;
    dqd.noalias() = dqd_dp * P;
    dqdd.noalias() = dqdd_dp * P;
  };
  // For CVODES' difference quotients: the trajectory at p0 + P σ (rebuilt when σ changes).
  motion.perturbed = [&](const Eigen::VectorXd& s, double t, Eigen::Ref<Eigen::VectorXd> q,
                         Eigen::Ref<Eigen::VectorXd> qd, Eigen::Ref<Eigen::VectorXd> qdd) {
    if (!perturbed || sigma.size() != s.size() || sigma != s) {
      sigma = s;
      perturbed.emplace(layout.unpack(p0 + P * s, params.q0));
    }
    perturbed->evaluate(t, q, qd, qdd);
  };
  return simulatePrescribedMotionWithSensitivities(model_, motion, times, integrator_, sensitivity_,
                                                   sensitivities);
}

void FlexibleArmProblem::scatter(const Eigen::Ref<const Eigen::RowVectorXd>& by_column,
                                 Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> by_variable) const {
  for (Eigen::Index c = 0; c < by_column.size(); ++c) {
    by_variable[sensitivity_variables_[static_cast<std::size_t>(c)]] += by_column[c];
  }
}

void FlexibleArmProblem::evaluateConstraints(Evaluation& e, NlpEvaluation& out) const {
  const ProblemSpec& s = spec();
  const int n = model_.nq();
  const ArmResponse& r = e.response;
  const ArmSensitivities& ds = e.sensitivities;
  const std::vector<JointExtrema> extrema = QuarticQuinticTrajectory(e.params).jointExtrema();
  int g = 0;
  // value v at row g; with gradients, its derivative over the sensitivity columns
  const auto put = [&](double v, const auto& by_column) {
    out.constraints[g] = v;
    if (e.gradients) scatter(by_column, out.jacobian.row(g));
    ++g;
  };
  const std::pair<const std::vector<std::pair<double, double>>*,
                  const TrajectoryQuantityExtrema JointExtrema::*>
      quantities[] = {{&s.limits.q, &JointExtrema::position},
                      {&s.limits.qd, &JointExtrema::velocity},
                      {&s.limits.qdd, &JointExtrema::acceleration}};
  for (const auto& [limits, member] : quantities) {
    if (limits->empty()) continue;
    for (int j = 0; j < n; ++j) {
      const TrajectoryQuantityExtrema& q = extrema[static_cast<std::size_t>(j)].*member;
      put(q.max.value, e.gradients ? Eigen::RowVectorXd(q.max.gradient.transpose() * e.P) : Eigen::RowVectorXd());
      put(q.min.value, e.gradients ? Eigen::RowVectorXd(q.min.gradient.transpose() * e.P) : Eigen::RowVectorXd());
    }
  }
  const auto dtau = [&](Eigen::Index k, int j, double sign) {
    return e.gradients ? Eigen::RowVectorXd(sign * ds.dtau[static_cast<std::size_t>(k)].row(j)) : Eigen::RowVectorXd();
  };
  if (!s.limits.tau.empty()) {
    if (form_ == ObjectiveForm::Epigraph) {
      for (Eigen::Index k : torque_samples_) {
        for (int j = 0; j < n; ++j) put(r.tau(j, k), dtau(k, j, 1.0));
      }
    } else {
      const std::vector<Eigen::Index> grid = constraintGridSamples(r.tau.cols());
      for (int j = 0; j < n; ++j) {
        Eigen::Index peak = grid.front();
        for (Eigen::Index k : grid) {
          if (std::abs(r.tau(j, k)) > std::abs(r.tau(j, peak))) peak = k;
        }
        put(std::abs(r.tau(j, peak)), dtau(peak, j, r.tau(j, peak) >= 0.0 ? 1.0 : -1.0));
      }
    }
  }
  if (s.goal.kind == GoalSpec::Kind::Cartesian) {
    out.constraints[g] = e.goal.margin;
    if (e.gradients && redundancy_index_ >= 0) out.jacobian(g, redundancy_index_) = e.goal.dmargin_dphi;
    ++g;
  }
  if (form_ == ObjectiveForm::Epigraph) {
    const double bound = e.x[bound_index_];
    for (Eigen::Index k : window_samples_) {
      const Eigen::Vector2d d = r.tip_deflection.col(k);
      put(epigraph_scale_ * (d.squaredNorm() - bound * bound),
          e.gradients ? Eigen::RowVectorXd(2.0 * epigraph_scale_ * d.transpose() * ds.dtip[static_cast<std::size_t>(k)])
                      : Eigen::RowVectorXd());
      if (e.gradients) out.jacobian(g - 1, bound_index_) = -2.0 * epigraph_scale_ * bound;
    }
  }
}

void FlexibleArmProblem::evaluateObjective(Evaluation& e, NlpEvaluation& out) const {
  if (form_ == ObjectiveForm::Epigraph) {
    out.objective = e.x[bound_index_];
    if (e.gradients) out.gradient[bound_index_] = 1.0;
    return;
  }
  const ArmResponse& r = e.response;
  out.objective = objectiveValue(r, e.motion_end);
  if (!e.gradients) return;
  const std::string& type = spec().objective.type;
  const ArmSensitivities& ds = e.sensitivities;
  Eigen::RowVectorXd by_column = Eigen::RowVectorXd::Zero(e.P.cols());
  if (type == "duration") {
    if (duration_index_ < 0) return;  // fixed durations: the objective is a constant
    for (int k = 0; k <= spec().trajectory.via_points; ++k) out.gradient[duration_index_ + k] = 1.0;
    return;
  }
  if (type == "energy") {
    for (std::size_t k = 1; k < r.times.size() && r.times[k] <= e.motion_end + 1e-12; ++k) {
      const auto kk = static_cast<Eigen::Index>(k);
      by_column += (r.tau.col(kk).transpose() * ds.dtau[k] + r.tau.col(kk - 1).transpose() * ds.dtau[k - 1]) *
                   (r.times[k] - r.times[k - 1]);
    }
  } else {
    const auto [t0, t1] = objectiveWindow(e.motion_end);
    std::vector<std::size_t> window;
    forWindow(r.times, t0, t1, [&](std::size_t k) { window.push_back(k); });
    const auto slope = [&](std::size_t k) {  // ∂|δ_k|² / ∂σ
      return Eigen::RowVectorXd(2.0 * r.tip_deflection.col(static_cast<Eigen::Index>(k)).transpose() * ds.dtip[k]);
    };
    if (type == "rms_tip_deflection") {
      if (!window.empty() && out.objective > 0.0) {
        for (std::size_t k : window) by_column += slope(k);
        by_column /= 2.0 * static_cast<double>(window.size()) * out.objective;
      }
    } else if (!window.empty()) {  // peak_tip_deflection, residual_vibration: at the argmax
      std::size_t peak = window.front();
      for (std::size_t k : window) {
        if (r.tip_deflection_norm[static_cast<Eigen::Index>(k)] > r.tip_deflection_norm[static_cast<Eigen::Index>(peak)]) peak = k;
      }
      const double d = r.tip_deflection_norm[static_cast<Eigen::Index>(peak)];
      if (d > 0.0) by_column = slope(peak) / (2.0 * d);
    }
  }
  scatter(by_column, out.gradient.transpose());
}

void FlexibleArmProblem::evaluate(const Eigen::VectorXd& x, bool want_gradients,
                                  NlpEvaluation& out) const {
  out.ok = true;
  out.error.clear();
  out.has_gradients = false;
  out.constraints.resize(numConstraints());
  try {
    checkSize(x);
    Evaluation e(x, want_gradients && exact_gradients_);
    e.goal = goalPosture(x);
    e.params = trajectoryParameters(x, e.goal);
    e.motion_end = e.params.durations.sum();
    const std::vector<double> times = form_ == ObjectiveForm::Epigraph
                                          ? epigraph_times_
                                          : uniformTimes(simulatedEnd(e.motion_end), spec().simulation.output_dt);
    if (e.gradients) {
      e.P = trajectoryJacobian(e.goal);
      e.response = simulateWithSensitivities(e.params, e.P, times, e.sensitivities);
      out.gradient.setZero(numVariables());
      out.jacobian.setZero(numConstraints(), numVariables());
    } else {
      e.response = simulate(x, times);
    }
    if (!e.response.ok()) {
      out.ok = false;
      out.error = "simulation failed: " + e.response.integration.message;
      return;
    }
    evaluateConstraints(e, out);
    evaluateObjective(e, out);
    const bool finite_gradients = !e.gradients || (out.gradient.allFinite() && out.jacobian.allFinite());
    if (!std::isfinite(out.objective) || !out.constraints.allFinite() || !finite_gradients) {
      out.ok = false;
      out.error = "objective, constraints or their gradients not finite";
      return;
    }
    out.has_gradients = e.gradients;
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
  if (bound_index_ >= 0) rec.metrics[kPeakBoundName] = x[bound_index_];
  rec.metrics["motion_duration"] = motion_end;
  rec.metrics["simulated_duration"] = r.times.empty() ? 0.0 : r.times.back();
  const int frames = 9;
  for (int f = 0; f < frames && K > 0; ++f) {
    const double t = motion_end * f / (frames - 1);
    const auto it = std::lower_bound(r.times.begin(), r.times.end(), t - 1e-12);
    if (it == r.times.end()) break;
    const Eigen::Index k = it - r.times.begin();
    rec.frames.push_back({r.times[static_cast<std::size_t>(k)], {planarPolyline(armShape(model_, r.q.col(k), r.phi.col(k)))}});
  }
  rec.targets.push_back(planarPoint(rigidEndpointPosition(model_, s.start_q)));
  rec.targets.push_back(planarPoint(rigidEndpointPosition(model_, params.q_goal)));
  return rec;
}

}  // namespace flexplan
