#include "planning/robots/gough_stewart/gough_stewart_problem.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "planning/terms/energy.hpp"
#include "planning/trajectory/pose.hpp"
#include "planning/trajectory/sampling.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::vector<double> forceBounds(const JointLimits& limits) {
  if (limits.tau.empty()) return std::vector<double>(6, kInfinity);
  return limits.tau;
}

double total(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum;
}

/// Forward dynamics of the platform under the planned actuator forces: y = (r_E, ψ, v, ω).
class GoughStewartReplay final : public OdeSystem {
 public:
  GoughStewartReplay(const GoughStewartProblem& problem, const Eigen::VectorXd& x)
      : problem_(problem), x_(x), data_(problem.model()) {}
  int size() const override { return 12; }
  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    Vector6d pose, twist, rate, forces;
    problem_.platformState(x_, t, pose, twist, rate);
    const GoughStewartModel& model = problem_.model();
    inverseDynamics(model, data_, pose.head<3>(), goughStewartRotation(pose), twist, rate, forces);
    const Vector6d s = y.head<6>(), state_twist = y.tail<6>();
    ydot.head<3>() = state_twist.head<3>();
    ydot.segment<3>(3) = zyxRateFromAngularVelocity(s.tail<3>(), state_twist.tail<3>());
    Vector6d acceleration;
    if (!forwardDynamics(model, data_, s.head<3>(), goughStewartRotation(s), state_twist, forces,
                         acceleration)) {
      throw std::runtime_error(
          "hexapod forward dynamics: singular pose at t = " + std::to_string(t) + " s");
    }
    ydot.tail<6>() = acceleration;
  }

 private:
  const GoughStewartProblem& problem_;
  const Eigen::VectorXd& x_;
  GoughStewartData data_;
};

}  // namespace

GoughStewartProblem::GoughStewartProblem(const ProblemSpec& spec, const Formulation& /*direct*/)
    : PlanningProblem(spec),
      robot_(goughStewartSpec(spec)),
      model_(robot_.params),
      path_(spec.trajectory.form == "path"),
      force_peaks_("Q_peak", forceBounds(spec.limits)) {
  integrator_.rtol = spec.simulation.rtol;
  integrator_.atol = spec.simulation.atol;
  integrator_.max_steps = spec.simulation.max_steps;
  integrator_.validate();
  if (path_) {
    if (!robot_.has_path) throw std::invalid_argument("robot.path: trajectory.form path needs it");
    Vector6d twist, rate;
    circleState(0.0, 0.0, 0.0, start_pose_, twist, rate);
    goal_pose_ = start_pose_;
  } else {
    if (spec.goal.kind != GoalSpec::Kind::Pose) {
      throw std::invalid_argument("goal: a point-to-point hexapod problem needs goal.pose");
    }
    start_pose_ = spec.start_pose;
    goal_pose_ = spec.goal.pose;
  }
  buildVariables();
  buildConstraints();
}

void GoughStewartProblem::circleState(double theta, double theta_rate, double theta_acc,
                                      Vector6d& pose, Vector6d& twist, Vector6d& twist_rate) const {
  const GoughStewartCirclePath& c = robot_.path;
  const Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d e2(0.0, std::cos(c.inclination), std::sin(c.inclination));
  const Eigen::Vector3d radial = std::cos(theta) * e1 + std::sin(theta) * e2;
  const Eigen::Vector3d tangent = -std::sin(theta) * e1 + std::cos(theta) * e2;
  pose << c.center + c.radius * radial, c.orientation;
  twist << c.radius * theta_rate * tangent, Eigen::Vector3d::Zero();
  twist_rate << c.radius * (theta_acc * tangent - theta_rate * theta_rate * radial),
      Eigen::Vector3d::Zero();
}

