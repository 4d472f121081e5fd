#include "planning/robots/differential_drive/differential_drive_problem.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "planning/robots/differential_drive/differential_drive_kind.hpp"
#include "planning/trajectory/sampling.hpp"

namespace flexplan {
namespace {

constexpr double kPi = std::numbers::pi;

const DifferentialDriveParams& driveParams(const ProblemSpec& spec) {
  return robotSpecAs<DifferentialDriveRobotSpec>(spec, "differential_drive").params;
}


double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// ---- pose ODE ---------------------------------------------------------------------------------

class PoseOde final : public OdeSystem {
 public:
  PoseOde(const DifferentialDriveModel& model, const WheelRateFn& rates) : model_(model), rates_(rates) {}
  int size() const override { return 3; }
  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    ydot = model_.poseRate(y, rates_(t));
  }
  bool hasJacobian() const override { return true; }
  void jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                const Eigen::Ref<const Eigen::VectorXd>& /*fy*/,
                Eigen::Ref<Eigen::MatrixXd> J) override {
    J = model_.poseRateJacobianPose(y, rates_(t));
  }

 private:
  const DifferentialDriveModel& model_;
  const WheelRateFn& rates_;
};

// ---- start-point construction -------------------------------------------------------------------

// Normalized timing σ(t) ∈ [0, 1] and σ̇: speed ramps up (smoothstep) over the first segment,
// cruises, ramps down over the last one; a single segment uses the rest-to-rest quintic.
struct RampTiming {
  std::vector<double> durations;
  double total() const {
    double s = 0.0;
    for (double d : durations) s += d;
    return s;
  }
  // Unnormalized distance and speed for a cruise speed of 1.
  std::pair<double, double> raw(double t) const {
    const double T = total();
    t = std::clamp(t, 0.0, T);
    if (durations.size() == 1) {
      const double tau = t / T;
      return {T * tau * tau * tau * (10 - 15 * tau + 6 * tau * tau),
              30 * tau * tau * (1 - tau) * (1 - tau)};
    }
    const double d0 = durations.front(), d1 = durations.back();
    const double full = d0 / 2 + (T - d0 - d1) + d1 / 2;
    auto ramp = [](double a) { return a * a * a - a * a * a * a / 2; };  // ∫ smoothstep
    auto step = [](double a) { return 3 * a * a - 2 * a * a * a; };
    if (t < d0) return {d0 * ramp(t / d0), step(t / d0)};
    if (t > T - d1) {
      const double b = (T - t) / d1;
      return {full - d1 * ramp(b), step(b)};
    }
    return {d0 / 2 + (t - d0), 1.0};
  }
  double sigma(double t) const {
    const auto [s, v] = raw(t);
    return s / raw(total()).first;
  }
  double sigmaRate(double t) const { return raw(t).second / raw(total()).first; }
};

// A cubic Hermite curve from the start to the goal pose, with its arc length and unwrapped
// heading (relative to the start heading) tabulated against the curve parameter u ∈ [0, 1].
class HermiteGuide {
 public:
  HermiteGuide(const Eigen::Vector3d& start, const Eigen::Vector3d& goal) {
    p0_ = start.head<2>();
    p1_ = goal.head<2>();
    const double d = (p1_ - p0_).norm();
    spin_ = d < 1e-9;
    m0_ = d * Eigen::Vector2d(std::cos(start[2]), std::sin(start[2]));
    m1_ = d * Eigen::Vector2d(std::cos(goal[2]), std::sin(goal[2]));
    spin_angle_ = wrapAngle(goal[2] - start[2]);
    if (spin_) return;
    s_.assign(kN + 1, 0.0);
    theta_.assign(kN + 1, 0.0);
    for (int i = 1; i <= kN; ++i) {
      // Simpson on each sub-interval.
      const double a = double(i - 1) / kN, b = double(i) / kN, m = (a + b) / 2;
      s_[i] = s_[i - 1] + (b - a) / 6 * (speed(a) + 4 * speed(m) + speed(b));
      theta_[i] = theta_[i - 1] + (b - a) / 6 * (turn(a) + 4 * turn(m) + turn(b));
    }
  }
  // Arc length, relative heading and their u-derivatives at u.
  void at(double u, double& s, double& theta, double& ds, double& dtheta) const {
    u = std::clamp(u, 0.0, 1.0);
    if (spin_) {
      s = ds = 0.0;
      theta = spin_angle_ * u;
      dtheta = spin_angle_;
      return;
    }
    const double f = u * kN;
    const int i = std::min(kN - 1, static_cast<int>(f));
    const double w = f - i;
    s = (1 - w) * s_[i] + w * s_[i + 1];
    theta = (1 - w) * theta_[i] + w * theta_[i + 1];
    ds = speed(u);
    dtheta = turn(u);
  }

