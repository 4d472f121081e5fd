#include "planning/robots/serial_chain/serial_chain_problem.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <optional>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "dynamics/serial_chain/serial_chain_derivatives.hpp"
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
                 spec.environment.clearance),
      duration_(DurationTerm::fixed(spec.trajectory.segment_durations)) {
  static std::atomic<std::uint64_t> problems{0};
  id_ = ++problems;
  const SimulationSpec& sim = spec.simulation;
  integrator_.rtol = sim.rtol;
  integrator_.atol = sim.atol;
  integrator_.max_steps = sim.max_steps;
  integrator_.validate();
  if (task_space_) choosePoseCoordinates();
  buildVariables();
  buildConstraints();
  buildSampleGrid();
  exact_gradients_ = sim.gradient == "sensitivity" && !task_space_;
  if (exact_gradients_) dp_dx_ = parameterJacobian();
}

// The sample count is fixed at construction (see the header): with free durations the grid of
// the start's durations, normalized; the constraint grid and the all-samples list follow from it.
void SerialChainProblem::buildSampleGrid() {
  const auto& T = spec().trajectory.segment_durations;
  const double start = Eigen::Map<const Eigen::VectorXd>(T.data(), static_cast<Eigen::Index>(T.size())).sum();
  std::vector<double> times = uniformTimes(start, spec().simulation.output_dt);
  if (duration_index_ >= 0) {
    normalized_times_ = times;
    for (double& s : normalized_times_) s /= start;
    normalized_times_.back() = 1.0;  // t_K−1 = T exactly
    std::vector<int> indices;
    for (std::size_t k = 0; k < T.size(); ++k) indices.push_back(duration_index_ + static_cast<int>(k));
    duration_ = DurationTerm(indices);
  } else {
    fixed_times_ = times;
  }
  const auto K = static_cast<Eigen::Index>(times.size());
  grid_ = constraintGrid(K, spec().simulation.constraint_dt, spec().simulation.output_dt);
  every_.resize(static_cast<std::size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k) every_[static_cast<std::size_t>(k)] = k;
}

// ∂p/∂x of the trajectory parameters (trajectory.hpp's layout): via points and free durations
// map one to one, the goal is fixed (no column).
Eigen::MatrixXd SerialChainProblem::parameterJacobian() const {
  const int n = model_.joints();
  const int m = spec().trajectory.via_points;
  const TrajectoryParameterLayout layout{n, m};
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(layout.size(), numVariables());
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < n; ++j) {
      P(layout.viaPosition(k, j), 2 * n * k + j) = 1.0;
      P(layout.viaVelocity(k, j), 2 * n * k + n + j) = 1.0;
    }
  }
  for (int i = 0; duration_index_ >= 0 && i <= m; ++i) P(layout.duration(i), duration_index_ + i) = 1.0;
  return P;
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

// One thread's scratch, sized once per problem: the evaluations of a solver run reuse it, so the
// gradient path allocates nothing per sample (thread-local: the GA evaluates in parallel).
struct SerialChainProblem::Workspace {
  std::uint64_t owner = 0;  ///< the problem's id_ it is sized for
  std::unique_ptr<SerialChainDerivativeData> dynamics;
  SerialChainMotion motion;                 ///< evaluate()'s motion
  Eigen::MatrixXd dq, dqd, dqdd;            ///< n x numVariables(), one sample
  Eigen::MatrixXd dtau_dq, dtau_dqd, mass;  ///< n x n
  Eigen::MatrixXd jacobian;                 ///< 6 x n, the tool's
  Eigen::VectorXd jerk;                     ///< n
};