void GoughStewartProblem::buildVariables() {
  static const char* const kNames[] = {"x", "y", "z", "alpha", "beta", "gamma"};
  const TrajectorySpec& traj = spec().trajectory;
  const double duration = total(traj.segment_durations);
  double t = 0.0;
  for (int k = 0; k < traj.via_points; ++k) {
    t += traj.segment_durations[static_cast<std::size_t>(k)];
    const double tau = t / duration;
    const std::string via = fmt::format("via{}.", k + 1);
    if (path_) {
      variables_.push_back({via + "theta", "rad", "circle angle at the via point", 0.0, kTwoPi,
                            kTwoPi * restToRestShape(tau)});
      const double bound = 4.0 * kTwoPi / duration;
      variables_.push_back({via + "thetad", "rad/s", "circle angle rate at the via point", -bound,
                            bound, kTwoPi * restToRestShapeRate(tau) / duration});
      continue;
    }
    for (int i = 0; i < 6; ++i) {
      const double margin = i < 3 ? 0.1 : 0.3;
      const double a = start_pose_[i], b = goal_pose_[i];
      variables_.push_back({via + kNames[i], i < 3 ? "m" : "rad", "platform pose at the via point",
                            std::min(a, b) - margin, std::max(a, b) + margin,
                            a + restToRestShape(tau) * (b - a)});
    }
    for (int i = 0; i < 6; ++i) {
      const double d = goal_pose_[i] - start_pose_[i];
      const double bound = 3.0 * std::abs(d) / duration + (i < 3 ? 0.3 : 1.0);
      variables_.push_back({via + kNames[i] + "d", i < 3 ? "m/s" : "rad/s",
                            "platform pose rate at the via point", -bound, bound,
                            restToRestShapeRate(tau) * d / duration});
    }
  }
  if (!traj.free_durations) return;
  duration_index_ = static_cast<int>(variables_.size());
  for (std::size_t k = 0; k < traj.segment_durations.size(); ++k) {
    variables_.push_back({fmt::format("T{}", k + 1), "s", "segment duration",
                          traj.duration_bounds.first, traj.duration_bounds.second,
                          traj.segment_durations[k]});
  }
}

void GoughStewartProblem::buildConstraints() {
  std::vector<double> lower, upper;
  const JointLimits& limits = spec().limits;
  for (std::size_t j = 0; j < limits.q.size(); ++j) {
    constraint_names_.push_back(fmt::format("l{}_min", j + 1));
    lower.push_back(limits.q[j].first);
    upper.push_back(kInfinity);
    constraint_names_.push_back(fmt::format("l{}_max", j + 1));
    lower.push_back(-kInfinity);
    upper.push_back(limits.q[j].second);
  }
  if (!limits.tau.empty()) appendRows(force_peaks_.rows(), constraint_names_, lower, upper);
  const std::pair<const char*, double> peaks[] = {{"cardan_peak", robot_.cardan_limit},
                                                  {"speed_peak", robot_.max_platform_speed},
                                                  {"condition_peak", robot_.max_condition}};
  for (const auto& [name, bound] : peaks) {
    if (!std::isfinite(bound)) continue;
    constraint_names_.push_back(name);
    lower.push_back(-kInfinity);
    upper.push_back(bound);
  }
  g_lower_ =
      Eigen::Map<const Eigen::VectorXd>(lower.data(), static_cast<Eigen::Index>(lower.size()));
  g_upper_ =
      Eigen::Map<const Eigen::VectorXd>(upper.data(), static_cast<Eigen::Index>(upper.size()));
}

TrajectoryParameters GoughStewartProblem::trajectoryParameters(const Eigen::VectorXd& x) const {
  if (x.size() != numVariables()) {
    throw std::invalid_argument("hexapod problem: x has " + std::to_string(x.size()) +
                                " entries, expected " + std::to_string(numVariables()));
  }
  const TrajectorySpec& traj = spec().trajectory;
  const int n = path_ ? 1 : 6, m = traj.via_points;
  TrajectoryParameters p;
  p.q0 = path_ ? Eigen::VectorXd::Zero(1) : Eigen::VectorXd(start_pose_);
  p.q_goal = path_ ? Eigen::VectorXd::Constant(1, kTwoPi) : Eigen::VectorXd(goal_pose_);
  p.via_q.resize(n, m);
  p.via_qd.resize(n, m);
  for (int k = 0; k < m; ++k) {
    p.via_q.col(k) = x.segment(2 * n * k, n);
    p.via_qd.col(k) = x.segment(2 * n * k + n, n);
  }
  p.durations = Eigen::Map<const Eigen::VectorXd>(traj.segment_durations.data(), m + 1);
  if (duration_index_ >= 0) p.durations = x.segment(duration_index_, m + 1);
  return p;
}

void GoughStewartProblem::platformState(const Eigen::VectorXd& x, double t, Vector6d& pose,
                                        Vector6d& twist, Vector6d& twist_rate) const {
  const TrajectoryParameters params = trajectoryParameters(x);
  if (path_) {
    const QuarticQuinticTrajectory law(params);
    Eigen::VectorXd th(1), thd(1), thdd(1);
    law.evaluate(t, th, thd, thdd);
    circleState(th(0), thd(0), thdd(0), pose, twist, twist_rate);
    return;
  }
  const TaskSpaceTrajectory trajectory(params);
  TaskSpaceState state;
  trajectory.evaluate(t, state);
  pose = state.s;
  twist << state.velocity, state.angular_velocity;
  twist_rate << state.acceleration, state.angular_acceleration;
}

