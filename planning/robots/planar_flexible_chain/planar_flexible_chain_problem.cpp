#include "planning/robots/planar_flexible_chain/planar_flexible_chain_problem.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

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


Eigen::VectorXd linkLengths(const FlexibleChainModel& model) {
  Eigen::VectorXd lengths(model.nq());
  for (int i = 0; i < model.nq(); ++i) lengths[i] = model.params().links[i].length;
  return lengths;
}

// max ||tip deflection|| over the samples in [t0, t1] (0 when none), m.
double windowPeak(const PlanarFlexibleChainResponse& r, double t0, double t1) {
  double peak = 0.0;
  for (const Eigen::Index k : samplesInWindow(r.times, t0, t1)) peak = std::max(peak, r.tip_deflection_norm[k]);
  return peak;
}

std::optional<BSplineTrajectoryOptions> bsplineShape(const ProblemSpec& spec) {
  if (spec.trajectory.form != "bspline") return std::nullopt;
  return BSplineTrajectoryOptions{spec.trajectory.degree, spec.trajectory.control_points};
}

// Greville abscissa of control point i of a clamped uniform spline, in normalized time: the mean
// of its knots u_{i+1} .. u_{i+p}. Placing c_i at the quintic's value there gives a spline that
// follows the straight rest-to-rest line (variation diminishing: monotone like the quintic).
double grevilleAbscissa(int i, const BSplineTrajectoryOptions& o) {
  const int p = o.degree, spans = o.control_points - p;
  double sum = 0.0;
  for (int m = i + 1; m <= i + p; ++m) sum += std::clamp(static_cast<double>(m - p) / spans, 0.0, 1.0);
  return sum / p;
}

// The objective's gradient, n entries, as the 1 x n Jacobian a scatter adds into.
Eigen::Map<Eigen::MatrixXd> gradientRow(Eigen::VectorXd& gradient) {
  return Eigen::Map<Eigen::MatrixXd>(gradient.data(), 1, gradient.size());
}

}  // namespace

PlanarFlexibleChainProblem::PlanarFlexibleChainProblem(const ProblemSpec& spec, const Formulation& formulation)
    : PlanningProblem(spec),
      model_(flexibleChainParams(spec)),
      joint_limits_(model_.nq(), spec.limits.q, spec.limits.qd, spec.limits.qdd, bsplineShape(spec)),
      torque_peaks_("tau_peak", spec.limits.tau) {
  const SimulationSpec& sim = spec.simulation;
  integrator_.rtol = sim.rtol;
  integrator_.atol = sim.atol;
  integrator_.max_steps = sim.max_steps;
  // Order 2 (BDF2, or the trapezoidal rule with adams) is A-stable on the undamped
  // high-frequency element modes (see IntegratorOptions).
  integrator_.max_order = sections().max_order;
  integrator_.method = sections().method == "adams" ? MultistepMethod::Adams : MultistepMethod::Bdf;
  integrator_.validate();
  if (!spec.environment.empty()) {
    throw std::invalid_argument("environment: obstacles and workspaces are not supported for a flexible arm yet");
  }
  if (spec.goal.kind == GoalSpec::Kind::None) {
    throw std::invalid_argument("goal: planning needs a goal section ({q: [...]} or {position: [x, y]})");
  }
  const bool residual = spec.objective.type == "residual_vibration" ||
                        std::any_of(sections().terms.begin(), sections().terms.end(),
                                    [](const ObjectiveTermSpec& t) { return t.type == "residual_vibration"; });
  if (residual && !(sections().settle_time > 0.0)) {
    throw std::invalid_argument(
        "objective.settle_time: residual_vibration needs a settling window > 0 s after arrival");
  }
  if (sections().residual_limit && !(sections().settle_time > 0.0)) {
    throw std::invalid_argument(
        "objective.settle_time: limits.residual needs a settling window > 0 s after arrival");
  }
  if (bsplineOptions() && spec.trajectory.via_points != 0) {
    throw std::invalid_argument("trajectory.via_points: expected 0 with form bspline (its shape is the control "
                                "points), got " + std::to_string(spec.trajectory.via_points));
  }
  exact_gradients_ = sim.gradient == "sensitivity";
  sensitivity_ = sensitivityOptions(sections().sensitivity);
  buildVariables();
  for (int i = 0; i < static_cast<int>(variables_.size()); ++i) {
    if (i != elbow_index_) sensitivity_variables_.push_back(i);  // the branch is discrete
  }
  buildObjective();
  chooseObjectiveForm(formulation);
  if (form_ == ObjectiveForm::Epigraph) buildEpigraph();
  buildConstraints();
}