SerialChainProblem::Workspace& SerialChainProblem::threadWorkspace(const SerialChainProblem& owner) {
  thread_local Workspace w;
  if (w.owner == owner.id_) return w;
  const int n = owner.model_.joints();
  const int nx = owner.numVariables();
  w.dynamics = std::make_unique<SerialChainDerivativeData>(owner.model_);
  w.motion = SerialChainMotion{};
  for (Eigen::MatrixXd* d : {&w.dq, &w.dqd, &w.dqdd}) d->setZero(n, nx);
  for (Eigen::MatrixXd* d : {&w.dtau_dq, &w.dtau_dqd, &w.mass}) d->setZero(n, n);
  w.jacobian.setZero(6, n);
  w.jerk.setZero(n);
  w.owner = owner.id_;
  return w;
}

void SerialChainProblem::sampleTimes(double duration, std::vector<double>& times) const {
  if (duration_index_ < 0) {
    times = fixed_times_;  // the same size every time: no allocation after the first
    return;
  }
  times.resize(normalized_times_.size());
  for (std::size_t k = 0; k < times.size(); ++k) times[k] = normalized_times_[k] * duration;
}

SerialChainMotion SerialChainProblem::sample(const Eigen::VectorXd& x) const {
  SerialChainMotion m;
  fillMotion(x, false, threadWorkspace(*this), m);
  return m;
}

void SerialChainProblem::fillMotion(const Eigen::VectorXd& x, bool jacobians, Workspace& w,
                                    SerialChainMotion& m) const {
  if (task_space_) {
    const TaskSpaceTrajectory trajectory(trajectoryParameters(x));
    shapeMotion(trajectory.duration(), false, m);
    sampleTaskSpace(trajectory, w.dynamics->chain, m);
    return;
  }
  const QuarticQuinticTrajectory trajectory(trajectoryParameters(x));
  shapeMotion(trajectory.duration(), jacobians, m);
  if (jacobians) {
    sampleWithJacobians(trajectory, w, m);
  } else {
    sampleJointSpace(trajectory, w.dynamics->chain, m);
  }
  trajectory.jointExtrema(m.extrema);
}

