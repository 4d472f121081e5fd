#include "planning/robots/h4/h4_problem.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "planning/robots/h4/h4_simulation.hpp"
#include "planning/terms/term.hpp"
#include "planning/trajectory/sampling.hpp"

namespace flexplan {
namespace {

const char* kCoordinates[4] = {"x", "y", "z", "theta"};
// Bounds of the via poses and rates: finite for the GA, wide enough for the R-H4 workspace.
const double kPoseLower[4] = {-0.35, -0.35, -0.8, -1.0}, kPoseUpper[4] = {0.35, 0.35, -0.2, 1.0};
const double kRateBound[4] = {5.0, 5.0, 5.0, 30.0};

H4Params firstRealRobot(const H4RobotSpec& robot) {
  std::mt19937_64 rng(robot.accuracy.seed);
  return perturbedParams(robot.params, drawErrors(robot.accuracy.errors, rng));
}

}  // namespace

H4Problem::H4Problem(const ProblemSpec& spec, const Formulation& /*peaks are posed directly*/)
    : PlanningProblem(spec), model_(h4Spec(spec).params), real_(firstRealRobot(h4Spec(spec))) {
  if (spec.goal.kind != GoalSpec::Kind::Pose)
    throw std::invalid_argument("goal: an h4 problem needs goal.pose");
  bounds_ = h4Spec(spec).bounds;
  gear_ = h4Spec(spec).sensor.gear;
  start_ = h4Pose(spec.start_pose, "start.pose");
  goal_ = h4Pose(spec.goal.pose, "goal.pose");
  if (spec.trajectory.segment_durations.size() !=
      static_cast<std::size_t>(spec.trajectory.via_points + 1)) {
    throw std::invalid_argument("trajectory.segment_durations: expected " +
                                std::to_string(spec.trajectory.via_points + 1) + " entries, got " +
                                std::to_string(spec.trajectory.segment_durations.size()));
  }
  buildVariables();
  buildConstraints();
}

void H4Problem::buildVariables() {
  const ProblemSpec& s = spec();
  const int m = s.trajectory.via_points;
  const auto& T = s.trajectory.segment_durations;
  double total = 0.0;
  for (double d : T) total += d;
  double t = 0.0;
  for (int k = 0; k < m; ++k) {
    t += T[static_cast<std::size_t>(k)];
    const double tau = t / total;
    const std::string via = "via" + std::to_string(k + 1) + ".";
    for (int c = 0; c < 4; ++c) {
      const double value = start_[c] + restToRestShape(tau) * (goal_[c] - start_[c]);
      variables_.push_back({via + kCoordinates[c], c == 3 ? "rad" : "m", "via pose", kPoseLower[c],
                            kPoseUpper[c], value});
    }
    for (int c = 0; c < 4; ++c) {
      const double rate = restToRestShapeRate(tau) * (goal_[c] - start_[c]) / total;
      variables_.push_back({via + kCoordinates[c] + "d", c == 3 ? "rad/s" : "m/s", "via pose rate",
                            -kRateBound[c], kRateBound[c], rate});
    }
  }
  if (!s.trajectory.free_durations) return;
  duration_index_ = static_cast<int>(variables_.size());
  for (std::size_t k = 0; k < T.size(); ++k) {
    variables_.push_back({"T" + std::to_string(k + 1), "s", "segment duration",
                          s.trajectory.duration_bounds.first, s.trajectory.duration_bounds.second,
                          T[k]});
  }
}

void H4Problem::buildConstraints() {
  auto add = [&](std::string name, double lo, double hi) {
    constraint_names_.push_back(std::move(name));
    g_lower_.conservativeResize(g_lower_.size() + 1);
    g_upper_.conservativeResize(g_upper_.size() + 1);
    g_lower_[g_lower_.size() - 1] = lo;
    g_upper_[g_upper_.size() - 1] = hi;
  };
  const auto& tau = spec().limits.tau;
  for (std::size_t i = 0; i < tau.size(); ++i)
    add(jointName("tau_peak", static_cast<int>(i)), -kInfinity, tau[i]);
  add("det_jx_min", bounds_.det_jx, kInfinity);
  add("det_jq_min", bounds_.det_jq, kInfinity);
  add("gripper_peak", -kInfinity, std::isfinite(bounds_.gripper) ? bounds_.gripper : kInfinity);
  add("workspace_margin", 0.0, kInfinity);
}

TrajectoryParameters H4Problem::trajectoryParameters(const Eigen::VectorXd& x) const {
  if (x.size() != numVariables()) {
    throw std::invalid_argument("h4 problem: x has " + std::to_string(x.size()) +
                                " entries, expected " + std::to_string(numVariables()));
  }
  const ProblemSpec& s = spec();
  const int m = s.trajectory.via_points;
  TrajectoryParameters p;
  p.q0 = start_;
  p.q_goal = goal_;
  p.via_q.resize(4, m);
  p.via_qd.resize(4, m);
  for (int k = 0; k < m; ++k) {
    p.via_q.col(k) = x.segment(8 * k, 4);
    p.via_qd.col(k) = x.segment(8 * k + 4, 4);
  }
  p.durations = Eigen::Map<const Eigen::VectorXd>(s.trajectory.segment_durations.data(), m + 1);
  if (duration_index_ >= 0) p.durations = x.segment(duration_index_, m + 1);
  return p;
}

double H4Problem::clampedInverseKinematics(const H4Vector& X, H4Vector& q) const {
  double margin = kInfinity;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = model_.ikCoefficients(X, i);
    const double R = std::hypot(c[0], c[1]);
    const double ratio = c[2] / R;
    margin = std::min(margin, 1.0 - std::abs(ratio));
    q[i] = std::atan2(c[1], c[0]) + model_.params().branch[static_cast<std::size_t>(i)] *
                                        std::acos(std::clamp(ratio, -1.0, 1.0));
  }
  return margin;
}