 private:
  static constexpr int kN = 400;
  Eigen::Vector2d d1(double u) const {
    return (6 * u * u - 6 * u) * p0_ + (3 * u * u - 4 * u + 1) * m0_ + (-6 * u * u + 6 * u) * p1_ +
           (3 * u * u - 2 * u) * m1_;
  }
  Eigen::Vector2d d2(double u) const {
    return (12 * u - 6) * p0_ + (6 * u - 4) * m0_ + (-12 * u + 6) * p1_ + (6 * u - 2) * m1_;
  }
  double speed(double u) const { return d1(u).norm(); }
  double turn(double u) const {
    const Eigen::Vector2d a = d1(u), b = d2(u);
    const double n2 = a.squaredNorm();
    return n2 > 1e-18 ? (a.x() * b.y() - a.y() * b.x()) / n2 : 0.0;
  }
  Eigen::Vector2d p0_, p1_, m0_, m1_;
  bool spin_ = false;
  double spin_angle_ = 0.0;
  std::vector<double> s_, theta_;
};

// The circle enclosing the robot (the wheels stick out of the body) unless the problem gives it.
double enclosingRadius(const ProblemSpec& spec, const DifferentialDriveParams& p) {
  return spec.environment.robot_radius.value_or(std::max(p.body_radius, p.wheel_separation / 2));
}

// The peak_torque objective needs both peaks even without torque limits.
std::vector<double> torqueBounds(const std::vector<double>& tau) {
  return tau.empty() ? std::vector<double>{kInfinity, kInfinity} : tau;
}

// Obstacles are planar circles whatever their shape (the robot moves in the plane z = 0); the
// workspace's walls are half-planes, free inside the room.
std::vector<Obstacle> planarObstacles(const EnvironmentSpec& env) {
  std::vector<Obstacle> obstacles;
  for (const ObstacleSpec& o : env.obstacles) {
    obstacles.push_back({VerticalCylinder{o.center.head<2>(), o.radius}, ""});
  }
  if (env.workspace) {
    const auto& w = *env.workspace;
    obstacles.push_back({HalfSpace{Eigen::Vector3d(1, 0, 0), w[0]}, "workspace_xmin"});
    obstacles.push_back({HalfSpace{Eigen::Vector3d(-1, 0, 0), -w[1]}, "workspace_xmax"});
    obstacles.push_back({HalfSpace{Eigen::Vector3d(0, 1, 0), w[2]}, "workspace_ymin"});
    obstacles.push_back({HalfSpace{Eigen::Vector3d(0, -1, 0), -w[3]}, "workspace_ymax"});
  }
  return obstacles;
}

}  // namespace

IntegrationResult integrateDifferentialDrivePose(const DifferentialDriveModel& model, const Eigen::Vector3d& pose0,
                                         const WheelRateFn& wheel_rates,
                                         const std::vector<double>& times,
                                         const IntegratorOptions& options) {
  PoseOde ode(model, wheel_rates);
  return CvodesIntegrator(options).integrate(ode, 0.0, pose0, times);
}

// ---- construction ---------------------------------------------------------------------------------