void PlanarFlexibleChainProblem::chooseObjectiveForm(const Formulation& formulation) {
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
}

PlanarFlexibleChainProblem::ObjectiveTerm PlanarFlexibleChainProblem::makeObjectiveTerm(const std::string& type) const {
  const ProblemSpec& s = spec();
  if (type == "energy") return EnergyTerm();
  if (type == "rms_tip_deflection") return NormRmsTerm(type);
  if (type == "duration") {
    std::vector<int> indices;
    for (int k = 0; duration_index_ >= 0 && k <= s.trajectory.via_points; ++k) {
      indices.push_back(duration_index_ + k);
    }
    return indices.empty() ? DurationTerm::fixed(s.trajectory.segment_durations) : DurationTerm(indices);
  }
  return NormPeakTerm(type);  // peak_tip_deflection, residual_vibration
}

void PlanarFlexibleChainProblem::buildObjective() {
  const ObjectiveSpec& o = spec().objective;
  if (sections().terms.empty()) {
    objectives_.push_back({o.type, 1.0, makeObjectiveTerm(o.type)});
    return;
  }
  for (const ObjectiveTermSpec& t : sections().terms) objectives_.push_back({t.type, t.weight, makeObjectiveTerm(t.type)});
}

// The durations are fixed here, so the output grid, the objective window and the torque grid are
// too: the rows can be named once.
void PlanarFlexibleChainProblem::buildEpigraph() {
  const ProblemSpec& s = spec();
  double motion_end = 0.0;
  for (double T : s.trajectory.segment_durations) motion_end += T;
  epigraph_times_ = uniformTimes(simulatedEnd(motion_end), s.simulation.output_dt);
  const auto [t0, t1] = objectiveWindow(s.objective.type, motion_end);
  const double scale = addPeakBoundVariable();
  epigraph_columns_ = sensitivity_variables_;
  epigraph_columns_.push_back(bound_index_);
  torque_samples_.emplace("tau", s.limits.tau,
                          torqueGrid(static_cast<Eigen::Index>(epigraph_times_.size())),
                          epigraph_times_);
  tip_bound_.emplace("tip_bound", samplesInWindow(epigraph_times_, t0, t1), epigraph_times_, scale,
                     static_cast<int>(sensitivity_variables_.size()));
}

// s starts just above the start point's peak, so the start is feasible for the epigraph rows.
double PlanarFlexibleChainProblem::addPeakBoundVariable() {
  bound_index_ = static_cast<int>(variables_.size());
  variables_.push_back({kPeakBoundName, "m", "epigraph bound on the peak tip deflection (minimized)", 0.0,
                        kInfinity, 0.0});
  const Eigen::VectorXd x0 = PlanningProblem::startPoint();
  double start = 1.0;  // fallback when the start cannot be simulated: any s >= 0 is a valid start
  const PlanarFlexibleChainResponse r = simulate(x0, epigraph_times_);
  if (r.ok()) start = 1.01 * objectiveValue(x0, r, trajectory(x0).duration()) + 1e-9;
  variables_.back().start = start;
  // Rows (d² − s²)/(2 s_ref) ≈ d − s in metres near the optimum: a feasibility tolerance of 1e-6
  // then means 1 µm, above the integrator's noise and below any deflection that matters.
  return 1.0 / (2.0 * start);
}

void PlanarFlexibleChainProblem::buildVariables() {
  addGoalVariables();
  Eigen::VectorXd goal_starts(static_cast<Eigen::Index>(variables_.size()));
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    goal_starts[static_cast<Eigen::Index>(i)] = variables_[i].start;
  }
  const Eigen::VectorXd q_goal = goalPosture(goal_starts).q;
  via_index_ = static_cast<int>(variables_.size());
  if (bsplineOptions()) {
    addControlPointVariables(q_goal);
  } else {
    addViaVariables(q_goal);
  }
  addDurationVariables();
}