H4Motion H4Problem::sample(const Eigen::VectorXd& x) const {
  const QuarticQuinticTrajectory trajectory(trajectoryParameters(x));
  return sampleAt(trajectory, uniformTimes(trajectory.duration(), spec().simulation.output_dt));
}

H4Motion H4Problem::sampleAt(const QuarticQuinticTrajectory& trajectory,
                             const std::vector<double>& times) const {
  H4Motion m;
  m.times = times;
  const auto K = static_cast<Eigen::Index>(m.times.size());
  for (Eigen::MatrixXd* M : {&m.X, &m.q, &m.qd, &m.qdd, &m.tau}) M->resize(4, K);
  for (Eigen::VectorXd* v : {&m.det_jx, &m.det_jq, &m.condition, &m.margin}) v->resize(K);
  H4Data data;
  Eigen::VectorXd X(4), Xd(4), Xdd(4);
  for (Eigen::Index k = 0; k < K; ++k) {
    trajectory.evaluate(m.times[static_cast<std::size_t>(k)], X, Xd, Xdd);
    H4Vector q;
    m.margin[k] = clampedInverseKinematics(X, q);
    model_.jacobians(q, X, data);
    const H4Vector jq = data.Jq.diagonal();
    const H4Vector qd = (data.Jx * Xd).cwiseQuotient(jq);
    const H4Vector qdd = (data.Jx * Xdd + model_.convective(data, qd, Xd)).cwiseQuotient(jq);
    H4Vector tau;
    model_.inverseDynamics(q, X, qd, qdd, data, tau);
    const H4Singularity s = singularityMeasures(data);
    m.X.col(k) = X;
    m.q.col(k) = q;
    m.qd.col(k) = qd;
    m.qdd.col(k) = qdd;
    m.tau.col(k) = tau;
    m.det_jx[k] = s.det_jx;
    m.det_jq[k] = s.det_jq;
    m.condition[k] = s.condition;
  }
  return m;
}