DifferentialDriveProblem::DifferentialDriveProblem(const ProblemSpec& spec, const Formulation& /*formulation: no peak objectives*/)
    : PlanningProblem(spec),
      model_(driveParams(spec)),
      start_pose_(planarPose(spec.start_pose)),
      goal_pose_(planarPose(spec.goal.pose)),
      footprint_radius_(enclosingRadius(spec, model_.params())),
      joint_limits_(2, spec.limits.q, spec.limits.qd, spec.limits.qdd),
      torque_peaks_("tau_peak", torqueBounds(spec.limits.tau)),
      goal_(goal_pose_, {PlanarGoalTerm::PositionError::Distance, spec.goal.position_tolerance,
                         spec.goal.heading_tolerance}),
      // The refined minimum moves continuously as the closest sample changes: the gradient
      // solvers need that.
      clearance_(planarObstacles(spec.environment), footprint_radius_, spec.environment.clearance,
                 ClearanceTerm::Minimum::Refined) {
  const SimulationSpec& sim = spec.simulation;
  integrator_.rtol = sim.rtol;
  integrator_.atol = sim.atol;
  integrator_.max_steps = sim.max_steps;
  integrator_.validate();
  if (spec.goal.kind != GoalSpec::Kind::Pose) {
    throw std::invalid_argument("goal: a differential-drive problem needs a pose goal ({pose: [x, y, heading]})");
  }
  const std::string& type = spec.objective.type;
  if (type != "energy" && type != "duration" && type != "path_length" && type != "peak_torque") {
    throw std::invalid_argument("objective.type: " + type +
                                " is not available for a differential drive (energy | duration | "
                                "path_length | peak_torque)");
  }
  if (type == "duration" && !spec.trajectory.free_durations) {
    throw std::invalid_argument("objective.type: duration needs trajectory.free_durations: true");
  }
  if (spec.start_q.size() != 2) {
    throw std::invalid_argument("start.q: expected 2 wheel angles, got " +
                                std::to_string(spec.start_q.size()));
  }
  buildVariables();
  buildConstraints();
  refineStart();
}

void DifferentialDriveProblem::buildVariables() {
  const ProblemSpec& s = spec();
  const int vias = s.trajectory.via_points;
  const std::vector<double>& fixed = s.trajectory.segment_durations;
  // Latest time each via (and the goal) can be reached: the bounds' reach.
  std::vector<double> latest(static_cast<std::size_t>(vias) + 1, 0.0);
  double t = 0.0;
  for (int k = 0; k <= vias; ++k) {
    t += s.trajectory.free_durations ? s.trajectory.duration_bounds.second
                                     : fixed[static_cast<std::size_t>(k)];
    latest[static_cast<std::size_t>(k)] = t;
  }
  Eigen::Vector2d speed_bound = Eigen::Vector2d::Constant(kDefaultWheelSpeed);
  std::array<std::pair<double, double>, 2> rate_interval{
      std::pair{-kDefaultWheelSpeed, kDefaultWheelSpeed},
      std::pair{-kDefaultWheelSpeed, kDefaultWheelSpeed}};
  if (!s.limits.qd.empty()) {
    for (int j = 0; j < 2; ++j) {
      rate_interval[static_cast<std::size_t>(j)] = s.limits.qd[static_cast<std::size_t>(j)];
      speed_bound[j] = std::max(std::abs(s.limits.qd[static_cast<std::size_t>(j)].first),
                                std::abs(s.limits.qd[static_cast<std::size_t>(j)].second));
    }
  }

  // Start guess along the Hermite guide, sampled at the (start) via times.
  std::vector<double> start_durations = fixed;
  if (s.trajectory.free_durations) {
    for (double& d : start_durations) {
      d = std::clamp(d, s.trajectory.duration_bounds.first, s.trajectory.duration_bounds.second);
    }
  }
  const RampTiming timing{start_durations};
  const HermiteGuide guide(start_pose_, goal_pose_);
  const double r = model_.params().wheel_radius, L = model_.params().wheel_separation;
  auto wheels = [&](double time, Eigen::Vector2d& q, Eigen::Vector2d& qd) {
    const double u = timing.sigma(time), ud = timing.sigmaRate(time);
    double arc = 0, th = 0, darc = 0, dth = 0;
    guide.at(u, arc, th, darc, dth);
    q = s.start_q + Eigen::Vector2d(arc + th * L / 2, arc - th * L / 2) / r;
    qd = Eigen::Vector2d(darc + dth * L / 2, darc - dth * L / 2) * ud / r;
  };

  via_index_ = static_cast<int>(variables_.size());
  double t_via = 0.0;
  for (int k = 0; k < vias; ++k) {
    t_via += start_durations[static_cast<std::size_t>(k)];
    Eigen::Vector2d q, qd;
    wheels(t_via, q, qd);
    const std::string via = "via" + std::to_string(k + 1) + ".";
    const double reach = latest[static_cast<std::size_t>(k)];
    for (int j = 0; j < 2; ++j) {
      const double lo = s.start_q[j] - speed_bound[j] * reach, hi = s.start_q[j] + speed_bound[j] * reach;
      variables_.push_back({via + jointName("q", j), "rad",
                            std::string("wheel angle at via point (") + (j == 0 ? "right" : "left") + ")",
                            lo, hi, std::clamp(q[j], lo, hi)});
    }
    for (int j = 0; j < 2; ++j) {
      const auto [lo, hi] = rate_interval[static_cast<std::size_t>(j)];
      variables_.push_back({via + jointName("qd", j), "rad/s",
                            std::string("wheel rate at via point (") + (j == 0 ? "right" : "left") + ")",
                            lo, hi, std::clamp(qd[j], lo, hi)});
    }
  }
  goal_index_ = static_cast<int>(variables_.size());
  {
    Eigen::Vector2d q, qd;
    wheels(timing.total(), q, qd);
    const double reach = latest.back();
    for (int j = 0; j < 2; ++j) {
      const double lo = s.start_q[j] - speed_bound[j] * reach, hi = s.start_q[j] + speed_bound[j] * reach;
      variables_.push_back({"goal." + jointName("q", j), "rad",
                            std::string("final wheel angle (") + (j == 0 ? "right" : "left") +
                                "); free, the goal is a pose",
                            lo, hi, std::clamp(q[j], lo, hi)});
    }
  }
  if (s.trajectory.free_durations) {
    duration_index_ = static_cast<int>(variables_.size());
    const auto [lo, hi] = s.trajectory.duration_bounds;
    for (int k = 0; k <= vias; ++k) {
      variables_.push_back({"T" + std::to_string(k + 1), "s", "segment duration", lo, hi,
                            start_durations[static_cast<std::size_t>(k)]});
    }
  }
}