GoughStewartMotion GoughStewartProblem::sample(const Eigen::VectorXd& x) const {
  const TrajectoryParameters params = trajectoryParameters(x);
  const double duration = params.durations.sum();
  GoughStewartMotion m;
  m.times = uniformTimes(duration, spec().simulation.output_dt);
  const auto K = static_cast<Eigen::Index>(m.times.size());
  for (Eigen::MatrixXd* block : {&m.pose, &m.twist, &m.twist_rate, &m.lengths, &m.rates, &m.alpha,
                                 &m.beta, &m.forces, &m.inertial, &m.gravity, &m.friction}) {
    block->resize(6, K);
  }
  m.speed.resize(K);
  m.condition.resize(K);
  GoughStewartData data(model_);
  for (Eigen::Index k = 0; k < K; ++k) {
    Vector6d pose, twist, rate;
    platformState(x, m.times[static_cast<std::size_t>(k)], pose, twist, rate);
    m.pose.col(k) = pose;
    m.twist.col(k) = twist;
    m.twist_rate.col(k) = rate;
    const GoughStewartForceSplit split =
        inverseDynamicsSplit(model_, data, pose.head<3>(), goughStewartRotation(pose), twist, rate);
    m.forces.col(k) = split.total;
    m.inertial.col(k) = split.inertial;
    m.gravity.col(k) = split.gravity;
    m.friction.col(k) = split.friction;
    for (int j = 0; j < 6; ++j) {
      const GoughStewartLegState& leg = data.legs[static_cast<std::size_t>(j)];
      m.lengths(j, k) = leg.q(2);
      m.alpha(j, k) = leg.q(0);
      m.beta(j, k) = leg.q(1);
      m.rates(j, k) = leg.qd(2);
    }
    m.speed(k) = twist.head<3>().norm();
    m.condition(k) = conditionNumber(data);
  }
  return m;
}

double GoughStewartProblem::objectiveValue(const GoughStewartMotion& m) const {
  const std::string& type = spec().objective.type;
  if (type == "duration") return m.times.back();
  if (type == "peak_torque") return m.forces.cwiseAbs().maxCoeff();
  double energy = 0.0;
  EnergyTerm().evaluate(SampledSignal(m.times, viewOf(m.forces)), m.times.back(),
                        objectiveOutput(energy, nullptr));
  return energy;
}

void GoughStewartProblem::evaluateConstraints(const GoughStewartMotion& m,
                                              Eigen::Ref<Eigen::VectorXd> g) const {
  const std::vector<Eigen::Index> grid =
      constraintGrid(static_cast<Eigen::Index>(m.times.size()), spec().simulation.constraint_dt,
                     spec().simulation.output_dt);
  auto gridMax = [&](const auto& values) {
    double peak = -kInfinity;
    for (Eigen::Index k : grid) peak = std::max(peak, values(k));
    return peak;
  };
  int row = 0;
  const JointLimits& limits = spec().limits;
  for (std::size_t j = 0; j < limits.q.size(); ++j) {
    const auto leg = m.lengths.row(static_cast<Eigen::Index>(j));
    g(row++) = -gridMax([&](Eigen::Index k) { return -leg(k); });
    g(row++) = gridMax([&](Eigen::Index k) { return leg(k); });
  }
  if (!limits.tau.empty()) {
    force_peaks_.evaluate(SampledSignal(m.times, viewOf(m.forces)), grid,
                          TermOutput(g.segment(row, force_peaks_.size())));
    row += force_peaks_.size();
  }
  if (std::isfinite(robot_.cardan_limit)) {
    g(row++) = gridMax([&](Eigen::Index k) {
      return std::max(m.alpha.col(k).cwiseAbs().maxCoeff(), m.beta.col(k).cwiseAbs().maxCoeff());
    });
  }
  if (std::isfinite(robot_.max_platform_speed)) {
    g(row++) = gridMax([&](Eigen::Index k) { return m.speed(k); });
  }
  if (std::isfinite(robot_.max_condition)) {
    g(row++) = gridMax([&](Eigen::Index k) { return m.condition(k); });
  }
}