void PlanarFlexibleChainProblem::addGoalVariables() {
  const ProblemSpec& s = spec();
  if (s.goal.kind != GoalSpec::Kind::Cartesian) return;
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

// Via points on the straight joint line, timed as the rest-to-rest quintic.
void PlanarFlexibleChainProblem::addViaVariables(const Eigen::VectorXd& q_goal) {
  const ProblemSpec& s = spec();
  const int n = model_.nq();
  const Eigen::VectorXd durations = Eigen::Map<const Eigen::VectorXd>(
      s.trajectory.segment_durations.data(),
      static_cast<Eigen::Index>(s.trajectory.segment_durations.size()));
  const double total = durations.sum();
  double t_via = 0.0;
  for (int k = 0; k < s.trajectory.via_points; ++k) {
    t_via += durations[k];
    const double tau = t_via / total;
    const std::string via = "via" + std::to_string(k + 1) + ".";
    for (int j = 0; j < n; ++j) {
      const auto [lo, hi] = limitOr(s.limits.q, j, {-2 * kPi, 2 * kPi});
      const double start = s.start_q[j] + (q_goal[j] - s.start_q[j]) * restToRestShape(tau);
      variables_.push_back({via + jointName("q", j), "rad", "joint angle at via point", lo, hi,
                            std::clamp(start, lo, hi)});
    }
    for (int j = 0; j < n; ++j) {
      const auto [lo, hi] = limitOr(s.limits.qd, j, {-10.0, 10.0});
      const double start = (q_goal[j] - s.start_q[j]) * restToRestShapeRate(tau) / total;
      variables_.push_back({via + jointName("qd", j), "rad/s", "joint velocity at via point", lo, hi,
                            std::clamp(start, lo, hi)});
    }
  }
}

// cp<i>.q<j>, i = 3 .. N-4 (the control point's index, so that names match the hull rows'),
// point-major and joint fastest as the spline's layout.
void PlanarFlexibleChainProblem::addControlPointVariables(const Eigen::VectorXd& q_goal) {
  const ProblemSpec& s = spec();
  const BSplineTrajectoryOptions options = *bsplineOptions();
  for (int k = 0; k < options.interiorPoints(); ++k) {
    const int i = 3 + k;
    const double shape = restToRestShape(grevilleAbscissa(i, options));
    for (int j = 0; j < model_.nq(); ++j) {
      const auto [lo, hi] = limitOr(s.limits.q, j, {-2 * kPi, 2 * kPi});
      const double start = s.start_q[j] + (q_goal[j] - s.start_q[j]) * shape;
      variables_.push_back({"cp" + std::to_string(i) + "." + jointName("q", j), "rad",
                            "interior control point of the joint B-spline", lo, hi, std::clamp(start, lo, hi)});
    }
  }
}

void PlanarFlexibleChainProblem::addDurationVariables() {
  const ProblemSpec& s = spec();
  if (!s.trajectory.free_durations) return;
  duration_index_ = static_cast<int>(variables_.size());
  const auto [lo, hi] = s.trajectory.duration_bounds;
  for (int k = 0; k <= s.trajectory.via_points; ++k) {
    // jointName builds "T<k+1>" out of line: GCC 12's -Wrestrict misfires on the inlined concatenation.
    variables_.push_back({jointName("T", k), "s", "segment duration", lo, hi,
                          std::clamp(s.trajectory.segment_durations[static_cast<std::size_t>(k)], lo, hi)});
  }
}

std::optional<BSplineTrajectoryOptions> PlanarFlexibleChainProblem::bsplineOptions() const {
  return bsplineShape(spec());
}

// Rows: joint limits, torques (per sample or their peaks), reach margin, tip bounds, the residual
// limit (last, so that the other rows keep their places).
void PlanarFlexibleChainProblem::buildConstraints() {
  std::vector<double> lo, hi;
  const TermRows& torques = torque_samples_ ? torque_samples_->rows() : torque_peaks_.rows();
  appendRows(joint_limits_.rows(), constraint_names_, lo, hi);
  appendRows(torques, constraint_names_, lo, hi);
  if (spec().goal.kind == GoalSpec::Kind::Cartesian) {
    constraint_names_.push_back("reach_margin");
    lo.push_back(0.0);
    hi.push_back(kInfinity);
  }
  const int tip_rows = tip_bound_ ? tip_bound_->size() : 0;
  if (tip_bound_) appendRows(tip_bound_->rows(), constraint_names_, lo, hi);
  if (sections().residual_limit) {
    residual_limit_.emplace("residual_peak", *sections().residual_limit);
    appendRows(residual_limit_->rows(), constraint_names_, lo, hi);
  }
  scratch_rows_ = std::max({1, joint_limits_.size(), torques.size(), tip_rows});
  g_lower_ = Eigen::Map<Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  g_upper_ = Eigen::Map<Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
}

PlanarFlexibleChainProblem::GoalPosture PlanarFlexibleChainProblem::goalPosture(const Eigen::VectorXd& x) const {
  const GoalSpec& goal = spec().goal;
  if (goal.kind == GoalSpec::Kind::Joint) return {goal.q, kInfinity, Eigen::VectorXd::Zero(goal.q.size()), 0.0};
  const PlanarRedundantArm arm(linkLengths(model_));
  const double phi = redundancy_index_ >= 0 ? x[redundancy_index_] : goal.redundancy.value_or(0.0);
  ElbowBranch branch = goal.elbow == GoalSpec::Elbow::Down ? ElbowBranch::Down : ElbowBranch::Up;
  if (elbow_index_ >= 0) branch = x[elbow_index_] >= 0.0 ? ElbowBranch::Up : ElbowBranch::Down;
  const PlanarIkResult ik = arm.inverse(goal.position.x(), goal.position.y(), phi, branch);
  return {ik.q, ik.margin, ik.dq_dphi, ik.dmargin_dphi};
}

void PlanarFlexibleChainProblem::checkSize(const Eigen::VectorXd& x) const {
  if (x.size() != numVariables()) {
    throw std::invalid_argument("decision vector: expected " + std::to_string(numVariables()) +
                                " entries, got " + std::to_string(x.size()));
  }
}

TrajectoryParameters PlanarFlexibleChainProblem::trajectoryParameters(const Eigen::VectorXd& x) const {
  if (bsplineOptions()) {
    throw std::logic_error("trajectoryParameters: the problem's trajectory.form is bspline (use trajectory())");
  }
  checkSize(x);
  return trajectoryParameters(x, goalPosture(x));
}

PlanarFlexibleChainTrajectory PlanarFlexibleChainProblem::trajectory(const Eigen::VectorXd& x) const {
  checkSize(x);
  return trajectory(x, goalPosture(x));
}

PlanarFlexibleChainTrajectory PlanarFlexibleChainProblem::trajectory(const Eigen::VectorXd& x,
                                                                     const GoalPosture& goal) const {
  const std::optional<BSplineTrajectoryOptions> options = bsplineOptions();
  if (!options) return PlanarFlexibleChainTrajectory(QuarticQuinticTrajectory(trajectoryParameters(x, goal)));
  const int n = model_.nq();
  BSplineTrajectoryParameters p;
  p.q_start = spec().start_q;
  p.interior = Eigen::Map<const Eigen::MatrixXd>(x.data() + via_index_, n, options->interiorPoints());
  p.q_goal = goal.q;
  p.duration = duration_index_ >= 0 ? x[duration_index_] : spec().trajectory.segment_durations.front();
  return PlanarFlexibleChainTrajectory(BSplineTrajectory(*options, p));
}

TrajectoryParameters PlanarFlexibleChainProblem::trajectoryParameters(const Eigen::VectorXd& x,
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

const PlanarFlexibleChainSections& PlanarFlexibleChainProblem::sections() const {
  return planarFlexibleChainSections(spec());
}

double PlanarFlexibleChainProblem::simulatedDuration(const Eigen::VectorXd& x) const {
  return simulatedEnd(trajectory(x).duration());
}

double PlanarFlexibleChainProblem::simulatedEnd(double motion_end) const {
  double end = motion_end + sections().settle_time;
  if (sections().window) end = std::max(end, sections().window->second);
  return end;
}

std::pair<double, double> PlanarFlexibleChainProblem::objectiveWindow(const std::string& type,
                                                               double motion_end) const {
  const PlanarFlexibleChainSections& own = sections();
  if (type == "residual_vibration") return {motion_end, motion_end + own.settle_time};
  if (own.window) return *own.window;
  return {0.0, motion_end};
}

PlanarFlexibleChainResponse PlanarFlexibleChainProblem::simulate(const Eigen::VectorXd& x, const std::vector<double>& times,
                                         const PlanarFlexibleChainOutputOptions& outputs) const {
  PlanarFlexibleChainResponse out;
  simulateInto(trajectory(x), times, outputs, out);
  out.integration.states.resize(0, 0);
  return out;
}

void PlanarFlexibleChainProblem::simulateInto(const PlanarFlexibleChainTrajectory& trajectory,
                                      const std::vector<double>& times,
                                      const PlanarFlexibleChainOutputOptions& outputs, PlanarFlexibleChainResponse& out) const {
  const JointMotionFn motion = [&trajectory](double t, Eigen::Ref<Eigen::VectorXd> q,
                                             Eigen::Ref<Eigen::VectorXd> qd,
                                             Eigen::Ref<Eigen::VectorXd> qdd) {
    trajectory.evaluate(t, q, qd, qdd);
  };
  simulatePrescribedMotion(model_, motion, times, integrator_, outputs, out);
}

PlanarFlexibleChainOutputOptions PlanarFlexibleChainProblem::evaluationOutputs(std::size_t samples) const {
  const bool energy = std::any_of(objectives_.begin(), objectives_.end(),
                                  [](const WeightedObjective& o) { return o.type == "energy"; });
  if (energy) return {};
  PlanarFlexibleChainOutputOptions outputs;
  outputs.torque_samples = torqueGrid(static_cast<Eigen::Index>(samples));
  return outputs;
}

std::vector<Eigen::Index> PlanarFlexibleChainProblem::torqueGrid(Eigen::Index samples) const {
  const SimulationSpec& sim = spec().simulation;
  return constraintGrid(samples, sim.constraint_dt, sim.output_dt);
}

void PlanarFlexibleChainProblem::chainedSamples(const PlanarFlexibleChainResponse& r, double motion_end,
                                        std::vector<Eigen::Index>& tip,
                                        std::vector<Eigen::Index>& torque) const {
  const auto all = [&](std::vector<Eigen::Index>& samples) {
    for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(r.times.size()); ++k) samples.push_back(k);
  };
  if (torque_samples_) {
    torque.insert(torque.end(), torque_samples_->samples().begin(), torque_samples_->samples().end());
  } else if (torque_peaks_.size() > 0) {
    torque_peaks_.jacobianSamples(SampledSignal(r.times, viewOf(r.tau)), torqueGrid(r.tau.cols()),
                                  torque);
  }
  if (tip_bound_) tip.insert(tip.end(), tip_bound_->samples().begin(), tip_bound_->samples().end());
  if (residual_limit_) {
    const auto [t0, t1] = objectiveWindow("residual_vibration", motion_end);
    const Eigen::Index k = residual_limit_->jacobianSample(SampledSignal(r.times, viewOf(r.tip_deflection)),
                                                           samplesInWindow(r.times, t0, t1));
    if (k >= 0) tip.push_back(k);
  }
  if (form_ == ObjectiveForm::Epigraph) return;  // the objective is the bound s itself
  for (const WeightedObjective& o : objectives_) {
    if (std::holds_alternative<DurationTerm>(o.term)) continue;
    if (std::holds_alternative<EnergyTerm>(o.term)) {
      all(torque);
      continue;
    }
    const auto [t0, t1] = objectiveWindow(o.type, motion_end);
    const std::vector<Eigen::Index> window = samplesInWindow(r.times, t0, t1);
    if (const auto* peak = std::get_if<NormPeakTerm>(&o.term)) {
      const Eigen::Index k = peak->jacobianSample(SampledSignal(r.times, viewOf(r.tip_deflection)), window);
      if (k >= 0) tip.push_back(k);
    } else {
      tip.insert(tip.end(), window.begin(), window.end());
    }
  }
}

double PlanarFlexibleChainProblem::objectiveValue(const Eigen::VectorXd& x, const PlanarFlexibleChainResponse& r,
                                          double motion_end) const {
  double total = 0.0;
  for (const WeightedObjective& o : objectives_) {
    double value = 0.0;
    if (const auto* duration = std::get_if<DurationTerm>(&o.term)) {
      duration->evaluate(x, objectiveOutput(value, nullptr));
    } else {
      responseObjective(o, r, PlanarFlexibleChainSensitivities{}, motion_end, objectiveOutput(value, nullptr));
    }
    total += o.weight * value;
  }
  return total;
}

void PlanarFlexibleChainProblem::responseObjective(const WeightedObjective& o, const PlanarFlexibleChainResponse& r,
                                           const PlanarFlexibleChainSensitivities& ds, double motion_end,
                                           TermOutput out) const {
  if (const auto* energy = std::get_if<EnergyTerm>(&o.term)) {
    energy->evaluate(SampledSignal(r.times, viewOf(r.tau), ds.dtau), motion_end, out);
    return;
  }
  const auto [t0, t1] = objectiveWindow(o.type, motion_end);
  const std::vector<Eigen::Index> window = samplesInWindow(r.times, t0, t1);
  const SampledSignal tip(r.times, viewOf(r.tip_deflection), ds.dtip);
  if (const auto* rms = std::get_if<NormRmsTerm>(&o.term)) {
    rms->evaluate(tip, window, out);
  } else {
    std::get<NormPeakTerm>(o.term).evaluate(tip, window, out);
  }
}

// One evaluate() call: the trajectory, its response and, with gradients, ∂p/∂x and the
// sensitivities of the recorded histories (columns = sensitivity_variables_).
namespace {
// The histories of one thread's evaluations, reused by the next one (same shapes: no new pages).
struct EvaluationHistories {
  PlanarFlexibleChainResponse response;
  PlanarFlexibleChainSensitivities sensitivities;
};
EvaluationHistories& threadHistories() {
  thread_local EvaluationHistories histories;
  return histories;
}
}  // namespace

struct PlanarFlexibleChainProblem::Evaluation {
  Evaluation(const Eigen::VectorXd& point, bool with_gradients)
      : x(point),
        gradients(with_gradients),
        response(threadHistories().response),
        sensitivities(threadHistories().sensitivities) {}
  const Eigen::VectorXd& x;
  bool gradients = false;
  GoalPosture goal;  ///< the IK at x, computed once
  std::optional<PlanarFlexibleChainTrajectory> trajectory;
  double motion_end = 0.0;
  Eigen::MatrixXd P;  ///< ∂p/∂x, parameterCount() x Ns
  PlanarFlexibleChainResponse& response;
  PlanarFlexibleChainSensitivities& sensitivities;
  /// One term's Jacobian over the sensitivity columns (and s) before it is scattered into x's.
  Eigen::MatrixXd scratch;
};

Eigen::MatrixXd PlanarFlexibleChainProblem::trajectoryJacobian(const GoalPosture& goal) const {
  const int n = model_.nq();
  const std::optional<BSplineTrajectoryOptions> options = bsplineOptions();
  const int size = options ? BSplineParameterLayout{n, options->interiorPoints()}.size()
                           : TrajectoryParameterLayout{n, spec().trajectory.via_points}.size();
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(size, static_cast<Eigen::Index>(sensitivity_variables_.size()));
  for (Eigen::Index c = 0; c < P.cols(); ++c) {
    const int i = sensitivity_variables_[static_cast<std::size_t>(c)];
    if (i == redundancy_index_) {
      // q_goal sits at the same place in both layouts' order: right after the via / interior block.
      const int goal0 = options ? BSplineParameterLayout{n, options->interiorPoints()}.goal(0)
                                : TrajectoryParameterLayout{n, spec().trajectory.via_points}.goal(0);
      for (int j = 0; j < n; ++j) P(goal0 + j, c) = goal.dq_dphi[j];
    } else {
      P(trajectoryParameterOf(i), c) = 1.0;
    }
  }
  return P;
}

int PlanarFlexibleChainProblem::trajectoryParameterOf(int i) const {
  const int n = model_.nq();
  if (const std::optional<BSplineTrajectoryOptions> options = bsplineOptions()) {
    const BSplineParameterLayout layout{n, options->interiorPoints()};
    if (duration_index_ >= 0 && i >= duration_index_) return layout.duration();
    return layout.interior((i - via_index_) / n, (i - via_index_) % n);
  }
  const TrajectoryParameterLayout layout{n, spec().trajectory.via_points};
  if (duration_index_ >= 0 && i >= duration_index_) return layout.duration(i - duration_index_);
  const int k = (i - via_index_) / (2 * n);
  const int w = (i - via_index_) % (2 * n);
  return w < n ? layout.viaPosition(k, w) : layout.viaVelocity(k, w - n);
}

void PlanarFlexibleChainProblem::simulateWithSensitivities(const PlanarFlexibleChainTrajectory& trajectory,
                                                   const Eigen::MatrixXd& P,
                                                   const std::vector<double>& times,
                                                   const PlanarFlexibleChainOutputOptions& outputs,
                                                   PlanarFlexibleChainResponse& out,
                                                   PlanarFlexibleChainSensitivities& sensitivities) const {
  const Eigen::VectorXd p0 = trajectory.parameters();
  Eigen::VectorXd sigma;
  std::optional<PlanarFlexibleChainTrajectory> perturbed;

  ParametricJointMotion motion;
  motion.parameters = static_cast<int>(P.cols());
  motion.values = [&](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                      Eigen::Ref<Eigen::VectorXd> qdd) { trajectory.evaluate(t, q, qd, qdd); };
  motion.with_derivatives = [&](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::MatrixXd> dq,
                                Eigen::Ref<Eigen::MatrixXd> dqd, Eigen::Ref<Eigen::MatrixXd> dqdd) {
    trajectory.evaluateAlong(t, P, q, qd, qdd, dq, dqd, dqdd);
  };
  // For CVODES' difference quotients: the trajectory at p0 + P σ (rebuilt when σ changes).
  motion.perturbed = [&](const Eigen::VectorXd& s, double t, Eigen::Ref<Eigen::VectorXd> q,
                         Eigen::Ref<Eigen::VectorXd> qd, Eigen::Ref<Eigen::VectorXd> qdd) {
    if (!perturbed || sigma.size() != s.size() || sigma != s) {
      sigma = s;
      perturbed.emplace(trajectory.withParameters(p0 + P * s));
    }
    perturbed->evaluate(t, q, qd, qdd);
  };
  simulatePrescribedMotionWithSensitivities(model_, motion, times, integrator_, sensitivity_,
                                            outputs, out, sensitivities);
}

void PlanarFlexibleChainProblem::evaluateConstraints(Evaluation& e, NlpEvaluation& out) const {
  const PlanarFlexibleChainResponse& r = e.response;
  const PlanarFlexibleChainSensitivities& ds = e.sensitivities;
  int g = 0;
  // A term's m rows at row g; with gradients, its Jacobian over `columns` scattered into x's.
  const auto term = [&](int m, std::span<const int> columns, const auto& evaluate) {
    if (m == 0) return;
    auto value = out.constraints.segment(g, m);
    if (e.gradients) {
      auto by_column = e.scratch.topLeftCorner(m, static_cast<Eigen::Index>(columns.size()));
      evaluate(TermOutput(value, by_column));
      scatterColumns(by_column, columns, out.jacobian.middleRows(g, m));
    } else {
      evaluate(TermOutput(value));
    }
    g += m;
  };
  if (joint_limits_.size() > 0) {
    term(joint_limits_.size(), sensitivity_variables_,
         [&](TermOutput o) { joint_limits_.evaluate(*e.trajectory, e.P, o); });
  }
  const SampledSignal tau(r.times, viewOf(r.tau), ds.dtau);
  if (torque_samples_) {
    term(torque_samples_->size(), sensitivity_variables_,
         [&](TermOutput o) { torque_samples_->evaluate(tau, o); });
  } else if (torque_peaks_.size() > 0) {
    const std::vector<Eigen::Index> grid = torqueGrid(r.tau.cols());
    term(torque_peaks_.size(), sensitivity_variables_,
         [&](TermOutput o) { torque_peaks_.evaluate(tau, grid, o); });
  }
  if (spec().goal.kind == GoalSpec::Kind::Cartesian) {
    out.constraints[g] = e.goal.margin;
    if (e.gradients && redundancy_index_ >= 0) out.jacobian(g, redundancy_index_) = e.goal.dmargin_dphi;
    ++g;
  }
  if (tip_bound_) {
    const SampledSignal tip(r.times, viewOf(r.tip_deflection), ds.dtip);
    term(tip_bound_->size(), epigraph_columns_,
         [&](TermOutput o) { tip_bound_->evaluate(tip, e.x[bound_index_], o); });
  }
  if (residual_limit_) {
    const SampledSignal tip(r.times, viewOf(r.tip_deflection), ds.dtip);
    const auto [t0, t1] = objectiveWindow("residual_vibration", e.motion_end);
    const std::vector<Eigen::Index> window = samplesInWindow(r.times, t0, t1);
    term(1, sensitivity_variables_, [&](TermOutput o) { residual_limit_->evaluate(tip, window, o); });
  }
}

void PlanarFlexibleChainProblem::evaluateObjective(Evaluation& e, NlpEvaluation& out) const {
  if (form_ == ObjectiveForm::Epigraph) {
    out.objective = e.x[bound_index_];
    if (e.gradients) out.gradient[bound_index_] = 1.0;
    return;
  }
  if (!e.gradients) {
    out.objective = objectiveValue(e.x, e.response, e.motion_end);
    return;
  }
  // Σ w_i f_i: each response term's row over the sensitivity columns, scattered (added) into ∇f.
  out.objective = 0.0;
  const auto Ns = static_cast<Eigen::Index>(sensitivity_variables_.size());
  auto by_column = e.scratch.topLeftCorner(1, Ns);
  for (const WeightedObjective& o : objectives_) {
    double value = 0.0;
    if (const auto* duration = std::get_if<DurationTerm>(&o.term)) {
      Eigen::VectorXd gradient = Eigen::VectorXd::Zero(numVariables());
      duration->evaluate(e.x, objectiveOutput(value, &gradient));
      out.gradient += o.weight * gradient;
    } else {
      responseObjective(o, e.response, e.sensitivities, e.motion_end,
                        TermOutput(Eigen::Map<Eigen::VectorXd>(&value, 1), by_column));
      by_column *= o.weight;
      scatterColumns(by_column, sensitivity_variables_, gradientRow(out.gradient));
    }
    out.objective += o.weight * value;
  }
}

void PlanarFlexibleChainProblem::evaluate(const Eigen::VectorXd& x, bool want_gradients,
                                  NlpEvaluation& out) const {
  out.ok = true;
  out.error.clear();
  out.has_gradients = false;
  out.constraints.resize(numConstraints());
  try {
    checkSize(x);
    Evaluation e(x, want_gradients && exact_gradients_);
    e.goal = goalPosture(x);
    e.trajectory.emplace(trajectory(x, e.goal));
    e.motion_end = e.trajectory->duration();
    const std::vector<double> times = form_ == ObjectiveForm::Epigraph
                                          ? epigraph_times_
                                          : uniformTimes(simulatedEnd(e.motion_end), spec().simulation.output_dt);
    if (e.gradients) {
      e.P = trajectoryJacobian(e.goal);
      PlanarFlexibleChainOutputOptions outputs = evaluationOutputs(times.size());
      outputs.chained_samples = [&](const PlanarFlexibleChainResponse& r, std::vector<Eigen::Index>& tip,
                                    std::vector<Eigen::Index>& torque) {
        chainedSamples(r, e.motion_end, tip, torque);
      };
      simulateWithSensitivities(*e.trajectory, e.P, times, outputs, e.response, e.sensitivities);
      out.gradient.setZero(numVariables());
      out.jacobian.setZero(numConstraints(), numVariables());
      e.scratch.resize(scratch_rows_, static_cast<Eigen::Index>(sensitivity_variables_.size()) + 1);
    } else {
      simulateInto(*e.trajectory, times, evaluationOutputs(times.size()), e.response);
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

RunRecord PlanarFlexibleChainProblem::record(const Eigen::VectorXd& x) const {
  const ProblemSpec& s = spec();
  const int n = model_.nq();
  RunRecord rec;
  const PlanarFlexibleChainTrajectory motion = trajectory(x);
  const double motion_end = motion.duration();
  // The reporting window after arrival is simulated here only, never by evaluate().
  const double end = std::max(simulatedDuration(x), motion_end + sections().residual_window);
  const PlanarFlexibleChainResponse r = simulate(x, uniformTimes(end, s.simulation.output_dt));
  rec.ok = r.ok();
  rec.message = r.integration.message;
  rec.stats = r.integration.stats;
  rec.columns = {"t"};
  for (const char* prefix : {"q", "qd", "qdd", "tau"}) {
    for (int j = 0; j < n; ++j) rec.columns.push_back(jointName(prefix, j));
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
  addJointColumnLimits(s.limits, n, rec);
  if (K > 0) {
    for (int j = 0; j < n; ++j) rec.metrics["peak_abs_" + jointName("tau", j)] = r.tau.row(j).cwiseAbs().maxCoeff();
    rec.metrics["peak_tip_deflection"] = windowPeak(r, 0.0, motion_end);
    rec.metrics["objective"] = objectiveValue(x, r, motion_end);
    rec.metrics["residual_tip_deflection"] = windowPeak(r, motion_end, r.times.back());
    rec.metrics["residual_window"] = r.times.back() - motion_end;
    if (r.times.back() > motion_end) rec.spans.push_back({"settling window", motion_end, r.times.back()});
  }
  rec.table_metrics = {"peak_tip_deflection", "residual_tip_deflection"};
  if (bound_index_ >= 0) rec.metrics[kPeakBoundName] = x[bound_index_];
  rec.metrics["motion_duration"] = motion_end;
  rec.metrics["simulated_duration"] = r.times.empty() ? 0.0 : r.times.back();
  const double scale = drawing().deflection_scale;  // magnifies Φ: the drawn deflection is linear in it
  for (double t : frameTimes(9, motion_end, K > 0 ? r.times.back() : 0.0)) {
    const auto it = std::lower_bound(r.times.begin(), r.times.end(), t - 1e-12);
    if (it == r.times.end()) break;
    const Eigen::Index k = it - r.times.begin();
    rec.frames.push_back({r.times[static_cast<std::size_t>(k)],
                          {planarPolyline(armShape(model_, r.q.col(k), scale * r.phi.col(k)))}});
  }
  rec.targets.push_back(planarPoint(rigidEndpointPosition(model_, s.start_q)));
  rec.targets.push_back(planarPoint(rigidEndpointPosition(model_, motion.goal())));
  return rec;
}

}  // namespace flexplan