// Rows: joint limits, torque peaks, goal distance and heading, clearances, walls.
void DifferentialDriveProblem::buildConstraints() {
  std::vector<double> lo, hi;
  appendRows(joint_limits_.rows(), constraint_names_, lo, hi);
  if (!spec().limits.tau.empty()) appendRows(torque_peaks_.rows(), constraint_names_, lo, hi);
  appendRows(goal_.rows(), constraint_names_, lo, hi);
  appendRows(clearance_.rows(), constraint_names_, lo, hi);
  g_lower_ = Eigen::Map<Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  g_upper_ = Eigen::Map<Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
}

// Minimum-norm Gauss–Newton on the final pose error over the wheel variables (durations held),
// so that the default start arrives. Keeps the guide's start where a step does not help.
void DifferentialDriveProblem::refineStart() {
  const ProblemSpec& s = spec();
  const int nw = goal_index_ + 2;  // via and goal variables
  Eigen::VectorXd x(numVariables());
  for (int i = 0; i < numVariables(); ++i) x[i] = variables_[static_cast<std::size_t>(i)].start;
  const Eigen::VectorXd lo = lowerBounds(), hi = upperBounds();
  auto residual = [&](const Eigen::VectorXd& xx, Eigen::Vector3d& res) {
    const double T = trajectoryParameters(xx).durations.sum();
    const DifferentialDriveMotion m = simulate(xx, {T});
    if (!m.ok || m.pose.cols() == 0) return false;
    res.head<2>() = m.pose.col(0).head<2>() - goal_pose_.head<2>();
    res[2] = wrapAngle(m.pose(2, 0) - goal_pose_[2]);
    return res.allFinite();
  };
  Eigen::Vector3d res;
  if (!residual(x, res)) return;
  auto size = [&](const Eigen::Vector3d& v) {
    return std::max(v.head<2>().norm() / s.goal.position_tolerance,
                    std::abs(v[2]) / s.goal.heading_tolerance);
  };
  for (int iter = 0; iter < 10 && size(res) > 0.05; ++iter) {
    Eigen::MatrixXd J(3, nw);
    for (int i = 0; i < nw; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
      Eigen::VectorXd xp = x;
      xp[i] += h;
      Eigen::Vector3d rp;
      if (!residual(xp, rp)) return;
      J.col(i) = (rp - res) / h;
    }
    const Eigen::Matrix3d JJt = J * J.transpose() + 1e-12 * Eigen::Matrix3d::Identity();
    const Eigen::VectorXd step = -J.transpose() * JJt.fullPivLu().solve(res);
    bool improved = false;
    for (double a = 1.0; a > 1e-3 && !improved; a /= 2) {
      Eigen::VectorXd xt = x;
      xt.head(nw) += a * step;
      xt = xt.cwiseMax(lo).cwiseMin(hi);
      Eigen::Vector3d rt;
      if (residual(xt, rt) && size(rt) < size(res)) {
        x = xt;
        res = rt;
        improved = true;
      }
    }
    if (!improved) break;
  }
  for (int i = 0; i < nw; ++i) variables_[static_cast<std::size_t>(i)].start = x[i];
}