void GoughStewartProblem::evaluate(const Eigen::VectorXd& x, bool /*no gradients of its own*/,
                                   NlpEvaluation& out) const {
  out.has_gradients = false;
  out.constraints.resize(numConstraints());
  try {
    const GoughStewartMotion m = sample(x);
    out.objective = spec().objective.scale * objectiveValue(m);
    evaluateConstraints(m, out.constraints);
    out.ok = out.constraints.allFinite() && std::isfinite(out.objective);
    if (!out.ok) out.error = "gough_stewart: the motion gives a value that is not finite";
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
}

double GoughStewartProblem::replayError(const Eigen::VectorXd& x, const GoughStewartMotion& m,
                                        IntegratorStats& stats, std::string& message) const {
  GoughStewartReplay system(*this, x);
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(12);
  y0.head<6>() = m.pose.col(0);
  const IntegrationResult result =
      CvodesIntegrator(integrator_).integrate(system, 0.0, y0, m.times);
  stats = result.stats;
  if (!result.ok()) {
    message = "forward-dynamics replay: " + result.message;
    return kInfinity;
  }
  return (result.states.topRows<3>() - m.pose.topRows<3>()).cwiseAbs().maxCoeff();
}

RunRecord GoughStewartProblem::record(const Eigen::VectorXd& x) const {
  const GoughStewartMotion m = sample(x);
  const auto K = static_cast<Eigen::Index>(m.times.size());
  RunRecord rec;
  rec.planar = false;
  rec.columns = goughStewartRecordColumns();
  rec.table.resize(K, static_cast<Eigen::Index>(rec.columns.size()));
  for (Eigen::Index k = 0; k < K; ++k) {
    Eigen::RowVectorXd row(rec.table.cols());
    row << m.times[static_cast<std::size_t>(k)], m.pose.col(k).transpose(),
        m.twist.col(k).transpose(), m.lengths.col(k).transpose(), m.rates.col(k).transpose(),
        m.alpha.col(k).transpose(), m.beta.col(k).transpose(), m.forces.col(k).transpose(),
        m.inertial.col(k).transpose(), m.gravity.col(k).transpose(), m.friction.col(k).transpose(),
        m.speed(k), m.condition(k);
    rec.table.row(k) = row;
  }
  const JointLimits& limits = spec().limits;
  for (int j = 0; j < 6; ++j) {
    const std::string leg = std::to_string(j + 1);
    if (!limits.q.empty()) rec.column_limits["q" + leg] = limits.q[static_cast<std::size_t>(j)];
    if (!limits.tau.empty()) {
      const double q = limits.tau[static_cast<std::size_t>(j)];
      rec.column_limits["tau" + leg] = {-q, q};
    }
    rec.metrics["peak_abs_Q" + leg] = m.forces.row(j).cwiseAbs().maxCoeff();
  }
  rec.metrics["objective"] = objectiveValue(m);
  rec.metrics["motion_duration"] = m.times.back();
  rec.metrics["peak_speed"] = m.speed.maxCoeff();
  rec.metrics["peak_condition"] = m.condition.maxCoeff();
  rec.metrics["peak_friction"] = m.friction.cwiseAbs().maxCoeff();
  rec.metrics["replay_error"] = replayError(x, m, rec.stats, rec.message);

  // Drawings: base and platform hexagons and the six struts at a few instants, the path last.
  GoughStewartData data(model_);
  const int frames = 6;
  for (int f = 0; f < frames; ++f) {
    const auto k =
        static_cast<Eigen::Index>(std::lround(static_cast<double>(K - 1) * f / (frames - 1)));
    const Vector6d pose = m.pose.col(k);
    evaluateKinematics(model_, data, pose.head<3>(), goughStewartRotation(pose));
    RobotFrame frame{m.times[static_cast<std::size_t>(k)], {}};
    Eigen::Matrix3Xd base(3, 7), platform(3, 7);
    for (int j = 0; j < 7; ++j) {
      const int i = j % 6;
      base.col(j) = model_.leg(i).base_point;
      platform.col(j) = model_.leg(i).base_point + data.legs[static_cast<std::size_t>(i)].strut;
    }
    frame.polylines.push_back(base);
    frame.polylines.push_back(platform);
    for (int j = 0; j < 6; ++j) {
      Eigen::Matrix3Xd strut(3, 2);
      strut << base.col(j), platform.col(j);
      frame.polylines.push_back(strut);
    }
    rec.frames.push_back(frame);
  }
  rec.frames.back().polylines.push_back(m.pose.topRows<3>());
  rec.targets.push_back(m.pose.col(0).head<3>());
  rec.targets.push_back(m.pose.col(K - 1).head<3>());
  return rec;
}

}  // namespace flexplan
