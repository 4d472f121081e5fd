#include "planning/robots/serial_chain/serial_chain_problem.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "planning/kinds/environment.hpp"
#include "planning/robots/serial_chain/serial_chain_kind.hpp"
#include "planning/robots/serial_chain/serial_chain_simulation.hpp"
#include "planning/terms/energy.hpp"
#include "planning/trajectory/pose.hpp"
#include "planning/trajectory/sampling.hpp"

namespace flexplan {
namespace {


bool isPrismatic(const SerialChainModel& model, int j) {
  return model.link(j).type == SerialJointParams::Type::Prismatic;
}

std::vector<double> torqueBounds(const JointLimits& limits, int n) {
  if (limits.tau.empty()) return std::vector<double>(static_cast<std::size_t>(n), kInfinity);
  return limits.tau;
}

/// The joint goal: goal.q, or the inverse kinematics of goal.pose from start.q.
Eigen::VectorXd jointGoal(const ProblemSpec& spec, const SerialChainModel& model) {
  if (spec.goal.kind == GoalSpec::Kind::Joint) return spec.goal.q;
  if (spec.goal.kind != GoalSpec::Kind::Pose) {
    throw std::invalid_argument("goal: a serial-chain problem needs a joint goal ({q: [...]}) or a tool pose ({pose: [...]})");
  }
  const SerialChainIkResult ik = serialChainInverseKinematics(model, spec.goal.pose, spec.start_q);
  if (!ik.converged) {
    throw std::invalid_argument("goal.pose: the inverse kinematics from start.q did not converge (position error " +
                                std::to_string(ik.position_error) + " m, orientation error " +
                                std::to_string(ik.orientation_error) + " rad): out of reach or singular");
  }
  return ik.q;
}

}  // namespace

SerialChainProblem::SerialChainProblem(const ProblemSpec& spec, const Formulation& /*no peak objectives*/)
    : PlanningProblem(spec),
      model_(serialChainParams(spec)),
      q_goal_(jointGoal(spec, model_)),
      task_space_(spec.trajectory.form == "task_space"),
      limits_(model_.joints(), spec.limits.q, spec.limits.qd, spec.limits.qdd),
      torque_peaks_("tau_peak", torqueBounds(spec.limits, model_.joints())),
      clearance_(clearanceObstacles(spec.environment), spec.environment.robot_radius.value_or(0.0),
                 spec.environment.clearance) {
  const SimulationSpec& sim = spec.simulation;
  integrator_.rtol = sim.rtol;
  integrator_.atol = sim.atol;
  integrator_.max_steps = sim.max_steps;
  integrator_.validate();
  if (task_space_) choosePoseCoordinates();
  buildVariables();
  buildConstraints();
}

// The tool's pose coordinates at the start and the goal, the goal's angles unwrapped to lie
// within π of the start's so that the interpolation turns the short way.
void SerialChainProblem::choosePoseCoordinates() {
  if (model_.joints() != 6) {
    throw std::invalid_argument("trajectory.form: task_space needs a 6-joint chain (one joint per pose coordinate), got " +
                                std::to_string(model_.joints()));
  }
  SerialChainData data(model_);
  const auto coordinates = [&](const Eigen::VectorXd& q) {
    forwardKinematics(model_, data, q);
    PoseCoordinates c;
    c << data.tool_position, zyxFromRotation(data.tool_rotation);
    return c;
  };
  start_pose_ = coordinates(spec().start_q);
  goal_pose_ = coordinates(q_goal_);
  for (int i = 3; i < 6; ++i) {
    goal_pose_[i] = start_pose_[i] + std::remainder(goal_pose_[i] - start_pose_[i], 2 * std::numbers::pi);
  }
}

void SerialChainProblem::buildVariables() {
  if (task_space_) {
    buildPoseVariables();
  } else {
    buildJointVariables();
  }
  addDurationVariables();
}

// Via poses start on the straight line between the start and goal poses (quintic timing), with
// the line's rates; positions may move 0.5 m and angles π/2 beyond the box the two poses span.
void SerialChainProblem::buildPoseVariables() {
  static const char* const kNames[] = {"x", "y", "z", "alpha", "beta", "gamma"};
  const auto& T = spec().trajectory.segment_durations;
  double total = 0.0;
  for (double d : T) total += d;
  double t = 0.0;
  for (int k = 0; k < spec().trajectory.via_points; ++k) {
    t += T[static_cast<std::size_t>(k)];
    const double tau = t / total;
    const std::string via = "via" + std::to_string(k + 1) + ".";
    for (int i = 0; i < 6; ++i) {
      const double margin = i < 3 ? 0.5 : std::numbers::pi / 2;
      const double a = start_pose_[i], b = goal_pose_[i];
      variables_.push_back({via + kNames[i], i < 3 ? "m" : "rad", "tool pose coordinate at the via point",
                            std::min(a, b) - margin, std::max(a, b) + margin, a + restToRestShape(tau) * (b - a)});
    }
    for (int i = 0; i < 6; ++i) {
      const double rate = restToRestShapeRate(tau) * (goal_pose_[i] - start_pose_[i]) / total;
      const double bound = 3.0 * std::abs(goal_pose_[i] - start_pose_[i]) / total + (i < 3 ? 0.5 : 1.0);
      variables_.push_back({via + kNames[i] + "d", i < 3 ? "m/s" : "rad/s", "tool pose rate at the via point", -bound,
                            bound, rate});
    }
  }
}

void SerialChainProblem::buildJointVariables() {
  const ProblemSpec& s = spec();
  const int n = model_.joints();
  const int m = s.trajectory.via_points;
  const auto& T = s.trajectory.segment_durations;
  double total = 0.0;
  for (double d : T) total += d;
  double t = 0.0;
  for (int k = 0; k < m; ++k) {
    t += T[static_cast<std::size_t>(k)];
    const double tau = t / total;
    for (int j = 0; j < n; ++j) {
      const double dq = q_goal_[j] - s.start_q[j];
      const auto [lo, hi] = limitOr(s.limits.q, j, {-kInfinity, kInfinity});
      variables_.push_back({"via" + std::to_string(k + 1) + "." + jointName("q", j), isPrismatic(model_, j) ? "m" : "rad",
                            "via point position", lo, hi, s.start_q[j] + restToRestShape(tau) * dq});
    }
    for (int j = 0; j < n; ++j) {
      const double dq = q_goal_[j] - s.start_q[j];
      const auto [lo, hi] = limitOr(s.limits.qd, j, {-kInfinity, kInfinity});
      variables_.push_back({"via" + std::to_string(k + 1) + "." + jointName("qd", j), isPrismatic(model_, j) ? "m/s" : "rad/s",
                            "via point velocity", lo, hi, restToRestShapeRate(tau) * dq / total});
    }
  }
}

void SerialChainProblem::addDurationVariables() {
  const ProblemSpec& s = spec();
  const auto& T = s.trajectory.segment_durations;
  if (!s.trajectory.free_durations) return;
  duration_index_ = static_cast<int>(variables_.size());
  for (std::size_t k = 0; k < T.size(); ++k) {
    variables_.push_back({"T" + std::to_string(k + 1), "s", "segment duration", s.trajectory.duration_bounds.first,
                          s.trajectory.duration_bounds.second, T[k]});
  }
}

void SerialChainProblem::buildConstraints() {
  std::vector<double> lower, upper;
  appendRows(limits_.rows(), constraint_names_, lower, upper);
  if (!spec().limits.tau.empty()) appendRows(torque_peaks_.rows(), constraint_names_, lower, upper);
  appendRows(clearance_.rows(), constraint_names_, lower, upper);
  g_lower_ = Eigen::Map<const Eigen::VectorXd>(lower.data(), static_cast<Eigen::Index>(lower.size()));
  g_upper_ = Eigen::Map<const Eigen::VectorXd>(upper.data(), static_cast<Eigen::Index>(upper.size()));
}

TrajectoryParameters SerialChainProblem::trajectoryParameters(const Eigen::VectorXd& x) const {
  const ProblemSpec& s = spec();
  if (x.size() != numVariables()) {
    throw std::invalid_argument("serial chain problem: x has " + std::to_string(x.size()) + " entries, expected " +
                                std::to_string(numVariables()));
  }
  const int n = model_.joints();
  const int m = s.trajectory.via_points;
  TrajectoryParameters p;
  p.q0 = task_space_ ? Eigen::VectorXd(start_pose_) : s.start_q;
  p.q_goal = task_space_ ? Eigen::VectorXd(goal_pose_) : q_goal_;
  p.via_q.resize(n, m);
  p.via_qd.resize(n, m);
  for (int k = 0; k < m; ++k) {
    p.via_q.col(k) = x.segment(2 * n * k, n);
    p.via_qd.col(k) = x.segment(2 * n * k + n, n);
  }
  p.durations = Eigen::Map<const Eigen::VectorXd>(s.trajectory.segment_durations.data(), m + 1);
  if (duration_index_ >= 0) p.durations = x.segment(duration_index_, m + 1);
  return p;
}

SerialChainMotion SerialChainProblem::sample(const Eigen::VectorXd& x) const {
  return task_space_ ? sampleTaskSpace(TaskSpaceTrajectory(trajectoryParameters(x)))
                     : sampleJointSpace(QuarticQuinticTrajectory(trajectoryParameters(x)));
}

SerialChainMotion SerialChainProblem::emptyMotion(double duration) const {
  const int n = model_.joints();
  SerialChainMotion m;
  m.times = uniformTimes(duration, spec().simulation.output_dt);
  const auto K = static_cast<Eigen::Index>(m.times.size());
  m.q.resize(n, K);
  m.qd.resize(n, K);
  m.qdd.resize(n, K);
  m.tau.resize(n, K);
  m.tool.resize(3, K);
  return m;
}

void SerialChainProblem::taskSpaceJoints(const TaskSpaceTrajectory& trajectory, double t, SerialChainData& data,
                                         Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                         Eigen::Ref<Eigen::VectorXd> qdd) const {
  TaskSpaceState state;
  trajectory.evaluate(t, state);
  const SerialChainIkResult ik = serialChainInverseKinematics(model_, state.s, q, 50);
  if (!ik.converged) {
    throw std::runtime_error("task-space motion: inverse kinematics failed at t = " + std::to_string(t) +
                             " s (position error " + std::to_string(ik.position_error) + " m)");
  }
  q = ik.q;
  Eigen::Matrix<double, 6, 6> J;
  toolJacobian(model_, data, q, J);
  const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu(J);
  Eigen::Matrix<double, 6, 1> twist, acceleration;
  twist << state.velocity, state.angular_velocity;
  qd = lu.solve(twist);
  acceleration << state.acceleration, state.angular_acceleration;
  qdd = lu.solve(acceleration - toolAccelerationBias(model_, data, q, qd));
}

SerialChainMotion SerialChainProblem::sampleJointSpace(const QuarticQuinticTrajectory& trajectory) const {
  SerialChainMotion m = emptyMotion(trajectory.duration());
  SerialChainData data(model_);
  for (Eigen::Index k = 0; k < m.q.cols(); ++k) {
    trajectory.evaluate(m.times[static_cast<std::size_t>(k)], m.q.col(k), m.qd.col(k), m.qdd.col(k));
    inverseDynamics(model_, data, m.q.col(k), m.qd.col(k), m.qdd.col(k), m.tau.col(k));
    forwardKinematics(model_, data, m.q.col(k));
    m.tool.col(k) = data.tool_position;
  }
  m.extrema = trajectory.jointExtrema();
  return m;
}

// Joints follow the tool pose: q by inverse kinematics warm-started at the previous sample,
// q̇ = J⁻¹ (v, ω), q̈ = J⁻¹ ((a, ω̇) − J̇ q̇). Limits are then checked on the samples.
SerialChainMotion SerialChainProblem::sampleTaskSpace(const TaskSpaceTrajectory& trajectory) const {
  SerialChainMotion m = emptyMotion(trajectory.duration());
  SerialChainData data(model_);
  Eigen::VectorXd q = spec().start_q;
  for (Eigen::Index k = 0; k < m.q.cols(); ++k) {
    taskSpaceJoints(trajectory, m.times[static_cast<std::size_t>(k)], data, q, m.qd.col(k), m.qdd.col(k));
    m.q.col(k) = q;
    inverseDynamics(model_, data, m.q.col(k), m.qd.col(k), m.qdd.col(k), m.tau.col(k));
    forwardKinematics(model_, data, m.q.col(k));
    m.tool.col(k) = data.tool_position;
  }
  m.extrema = sampledExtrema(m);
  return m;
}

std::vector<JointExtrema> SerialChainProblem::sampledExtrema(const SerialChainMotion& m) const {
  std::vector<JointExtrema> extrema(static_cast<std::size_t>(model_.joints()));
  const auto fill = [&](const Eigen::MatrixXd& values, int j, TrajectoryQuantityExtrema& out) {
    Eigen::Index hi = 0, lo = 0;
    out.max.value = values.row(j).maxCoeff(&hi);
    out.min.value = values.row(j).minCoeff(&lo);
    out.max.time = m.times[static_cast<std::size_t>(hi)];
    out.min.time = m.times[static_cast<std::size_t>(lo)];
  };
  for (int j = 0; j < model_.joints(); ++j) {
    JointExtrema& e = extrema[static_cast<std::size_t>(j)];
    fill(m.q, j, e.position);
    fill(m.qd, j, e.velocity);
    fill(m.qdd, j, e.acceleration);
  }
  return extrema;
}

double SerialChainProblem::objectiveValue(const SerialChainMotion& m) const {
  const std::string& type = spec().objective.type;
  if (type == "duration") return m.times.back();
  if (type == "peak_torque") return m.tau.cwiseAbs().maxCoeff();
  double energy = 0.0;
  EnergyTerm().evaluate(SampledSignal(m.times, viewOf(m.tau)), m.times.back(), objectiveOutput(energy, nullptr));
  return energy;
}

void SerialChainProblem::evaluate(const Eigen::VectorXd& x, bool /*want_gradients: none of its own*/,
                                  NlpEvaluation& out) const {
  out.has_gradients = false;
  out.constraints.resize(numConstraints());
  try {
    const SerialChainMotion m = sample(x);
    out.objective = spec().objective.scale * objectiveValue(m);
    const std::vector<Eigen::Index> grid = constraintGrid(static_cast<Eigen::Index>(m.times.size()),
                                                          spec().simulation.constraint_dt, spec().simulation.output_dt);
    int row = 0;
    limits_.evaluate(m.extrema, TermOutput(out.constraints.segment(row, limits_.size())));
    row += limits_.size();
    if (!spec().limits.tau.empty()) {
      torque_peaks_.evaluate(SampledSignal(m.times, viewOf(m.tau)), grid,
                             TermOutput(out.constraints.segment(row, torque_peaks_.size())));
      row += torque_peaks_.size();
    }
    clearance_.evaluate(SampledSignal(m.times, viewOf(m.tool)), grid,
                        TermOutput(out.constraints.segment(row, clearance_.size())));
    out.ok = out.constraints.allFinite() && std::isfinite(out.objective);
    if (!out.ok) out.error = "serial chain: the motion gives a value that is not finite";
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
}

RunRecord SerialChainProblem::record(const Eigen::VectorXd& x) const {
  const ProblemSpec& s = spec();
  const int n = model_.joints();
  const SerialChainMotion m = sample(x);
  const auto K = static_cast<Eigen::Index>(m.times.size());
  RunRecord rec;
  rec.planar = false;
  rec.columns = serialChainRecordColumns(n);
  rec.table.resize(K, static_cast<Eigen::Index>(rec.columns.size()));
  for (Eigen::Index k = 0; k < K; ++k) {
    rec.table(k, 0) = m.times[static_cast<std::size_t>(k)];
    rec.table.block(k, 1, 1, n) = m.q.col(k).transpose();
    rec.table.block(k, 1 + n, 1, n) = m.qd.col(k).transpose();
    rec.table.block(k, 1 + 2 * n, 1, n) = m.qdd.col(k).transpose();
    rec.table.block(k, 1 + 3 * n, 1, n) = m.tau.col(k).transpose();
    rec.table.block(k, 1 + 4 * n, 1, 3) = m.tool.col(k).transpose();
  }
  addJointColumnLimits(s.limits, n, rec);
  for (int j = 0; j < n; ++j) rec.metrics["peak_abs_" + jointName("tau", j)] = m.tau.row(j).cwiseAbs().maxCoeff();
  rec.metrics["objective"] = objectiveValue(m);
  rec.metrics["motion_duration"] = m.times.back();
  std::vector<Eigen::Index> every(static_cast<std::size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k) every[static_cast<std::size_t>(k)] = k;
  Eigen::VectorXd clearance(clearance_.size());
  clearance_.evaluate(SampledSignal(m.times, viewOf(m.tool)), every, TermOutput(clearance));
  for (int i = 0; i < clearance_.size(); ++i) rec.metrics[clearance_.rows().names[static_cast<std::size_t>(i)]] = clearance[i];

  // Inverse → forward dynamics: the computed torques, replayed by CVODES, give the motion back.
  const TrajectoryParameters params = trajectoryParameters(x);
  std::optional<QuarticQuinticTrajectory> joint_trajectory;
  std::optional<TaskSpaceTrajectory> pose_trajectory;
  if (task_space_) {
    pose_trajectory.emplace(params);
  } else {
    joint_trajectory.emplace(params);
  }
  SerialChainData replay_data(model_);
  Eigen::VectorXd q = s.start_q, qd(n), qdd(n);
  const SerialTorqueFn computed = [&](double t, const Eigen::Ref<const Eigen::VectorXd>&,
                                      const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> tau) {
    if (pose_trajectory) {
      taskSpaceJoints(*pose_trajectory, t, replay_data, q, qd, qdd);  // q: the last solution as the guess
    } else {
      joint_trajectory->evaluate(t, q, qd, qdd);
    }
    inverseDynamics(model_, replay_data, q, qd, qdd, tau);
  };
  const IntegrationResult replay = simulateSerialChain(model_, computed, s.start_q, Eigen::VectorXd::Zero(n), m.times, integrator_);
  rec.stats = replay.stats;
  if (replay.ok()) {
    rec.metrics["replay_error"] = (replay.states.topRows(n) - m.q).cwiseAbs().maxCoeff();
  } else {
    rec.message = "forward-dynamics replay: " + replay.message;
  }

  SerialChainData data(model_);
  for (double t : frameTimes(9, m.times[static_cast<std::size_t>(K - 1)], m.times[static_cast<std::size_t>(K - 1)])) {
    const auto it = std::lower_bound(m.times.begin(), m.times.end(), t - 1e-12);
    const Eigen::Index k = std::min<Eigen::Index>(it - m.times.begin(), K - 1);
    forwardKinematics(model_, data, m.q.col(k));
    Eigen::Matrix3Xd arm(3, n + 2);
    arm.col(0).setZero();
    for (int i = 0; i < n; ++i) arm.col(i + 1) = data.links[static_cast<std::size_t>(i)].origin;
    arm.col(n + 1) = data.tool_position;
    rec.frames.push_back({m.times[static_cast<std::size_t>(k)], {arm}});
  }
  rec.frames.back().polylines.push_back(m.tool);  // the tool path
  rec.obstacles = s.environment.obstacles;
  rec.targets.push_back(m.tool.col(0));
  rec.targets.push_back(m.tool.col(K - 1));
  return rec;
}

}  // namespace flexplan