// ---- evaluation -------------------------------------------------------------------------------------

TrajectoryParameters DifferentialDriveProblem::trajectoryParameters(const Eigen::VectorXd& x) const {
  if (x.size() != numVariables()) {
    throw std::invalid_argument("decision vector: expected " + std::to_string(numVariables()) +
                                " entries, got " + std::to_string(x.size()));
  }
  const ProblemSpec& s = spec();
  const int vias = s.trajectory.via_points;
  TrajectoryParameters p;
  p.q0 = s.start_q;
  p.via_q.resize(2, vias);
  p.via_qd.resize(2, vias);
  for (int k = 0; k < vias; ++k) {
    p.via_q.col(k) = x.segment(via_index_ + 4 * k, 2);
    p.via_qd.col(k) = x.segment(via_index_ + 4 * k + 2, 2);
  }
  p.q_goal = x.segment(goal_index_, 2);
  p.durations.resize(vias + 1);
  for (int k = 0; k <= vias; ++k) {
    p.durations[k] = duration_index_ >= 0 ? x[duration_index_ + k]
                                          : s.trajectory.segment_durations[static_cast<std::size_t>(k)];
  }
  return p;
}

std::vector<double> DifferentialDriveProblem::outputTimes(const Eigen::VectorXd& x) const {
  return uniformTimes(trajectoryParameters(x).durations.sum(), spec().simulation.output_dt);
}

DifferentialDriveMotion DifferentialDriveProblem::simulate(const Eigen::VectorXd& x,
                                           const std::vector<double>& times) const {
  DifferentialDriveMotion m;
  const QuarticQuinticTrajectory trajectory(trajectoryParameters(x));
  const WheelRateFn rates = [&trajectory](double t) {
    Eigen::Vector2d q, qd, qdd;
    trajectory.evaluate(t, q, qd, qdd);
    return qd;
  };
  const IntegrationResult r = integrateDifferentialDrivePose(model_, start_pose_, rates, times, integrator_);
  m.ok = r.ok();
  m.message = r.message;
  m.stats = r.stats;
  m.times = r.times;
  m.pose = r.states;
  const Eigen::Index K = static_cast<Eigen::Index>(m.times.size());
  m.q.resize(2, K);
  m.qd.resize(2, K);
  m.qdd.resize(2, K);
  m.tau.resize(2, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    Eigen::Vector2d q, qd, qdd;
    trajectory.evaluate(m.times[static_cast<std::size_t>(k)], q, qd, qdd);
    m.q.col(k) = q;
    m.qd.col(k) = qd;
    m.qdd.col(k) = qdd;
    m.tau.col(k) = model_.inverseDynamics(qd, qdd);
  }
  return m;
}