void SerialChainProblem::shapeMotion(double duration, bool jacobians, SerialChainMotion& m) const {
  const int n = model_.joints();
  sampleTimes(duration, m.times);
  const auto K = static_cast<Eigen::Index>(m.times.size());
  for (Eigen::MatrixXd* v : {&m.q, &m.qd, &m.qdd, &m.tau}) v->resize(n, K);
  m.tool.resize(3, K);
  if (!jacobians) return;
  m.dtau.resize(K * n, numVariables());
  m.dtool.resize(3 * K, numVariables());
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

void SerialChainProblem::sampleJointSpace(const QuarticQuinticTrajectory& trajectory, SerialChainData& data,
                                          SerialChainMotion& m) const {
  for (Eigen::Index k = 0; k < m.q.cols(); ++k) {
    trajectory.evaluate(m.times[static_cast<std::size_t>(k)], m.q.col(k), m.qd.col(k), m.qdd.col(k));
    inverseDynamics(model_, data, m.q.col(k), m.qd.col(k), m.qdd.col(k), m.tau.col(k));
    forwardKinematics(model_, data, m.q.col(k));
    m.tool.col(k) = data.tool_position;
  }
}

// Per sample: the trajectory's derivatives along ∂p/∂x (plus the sample's own motion with free
// durations), then ∂τ/∂x = ∂τ/∂q ∂q/∂x + ∂τ/∂q̇ ∂q̇/∂x + M ∂q̈/∂x and ∂tool/∂x = J_v ∂q/∂x.
void SerialChainProblem::sampleWithJacobians(const QuarticQuinticTrajectory& trajectory, Workspace& w,
                                             SerialChainMotion& m) const {
  const int n = model_.joints();
  for (Eigen::Index k = 0; k < m.q.cols(); ++k) {
    const double t = m.times[static_cast<std::size_t>(k)];
    auto q = m.q.col(k), qd = m.qd.col(k), qdd = m.qdd.col(k);
    trajectory.evaluateAlong(t, dp_dx_, q, qd, qdd, w.dq, w.dqd, w.dqdd);
    if (duration_index_ >= 0) addTimeShift(trajectory, t, normalized_times_[static_cast<std::size_t>(k)], qd, qdd, w);
    inverseDynamicsDerivatives(model_, *w.dynamics, q, qd, qdd, m.tau.col(k), w.dtau_dq, w.dtau_dqd, w.mass);
    // Coefficient-wise products: the operands are a few columns wide, where the blocked
    // matrix product costs more in setup than in arithmetic.
    auto dtau = m.dtau.middleRows(k * n, n);
    dtau.noalias() = w.dtau_dq.lazyProduct(w.dq);
    dtau.noalias() += w.dtau_dqd.lazyProduct(w.dqd);
    dtau.noalias() += w.mass.lazyProduct(w.dqdd);
    toolJacobian(model_, w.dynamics->chain, q, w.jacobian);
    m.tool.col(k) = w.dynamics->chain.tool_position;
    m.dtool.middleRows(3 * k, 3).noalias() = w.jacobian.topRows(3).lazyProduct(w.dq);
  }
}

// With free durations the sample itself moves, t_k = s_k T with T = Σ T_i, so every duration's
// column gains the time derivative times s_k: q̇, q̈ and the jerk for q, q̇ and q̈.
void SerialChainProblem::addTimeShift(const QuarticQuinticTrajectory& trajectory, double t, double slope,
                                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                                      const Eigen::Ref<const Eigen::VectorXd>& qdd, Workspace& w) const {
  if (slope == 0.0) return;
  jerkAt(trajectory, t, w.jerk);
  for (int i = 0; i < trajectory.segments(); ++i) {
    const int c = duration_index_ + i;
    w.dq.col(c) += slope * qd;
    w.dqd.col(c) += slope * qdd;
    w.dqdd.col(c) += slope * w.jerk;
  }
}

// The trajectory's third time derivative at t from its segment's coefficients (in local time τ:
// 6 a3 + 24 a4 τ + 60 a5 τ²); 0 at rest outside (0, duration()], as evaluate() holds there.
void SerialChainProblem::jerkAt(const QuarticQuinticTrajectory& trajectory, double t,
                                Eigen::Ref<Eigen::VectorXd> jerk) {
  if (t <= 0.0 || t > trajectory.duration()) {
    jerk.setZero();
    return;
  }
  const int k = trajectory.segmentAt(t);
  const double tau = t - trajectory.segmentStart(k);
  for (int j = 0; j < trajectory.joints(); ++j) {
    const QuarticQuinticTrajectory::Coefficients a = trajectory.coefficients(k, j);
    jerk[j] = 6 * a[3] + 24 * a[4] * tau + 60 * a[5] * tau * tau;
  }
}

// Joints follow the tool pose: q by inverse kinematics warm-started at the previous sample,
// q̇ = J⁻¹ (v, ω), q̈ = J⁻¹ ((a, ω̇) − J̇ q̇). Limits are then checked on the samples.
void SerialChainProblem::sampleTaskSpace(const TaskSpaceTrajectory& trajectory, SerialChainData& data,
                                         SerialChainMotion& m) const {
  Eigen::VectorXd q = spec().start_q;
  for (Eigen::Index k = 0; k < m.q.cols(); ++k) {
    taskSpaceJoints(trajectory, m.times[static_cast<std::size_t>(k)], data, q, m.qd.col(k), m.qdd.col(k));
    m.q.col(k) = q;
    inverseDynamics(model_, data, m.q.col(k), m.qd.col(k), m.qdd.col(k), m.tau.col(k));
    forwardKinematics(model_, data, m.q.col(k));
    m.tool.col(k) = data.tool_position;
  }
  m.extrema = sampledExtrema(m);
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

double SerialChainProblem::objectiveValue(const SerialChainMotion& m, const Eigen::VectorXd& x,
                                          Eigen::VectorXd* gradient) const {
  const std::string& type = spec().objective.type;
  double value = 0.0;
  if (type == "duration") {
    duration_.evaluate(x, objectiveOutput(value, gradient));
  } else if (type == "peak_torque") {
    Eigen::Index c = 0, k = 0;
    value = m.tau.cwiseAbs().maxCoeff(&c, &k);
    if (gradient) *gradient = (m.tau(c, k) < 0.0 ? -1.0 : 1.0) * m.dtau.row(k * model_.joints() + c).transpose();
  } else {
    EnergyTerm().evaluate(torqueSignal(m, gradient != nullptr), m.times.back(), objectiveOutput(value, gradient));
    // The term holds the sample times fixed; here every interval is (s_k − s_{k−1}) T, so the
    // integral scales with T: ∂E/∂T_i gains E / T.
    if (gradient && duration_index_ >= 0)
      gradient->segment(duration_index_, spec().trajectory.via_points + 1).array() += value / m.times.back();
  }
  return value;
}

SampledSignal SerialChainProblem::torqueSignal(const SerialChainMotion& m, bool jacobians) const {
  if (!jacobians) return SampledSignal(m.times, viewOf(m.tau));
  return SampledSignal(m.times, viewOf(m.tau), SampleJacobians(viewOf(m.dtau), model_.joints()));
}

SampledSignal SerialChainProblem::toolSignal(const SerialChainMotion& m, bool jacobians) const {
  if (!jacobians) return SampledSignal(m.times, viewOf(m.tool));
  return SampledSignal(m.times, viewOf(m.tool), SampleJacobians(viewOf(m.dtool), 3));
}

void SerialChainProblem::evaluateConstraints(const SerialChainMotion& m, bool gradients, NlpEvaluation& out) const {
  int row = 0;
  // The next `rows` rows (and their Jacobian block with gradients); advances row.
  const auto next = [&](int rows) {
    const int first = row;
    row += rows;
    if (!gradients) return TermOutput(out.constraints.segment(first, rows));
    return TermOutput(out.constraints.segment(first, rows), out.jacobian.middleRows(first, rows));
  };
  if (gradients) {
    limits_.evaluate(m.extrema, dp_dx_, next(limits_.size()));
  } else {
    limits_.evaluate(m.extrema, next(limits_.size()));
  }
  if (!spec().limits.tau.empty()) torque_peaks_.evaluate(torqueSignal(m, gradients), grid_, next(torque_peaks_.size()));
  clearance_.evaluate(toolSignal(m, gradients), grid_, next(clearance_.size()));
}

void SerialChainProblem::evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const {
  out.ok = true;
  out.error.clear();
  out.has_gradients = false;
  out.constraints.resize(numConstraints());
  try {
    const bool gradients = want_gradients && exact_gradients_;
    Workspace& w = threadWorkspace(*this);
    fillMotion(x, gradients, w, w.motion);
    if (gradients) {
      out.gradient.setZero(numVariables());
      out.jacobian.setZero(numConstraints(), numVariables());
    }
    const double scale = spec().objective.scale;
    out.objective = scale * objectiveValue(w.motion, x, gradients ? &out.gradient : nullptr);
    if (gradients) out.gradient *= scale;
    evaluateConstraints(w.motion, gradients, out);
    const bool finite = std::isfinite(out.objective) && out.constraints.allFinite() &&
                        (!gradients || (out.gradient.allFinite() && out.jacobian.allFinite()));
    if (!finite) {
      out.ok = false;
      out.error = "serial chain: the motion gives a value or a gradient that is not finite";
      return;
    }
    out.has_gradients = gradients;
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
  rec.metrics["objective"] = objectiveValue(m, x, nullptr);
  rec.metrics["motion_duration"] = m.times.back();
  Eigen::VectorXd clearance(clearance_.size());
  clearance_.evaluate(toolSignal(m, false), every_, TermOutput(clearance));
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