Eigen::VectorXd H4Problem::constraintValues(const H4Motion& m) const {
  const std::vector<Eigen::Index> grid =
      constraintGrid(static_cast<Eigen::Index>(m.times.size()), spec().simulation.constraint_dt,
                     spec().simulation.output_dt);
  Eigen::VectorXd g(numConstraints());
  const auto ntau = static_cast<Eigen::Index>(spec().limits.tau.size());
  g.head(ntau).setZero();
  double det_jx = kInfinity, det_jq = kInfinity, gripper = 0.0, margin = kInfinity;
  for (Eigen::Index k : grid) {
    for (Eigen::Index i = 0; i < ntau; ++i) g[i] = std::max(g[i], std::abs(m.tau(i, k)));
    det_jx = std::min(det_jx, m.det_jx[k]);
    det_jq = std::min(det_jq, m.det_jq[k]);
    gripper = std::max(gripper, std::abs(gear_ * m.X(3, k)));
    margin = std::min(margin, m.margin[k]);
  }
  g.tail(4) << det_jx, det_jq, gripper, margin;
  return g;
}

double H4Problem::objectiveValue(const H4Motion& m) const {
  if (spec().objective.type == "duration") return m.times.back();
  const auto& limits = spec().limits.tau;
  double peak = 0.0;
  for (Eigen::Index i = 0; i < 4; ++i) {
    const double scale = limits.empty() ? 1.0 : limits[static_cast<std::size_t>(i)];
    peak = std::max(peak, m.tau.row(i).cwiseAbs().maxCoeff() / scale);
  }
  return peak;
}

void H4Problem::evaluate(const Eigen::VectorXd& x, bool /*want_gradients: none of its own*/,
                         NlpEvaluation& out) const {
  out.has_gradients = false;
  try {
    const H4Motion m = sample(x);
    out.objective = spec().objective.scale * objectiveValue(m);
    out.constraints = constraintValues(m);
    out.ok = out.constraints.allFinite() && std::isfinite(out.objective);
    if (!out.ok) out.error = "h4: the motion gives a value that is not finite";
  } catch (const std::exception& e) {
    out.constraints = Eigen::VectorXd::Constant(numConstraints(), kInfinity);
    out.ok = false;
    out.error = e.what();
  }
}

std::vector<Eigen::Matrix3Xd> H4Problem::drawing(const H4Vector& q, const H4Vector& X) const {
  std::vector<Eigen::Matrix3Xd> lines;
  const H4Params& p = model_.params();
  Eigen::Matrix3Xd base(3, 5);
  for (int i = 0; i < 4; ++i) base.col(i) = p.motor_position[static_cast<std::size_t>(i)];
  base.col(4) = base.col(0);
  lines.push_back(base);
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix3Xd arm(3, 3);
    arm << p.motor_position[static_cast<std::size_t>(i)], model_.elbow(q[i], i),
        model_.nacellePoint(X, i);
    lines.push_back(arm);
  }
  // Nacelle: lateral bar 1 (A1, C1, A4), the central bar C1–C2, lateral bar 2 (A2, C2, A3).
  const Eigen::Vector3d C1 = model_.nacellePoint(X, 0) - p.barOffset(0),
                        C2 = model_.nacellePoint(X, 1) - p.barOffset(1);
  Eigen::Matrix3Xd nacelle(3, 6);
  nacelle << model_.nacellePoint(X, 3), C1, model_.nacellePoint(X, 0), C1, C2,
      model_.nacellePoint(X, 1);
  lines.push_back(nacelle);
  Eigen::Matrix3Xd bar(3, 2);
  bar << C2, model_.nacellePoint(X, 2);
  lines.push_back(bar);
  return lines;
}