DifferentialDriveProblem::Values DifferentialDriveProblem::values(const DifferentialDriveMotion& m, double motion_end) const {
  const ProblemSpec& s = spec();
  Values v;
  v.duration = motion_end;
  const Eigen::Index K = static_cast<Eigen::Index>(m.times.size());
  const SampledSignal tau(m.times, viewOf(m.tau));
  energy_.evaluate(tau, kInfinity, objectiveOutput(v.energy, nullptr));
  Eigen::RowVectorXd speed(K);  // of the body centre, along the heading
  for (Eigen::Index k = 0; k < K; ++k) speed[k] = model_.bodyVelocity(m.qd.col(k))[0];
  path_length_.evaluate(SampledSignal(m.times, viewOf(speed)), kInfinity,
                        objectiveOutput(v.path_length, nullptr));
  const std::vector<Eigen::Index> grid =
      constraintGrid(K, s.simulation.constraint_dt, s.simulation.output_dt);
  v.clearance.resize(clearance_.size());
  clearance_.evaluate(SampledSignal(m.times, viewOf(m.pose.topRows(2))), grid,
                      TermOutput(v.clearance));
  torque_peaks_.evaluate(tau, grid, TermOutput(v.tau_peak));
  if (K > 0) goal_.evaluate(m.pose.col(K - 1), TermOutput(v.goal));
  v.peak_torque = v.tau_peak.maxCoeff();
  const std::string& type = s.objective.type;
  v.objective = type == "duration"      ? v.duration
                : type == "path_length" ? v.path_length
                : type == "peak_torque" ? v.peak_torque
                                        : v.energy;
  return v;
}