RunRecord H4Problem::record(const Eigen::VectorXd& x) const {
  const QuarticQuinticTrajectory trajectory(trajectoryParameters(x));
  const double T = trajectory.duration();
  const H4Motion m =
      sampleAt(trajectory, uniformTimes(T + h4Spec(spec()).settle, spec().simulation.output_dt));
  const auto K = static_cast<Eigen::Index>(m.times.size());
  RunRecord rec;
  rec.planar = false;
  rec.columns = h4RecordColumns();
  rec.table.resize(K, static_cast<Eigen::Index>(rec.columns.size()));
  for (Eigen::Index k = 0; k < K; ++k) {
    rec.table(k, 0) = m.times[static_cast<std::size_t>(k)];
    rec.table.block(k, 1, 1, 4) = m.X.col(k).transpose();
    rec.table.block(k, 5, 1, 4) = m.q.col(k).transpose();
    rec.table.block(k, 9, 1, 4) = m.qd.col(k).transpose();
    rec.table.block(k, 13, 1, 4) = m.qdd.col(k).transpose();
    rec.table.block(k, 17, 1, 4) = m.tau.col(k).transpose();
    rec.table(k, 21) = gear_ * m.X(3, k);
    rec.table(k, 22) = m.det_jx[k];
    rec.table(k, 23) = m.det_jq[k];
    rec.table(k, 24) = m.condition[k];
  }
  replayClosedLoop(trajectory, m.times, rec);
  const auto& tau = spec().limits.tau;
  for (std::size_t i = 0; i < tau.size(); ++i)
    rec.column_limits[jointName("tau", static_cast<int>(i))] = {-tau[i], tau[i]};
  for (int j = 0; j < 4; ++j)
    rec.metrics["peak_abs_" + jointName("tau", j)] = m.tau.row(j).cwiseAbs().maxCoeff();
  rec.metrics["objective"] = objectiveValue(m);
  rec.metrics["motion_duration"] = T;
  rec.metrics["det_jx_min"] = m.det_jx.minCoeff();
  rec.metrics["det_jq_min"] = m.det_jq.minCoeff();
  rec.metrics["condition_max"] = m.condition.maxCoeff();
  rec.metrics["workspace_margin"] = m.margin.minCoeff();
  const int frames = 5;
  for (int f = 0; f < frames; ++f) {
    const double t = T * f / (frames - 1);
    const auto k = std::min<Eigen::Index>(K - 1, std::lround(t / spec().simulation.output_dt));
    rec.frames.push_back({m.times[static_cast<std::size_t>(k)], drawing(m.q.col(k), m.X.col(k))});
  }
  rec.frames.back().polylines.push_back(m.X.topRows(3));  // the nacelle centre's path
  rec.targets.push_back(start_.head<3>());
  rec.targets.push_back(goal_.head<3>());
  return rec;
}

void H4Problem::replayClosedLoop(const QuarticQuinticTrajectory& trajectory,
                                 const std::vector<double>& times, RunRecord& rec) const {
  const H4RobotSpec& robot = h4Spec(spec());
  const H4Reference reference = [&](double t, H4Vector& X, H4Vector& Xd) {
    Eigen::VectorXd p(4), v(4), a(4);
    trajectory.evaluate(t, p, v, a);
    X = p;
    Xd = v;
  };
  IntegratorOptions options;
  options.rtol = spec().simulation.rtol;
  options.atol = spec().simulation.atol;
  options.max_steps = spec().simulation.max_steps;
  const char* names[3] = {"ideal", "errors", "redundant"};
  for (int c = 0; c < 3; ++c) {
    const H4ClosedLoop loop = simulateH4ClosedLoop(model_, c == 0 ? model_ : real_, reference,
                                                   c == 2, robot.control, times, options);
    const Eigen::Index reached = loop.X_real.cols();
    const Eigen::Index col = 25 + 4 * c;
    rec.table.block(0, col, rec.table.rows(), 4)
        .setConstant(std::numeric_limits<double>::quiet_NaN());
    if (reached > 0) rec.table.block(0, col, reached, 4) = (loop.X_real - loop.X_ref).transpose();
    if (!loop.integration.ok()) {
      rec.message += std::string(rec.message.empty() ? "" : "; ") + names[c] +
                     " closed loop: " + loop.integration.message;
      continue;
    }
    const Eigen::Vector4d last = loop.X_real.col(reached - 1) - loop.X_ref.col(reached - 1);
    const char* coords[4] = {"x", "y", "z", "theta"};
    for (int i = 0; i < 4; ++i)
      rec.metrics[std::string(names[c]) + "_static_error_" + coords[i]] = last[i];
    rec.stats = loop.integration.stats;
  }
}

}  // namespace flexplan