void DifferentialDriveProblem::evaluate(const Eigen::VectorXd& x, bool /*want_gradients*/,
                                NlpEvaluation& out) const {
  out.ok = true;
  out.error.clear();
  out.has_gradients = false;
  out.constraints.resize(numConstraints());
  try {
    const ProblemSpec& s = spec();
    const TrajectoryParameters params = trajectoryParameters(x);
    int g = 0;
    if (joint_limits_.size() > 0) {
      joint_limits_.evaluate(QuarticQuinticTrajectory(params).jointExtrema(),
                             TermOutput(out.constraints.segment(g, joint_limits_.size())));
      g += joint_limits_.size();
    }
    const double motion_end = params.durations.sum();
    const DifferentialDriveMotion m = simulate(x, uniformTimes(motion_end, s.simulation.output_dt));
    if (!m.ok) {
      out.ok = false;
      out.error = "pose integration failed: " + m.message;
      return;
    }
    const Values v = values(m, motion_end);
    if (!s.limits.tau.empty()) {
      out.constraints.segment<2>(g) = v.tau_peak;
      g += 2;
    }
    out.constraints.segment<2>(g) = v.goal;
    g += 2;
    out.constraints.segment(g, v.clearance.size()) = v.clearance;
    out.objective = s.objective.scale * v.objective;
    if (!std::isfinite(out.objective) || !out.constraints.allFinite()) {
      out.ok = false;
      out.error = "objective or constraints not finite";
    }
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
}

// ---- run record ---------------------------------------------------------------------------------------

namespace {

Eigen::Matrix2Xd circlePolyline(const Eigen::Vector2d& c, double radius, int segments = 36) {
  Eigen::Matrix2Xd out(2, segments + 1);
  for (int i = 0; i <= segments; ++i) {
    const double a = 2 * kPi * i / segments;
    out.col(i) = c + radius * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  return out;
}

}  // namespace

RunRecord DifferentialDriveProblem::record(const Eigen::VectorXd& x) const {
  const ProblemSpec& s = spec();
  RunRecord rec;
  const TrajectoryParameters params = trajectoryParameters(x);
  const double motion_end = params.durations.sum();
  const DifferentialDriveMotion m = simulate(x, uniformTimes(motion_end, s.simulation.output_dt));
  rec.ok = m.ok;
  rec.message = m.message;
  rec.stats = m.stats;
  rec.columns = {"t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau1", "tau2", "x", "y", "heading"};
  const Eigen::Index K = static_cast<Eigen::Index>(m.times.size());
  rec.table.resize(K, static_cast<Eigen::Index>(rec.columns.size()));
  for (Eigen::Index k = 0; k < K; ++k) {
    rec.table(k, 0) = m.times[static_cast<std::size_t>(k)];
    rec.table.block(k, 1, 1, 2) = m.q.col(k).transpose();
    rec.table.block(k, 3, 1, 2) = m.qd.col(k).transpose();
    rec.table.block(k, 5, 1, 2) = m.qdd.col(k).transpose();
    rec.table.block(k, 7, 1, 2) = m.tau.col(k).transpose();
    rec.table.block(k, 9, 1, 3) = m.pose.col(k).transpose();
  }
  addJointColumnLimits(s.limits, 2, rec);
  rec.metrics["motion_duration"] = motion_end;
  rec.metrics["footprint_radius"] = footprint_radius_;
  if (K > 0) {
    const Values v = values(m, motion_end);
    rec.metrics["objective"] = s.objective.scale * v.objective;  // as the solvers see it
    rec.metrics["energy"] = v.energy;
    rec.metrics["path_length"] = v.path_length;
    rec.metrics["goal_distance"] = v.goal[0];
    rec.metrics["goal_heading_error"] = v.goal[1];
    rec.metrics["final_x"] = m.pose(0, K - 1);
    rec.metrics["final_y"] = m.pose(1, K - 1);
    rec.metrics["final_heading"] = m.pose(2, K - 1);
    for (int j = 0; j < 2; ++j) {
      rec.metrics["peak_abs_" + jointName("tau", j)] = m.tau.row(j).cwiseAbs().maxCoeff();
      rec.metrics["peak_abs_" + jointName("qd", j)] = m.qd.row(j).cwiseAbs().maxCoeff();
    }
    // On every output sample (finer than the constraint grid): what a reviewer checks.
    for (std::size_t i = 0; i < s.environment.obstacles.size(); ++i) {
      const ObstacleSpec& o = s.environment.obstacles[i];
      double d = kInfinity;
      for (Eigen::Index k = 0; k < K; ++k) d = std::min(d, (m.pose.col(k).head<2>() - o.center.head<2>()).norm());
      rec.metrics["min_distance_obstacle" + std::to_string(i + 1)] = d;
      rec.metrics["clearance" + std::to_string(i + 1)] = d - o.radius - footprint_radius_ - s.environment.clearance;
    }
    // Drawings: footprint circle, heading tick and wheel axle at several instants; the path
    // (and the workspace) with the last one.
    const std::vector<double> frame_times = frameTimes(7, motion_end, m.times.back());
    const auto frames = static_cast<int>(frame_times.size());
    for (int f = 0; f < frames; ++f) {
      const double t = frame_times[static_cast<std::size_t>(f)];
      const auto it = std::lower_bound(m.times.begin(), m.times.end(), t - 1e-12);
      if (it == m.times.end()) break;
      const Eigen::Index k = it - m.times.begin();
      const Eigen::Vector3d pose = m.pose.col(k);
      const Eigen::Vector2d c = pose.head<2>();
      RobotFrame frame;
      frame.t = m.times[static_cast<std::size_t>(k)];
      frame.polylines.push_back(planarPolyline(circlePolyline(c, footprint_radius_)));
      Eigen::Matrix2Xd tick(2, 2);
      tick.col(0) = c;
      tick.col(1) = c + footprint_radius_ * 1.5 * Eigen::Vector2d(std::cos(pose[2]), std::sin(pose[2]));
      frame.polylines.push_back(planarPolyline(tick));
      Eigen::Matrix2Xd axle(2, 2);
      axle.col(0) = model_.wheelPosition(pose, DifferentialDriveWheel::Right);
      axle.col(1) = model_.wheelPosition(pose, DifferentialDriveWheel::Left);
      frame.polylines.push_back(planarPolyline(axle));
      if (f == frames - 1) {
        Eigen::Matrix2Xd path = m.pose.topRows(2);
        frame.polylines.push_back(planarPolyline(path));
        if (s.environment.workspace) {
          const auto& w = *s.environment.workspace;
          Eigen::Matrix2Xd box(2, 5);
          box << w[0], w[1], w[1], w[0], w[0], w[2], w[2], w[3], w[3], w[2];
          frame.polylines.push_back(planarPolyline(box));
        }
      }
      rec.frames.push_back(std::move(frame));
    }
  }
  rec.obstacles = s.environment.obstacles;
  rec.targets.push_back(planarPoint(start_pose_.head<2>()));
  rec.targets.push_back(planarPoint(goal_pose_.head<2>()));
  return rec;
}

}  // namespace flexplan
