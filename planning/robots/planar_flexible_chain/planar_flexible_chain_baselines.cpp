#include "planning/robots/planar_flexible_chain/planar_flexible_chain_baselines.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "planning/robots/planar_flexible_chain/planar_flexible_chain_problem.hpp"
#include "planning/trajectory/input_shaper.hpp"
#include "planning/trajectory/sampling.hpp"

namespace flexplan {
namespace {

struct Posture {
  std::string name;
  Eigen::VectorXd q;
  std::vector<double> hz;    ///< lowest locked-joint frequencies (the modes shaped)
  std::vector<double> zeta;  ///< their damping ratios
};

// The rest-to-rest quintic from q0 to q1 in T, held at q1 after.
MotionSampler straightQuintic(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double T) {
  return [q0, d = Eigen::VectorXd(q1 - q0), T](double t, Eigen::Ref<Eigen::VectorXd> q,
                                               Eigen::Ref<Eigen::VectorXd> qd,
                                               Eigen::Ref<Eigen::VectorXd> qdd) {
    const double tau = std::clamp(t / T, 0.0, 1.0);
    q = q0 + d * restToRestShape(tau);
    qd = d * (restToRestShapeRate(tau) / T);
    qdd = d * ((60 * tau - 180 * tau * tau + 120 * tau * tau * tau) / (T * T));
  };
}

Posture posture(const PlanarFlexibleChainProblem& problem, std::string name, const Eigen::VectorXd& q,
                int modes) {
  const std::vector<double> hz = naturalFrequencies(problem.model(), q, JointCondition::Locked);
  if (static_cast<int>(hz.size()) < modes) {
    throw std::invalid_argument(
        fmt::format("baselines: the model has {} elastic modes, {} asked", hz.size(), modes));
  }
  const FlexibleChainParams& p = problem.model().params();
  Posture out{std::move(name), q, {}, {}};
  for (int i = 0; i < modes; ++i) {
    const double omega = 2 * std::numbers::pi * hz[static_cast<std::size_t>(i)];
    out.hz.push_back(hz[static_cast<std::size_t>(i)]);
    out.zeta.push_back(std::min(p.damping_alpha / (2 * omega) + p.damping_beta * omega / 2, 0.99));
  }
  return out;
}

InputShaper shaperFor(ShaperType type, const Posture& p) {
  InputShaper s = designShaper(type, p.hz[0], p.zeta[0]);
  for (std::size_t i = 1; i < p.hz.size(); ++i)
    s = convolve(s, designShaper(type, p.hz[i], p.zeta[i]));
  return s;
}

// "qd2 9.1 > 8" for every joint quantity of `values` (n x K) outside its limits.
void checkLimits(const char* prefix, const Eigen::MatrixXd& values,
                 const std::vector<std::pair<double, double>>& limits, std::string& violations) {
  for (int j = 0; j < static_cast<int>(limits.size()) && j < values.rows(); ++j) {
    const auto [lo, hi] = limits[static_cast<std::size_t>(j)];
    const double max = values.row(j).maxCoeff(), min = values.row(j).minCoeff();
    const std::string name = jointName(prefix, j);
    if (max > hi)
      violations +=
          fmt::format("{}{} {:.3g} > {:.3g}", violations.empty() ? "" : ", ", name, max, hi);
    if (min < lo)
      violations +=
          fmt::format("{}{} {:.3g} < {:.3g}", violations.empty() ? "" : ", ", name, min, lo);
  }
}

double peakOn(const PlanarFlexibleChainResponse& r, double t0, double t1) {
  double peak = 0.0;
  for (std::size_t k = 0; k < r.times.size(); ++k) {
    if (r.times[k] >= t0 - 1e-12 && r.times[k] <= t1 + 1e-12)
      peak = std::max(peak, r.tip_deflection_norm[static_cast<Eigen::Index>(k)]);
  }
  return peak;
}

// Simulates a motion arriving at `arrival` to arrival + window and fills the run's values.
BaselineRun simulateRun(const PlanarFlexibleChainProblem& problem, const MotionSampler& motion,
                        double arrival, std::string name, std::string description) {
  const ProblemSpec& s = problem.spec();
  const JointMotionFn fn = [&motion](double t, Eigen::Ref<Eigen::VectorXd> q,
                                     Eigen::Ref<Eigen::VectorXd> qd,
                                     Eigen::Ref<Eigen::VectorXd> qdd) { motion(t, q, qd, qdd); };
  const double end = arrival + planarFlexibleChainSections(s).residual_window;
  const PlanarFlexibleChainResponse r = simulatePrescribedMotion(
      problem.model(), fn, uniformTimes(end, s.simulation.output_dt), problem.integratorOptions());
  BaselineRun run;
  run.name = std::move(name);
  run.description = std::move(description);
  run.ok = r.ok() && !r.times.empty() && r.times.back() >= end - 1e-9;
  run.message = r.integration.message;
  const int n = problem.model().nq();
  run.values = {peakOn(r, 0.0, arrival), peakOn(r, arrival, end), arrival};
  for (int j = 0; j < n; ++j)
    run.values.push_back(r.times.empty() ? NAN : r.tau.row(j).cwiseAbs().maxCoeff());
  if (!r.times.empty()) {
    checkLimits("q", r.q, s.limits.q, run.violations);
    checkLimits("qd", r.qd, s.limits.qd, run.violations);
    checkLimits("qdd", r.qdd, s.limits.qdd, run.violations);
    std::vector<std::pair<double, double>> tau;
    for (double t : s.limits.tau) tau.emplace_back(-t, t);
    checkLimits("tau", r.tau, tau, run.violations);
  }
  run.limits_respected = run.violations.empty();
  run.t =
      Eigen::Map<const Eigen::VectorXd>(r.times.data(), static_cast<Eigen::Index>(r.times.size()));
  run.signal = 1e3 * r.tip_deflection_norm;
  return run;
}

std::vector<BaselineColumn> columns(int n) {
  std::vector<BaselineColumn> c{
      {"peak_tip_deflection", "peak deflection in motion [mm]", 1e3, "{:.3f}"},
      {"residual_tip_deflection", "peak residual after arrival [mm]", 1e3, "{:.3f}"},
      {"motion_duration", "duration [s]", 1.0, "{:.3f}"}};
  for (int j = 0; j < n; ++j) {
    c.push_back({"peak_abs_" + jointName("tau", j), fmt::format("peak abs tau{} [N m]", j + 1), 1.0,
                 "{:.3f}"});
  }
  return c;
}

// The rest-to-rest quintic of `quintic_duration` from q0 to q1 convolved with `shaper`, simulated.
BaselineRun shapedQuinticRun(const PlanarFlexibleChainProblem& problem, const InputShaper& shaper,
                             const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double quintic_duration,
                             std::string name, std::string description) {
  const MotionSampler quintic = straightQuintic(q0, q1, quintic_duration);
  const ShapedMotion shaped(shaper, quintic, static_cast<int>(q0.size()));
  const MotionSampler motion = [&shaped](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                         Eigen::Ref<Eigen::VectorXd> qdd) { shaped.evaluate(t, q, qd, qdd); };
  return simulateRun(problem, motion, quintic_duration + shaper.duration(), std::move(name),
                     std::move(description));
}

// Simulated to the end, within limits.q, qd, qdd, tau and (when given) the residual limit.
bool acceptable(const BaselineRun& run, std::optional<double> residual_limit) {
  return run.ok && run.limits_respected && (!residual_limit || run.values[1] <= *residual_limit);
}

std::string shapedDescription(ShaperType type, const InputShaper& shaper, double quintic_duration,
                              const std::string& why) {
  return fmt::format("quintic of {:.3f} s * {} shaper (delay {:.3f} s) at the mid posture: {:.3f} s in all, {}",
                     quintic_duration, toString(type), shaper.duration(), quintic_duration + shaper.duration(), why);
}

// "<S>@equal": the shaped motion lasts the plan's T; not ok when the shaper's delay leaves no time.
BaselineRun equalDurationRun(const PlanarFlexibleChainProblem& problem, ShaperType type, const Posture& mid,
                             const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double T) {
  const InputShaper shaper = shaperFor(type, mid);
  const double quintic_duration = T - shaper.duration();
  std::string name = toString(type) + "@equal";
  if (!(quintic_duration > 1e-3)) {
    BaselineRun run;
    run.name = std::move(name);
    run.ok = false;
    run.plotted = false;
    run.values.assign(columns(static_cast<int>(q0.size())).size(), NAN);
    run.message = fmt::format("the shaper's delay {:.3f} s leaves no time for a quintic in the plan's {:.3f} s",
                              shaper.duration(), T);
    run.description = run.message;
    return run;
  }
  return shapedQuinticRun(problem, shaper, q0, q1, quintic_duration, std::move(name),
                          shapedDescription(type, shaper, quintic_duration, "the plan's duration"));
}

// "<S>@min-time": the shortest quintic (to 1 ms) whose shaped motion is acceptable(), found by
// growing a feasible upper end from the plan's T, shrinking an infeasible lower end, and bisecting.
BaselineRun minTimeRun(const PlanarFlexibleChainProblem& problem, ShaperType type, const Posture& mid,
                       const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double T,
                       std::optional<double> residual_limit) {
  const InputShaper shaper = shaperFor(type, mid);
  const std::string name = toString(type) + "@min-time";
  const auto trial = [&](double quintic_duration) {
    return shapedQuinticRun(problem, shaper, q0, q1, quintic_duration, name,
                            shapedDescription(type, shaper, quintic_duration, "the shortest within the limits"));
  };
  double hi = T;
  BaselineRun best = trial(hi);
  for (int grow = 0; grow < 6 && !acceptable(best, residual_limit); ++grow) best = trial(hi *= 2);
  if (!acceptable(best, residual_limit)) {
    best.limits_respected = false;
    best.description = fmt::format("no quintic up to {:.3g} s respects the limits with the {} shaper", hi, toString(type));
    return best;
  }
  double lo = hi / 2;
  for (int shrink = 0; shrink < 10; ++shrink, lo /= 2) {
    BaselineRun run = trial(lo);
    if (!acceptable(run, residual_limit)) break;
    best = std::move(run);
    hi = lo;
  }
  while (hi - lo > 1e-3) {
    const double middle = 0.5 * (lo + hi);
    BaselineRun run = trial(middle);
    if (acceptable(run, residual_limit)) {
      hi = middle;
      best = std::move(run);
    } else {
      lo = middle;
    }
  }
  return best;
}

std::string hzList(const Posture& p) {
  std::string s;
  for (std::size_t i = 0; i < p.hz.size(); ++i)
    s += fmt::format("{}{:.3f} Hz (zeta {:.3g})", i ? ", " : "", p.hz[i], p.zeta[i]);
  return s;
}

// A motion of the robustness study: its name, sampler and arrival.
struct StudiedMotion {
  std::string name;
  MotionSampler sampler;
  double arrival = 0.0;
};

double lowestFrequency(const FlexibleChainModel& model, const Eigen::VectorXd& q) {
  const std::vector<double> hz = naturalFrequencies(model, q, JointCondition::Locked);
  if (hz.empty()) throw std::invalid_argument("robustness: the model has no elastic modes");
  return hz.front();
}

RobustnessRow studyRow(const PlanarFlexibleChainProblem& variant, const StudiedMotion& motion, double window,
                       double end) {
  const JointMotionFn fn = [&motion](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                     Eigen::Ref<Eigen::VectorXd> qdd) { motion.sampler(t, q, qd, qdd); };
  const PlanarFlexibleChainResponse r = simulatePrescribedMotion(
      variant.model(), fn, uniformTimes(end, variant.spec().simulation.output_dt), variant.integratorOptions());
  RobustnessRow row;
  row.motion = motion.name;
  row.duration = motion.arrival;
  row.ok = r.ok() && !r.times.empty() && r.times.back() >= motion.arrival + window - 1e-9;
  row.message = r.integration.message;
  row.peak = peakOn(r, 0.0, motion.arrival);
  row.residual = peakOn(r, motion.arrival, motion.arrival + window);
  return row;
}

}  // namespace

RobustnessReport armRobustness(const ProblemSpec& nominal, const std::vector<RobustnessVariant>& variants,
                               const RobustnessQuery& query) {
  query.validate();
  if (variants.empty()) throw std::invalid_argument("robustness: no model variants to simulate");
  const double window = planarFlexibleChainSections(nominal).residual_window;
  if (!(window > 0.0)) {
    throw std::invalid_argument("simulation.residual_window: robustness needs a settling window > 0 s after arrival");
  }
  const PlanarFlexibleChainProblem problem(nominal, query.formulation);
  if (query.plan_x.size() != problem.numVariables()) {
    throw std::invalid_argument(fmt::format("robustness: the plan has {} variables, the problem {}",
                                            query.plan_x.size(), problem.numVariables()));
  }
  // The plan's own trajectory, whatever its form.
  const PlanarFlexibleChainTrajectory plan = problem.trajectory(query.plan_x);
  const double T = plan.duration();
  const Eigen::VectorXd q_mid = 0.5 * (plan.start() + plan.goal());
  const MotionSampler quintic = straightQuintic(plan.start(), plan.goal(), T);
  std::vector<StudiedMotion> motions{{query.plan_label,
                                      [&plan](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                              Eigen::Ref<Eigen::VectorXd> qdd) { plan.evaluate(t, q, qd, qdd); },
                                      T}};
  // The samplers refer to these: kept at stable addresses for the whole study.
  std::vector<std::unique_ptr<MotionSampler>> shortened;
  std::vector<std::unique_ptr<ShapedMotion>> shaped;
  std::vector<std::string> skipped;
  if (query.baselines) {
    motions.push_back({"quintic", quintic, T});
    const Posture mid = posture(problem, "mid", q_mid, query.modes);
    for (const ShaperType type : {ShaperType::ZV, ShaperType::ZVD, ShaperType::ZVDD, ShaperType::EI}) {
      const InputShaper shaper = shaperFor(type, mid);
      const MotionSampler* base = &quintic;
      if (query.equal_duration) {
        if (!(T - shaper.duration() > 1e-3)) {
          skipped.push_back(toString(type));
          continue;
        }
        shortened.push_back(std::make_unique<MotionSampler>(straightQuintic(plan.start(), plan.goal(), T - shaper.duration())));
        base = shortened.back().get();
      }
      shaped.push_back(std::make_unique<ShapedMotion>(shaper, *base, problem.model().nq()));
      const ShapedMotion* s = shaped.back().get();
      const double arrival = (query.equal_duration ? T - shaper.duration() : T) + shaper.duration();
      motions.push_back({toString(type) + (query.equal_duration ? "@equal" : ""),
                         [s](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                             Eigen::Ref<Eigen::VectorXd> qdd) { s->evaluate(t, q, qd, qdd); },
                         arrival});
    }
  }
  RobustnessReport report;
  report.problem_name = nominal.name;
  for (const StudiedMotion& m : motions) report.motions.push_back(m.name);
  const double nominal_hz = lowestFrequency(problem.model(), q_mid);
  // The plan's samples as its run record's (to max(simulated duration, arrival + window)), so that
  // the nominal model gives the run's own residual; the others to their arrival + window.
  const double plan_end = std::max(problem.simulatedDuration(query.plan_x), T + window);
  for (const RobustnessVariant& v : variants) {
    const PlanarFlexibleChainProblem variant(v.spec, query.formulation);
    const double ratio = lowestFrequency(variant.model(), q_mid) / nominal_hz;
    for (std::size_t m = 0; m < motions.size(); ++m) {
      RobustnessRow row = studyRow(variant, motions[m], window, m == 0 ? plan_end : motions[m].arrival + window);
      row.values = v.values;
      row.frequency_ratio = ratio;
      report.rows.push_back(std::move(row));
    }
  }
  report.reference_residual = NAN;
  if (query.baselines) {
    const RobustnessRow nominal_quintic = studyRow(problem, motions[1], window, T + window);
    report.reference_residual = nominal_quintic.residual;
  }
  report.notes.push_back(fmt::format(
      "each motion re-simulated on every variant (its joint trajectory fixed) to its arrival + {:g} s; residual = "
      "peak tip deflection in that window; frequency ratio = lowest locked-joint frequency at the mid posture, "
      "variant / nominal ({:.4g} Hz)",
      window, nominal_hz));
  if (query.baselines) {
    report.notes.push_back("the shapers are designed on the nominal model at the mid posture (" +
                           std::string(query.modes == 1 ? "the lowest mode" : "the two lowest modes") + ")" +
                           (query.equal_duration ? ", each on a quintic shortened by its delay: the plan's duration" : ""));
  }
  for (const std::string& name : skipped) {
    report.notes.push_back(name + "@equal left out: its delay leaves no time for a quintic in the plan's duration");
  }
  return report;
}

BaselineReport armBaselines(const ProblemSpec& spec, const BaselineQuery& query) {
  query.validate();
  if (!(planarFlexibleChainSections(spec).residual_window > 0.0)) {
    throw std::invalid_argument(
        "simulation.residual_window: baselines need a settling window > 0 s after arrival");
  }
  // Posed as the plan's optimizer poses it, so that a run folder's x fits.
  const PlanarFlexibleChainProblem problem(spec, query.formulation);
  const Eigen::VectorXd x = query.plan_x.value_or(problem.startPoint());
  if (x.size() != problem.numVariables()) {
    throw std::invalid_argument(fmt::format("baselines: the plan has {} variables, the problem {}",
                                            x.size(), problem.numVariables()));
  }
  const PlanarFlexibleChainTrajectory plan = problem.trajectory(x);  // whatever its form
  const double T = plan.duration();
  const int n = problem.model().nq();
  const Eigen::VectorXd q0 = plan.start(), q1 = plan.goal();
  const MotionSampler quintic = straightQuintic(q0, q1, T);

  BaselineReport report;
  report.problem_name = spec.name;
  report.columns = columns(n);
  report.signal_label = "tip deflection [mm]";
  report.shaded = std::pair<double, double>{T, T + planarFlexibleChainSections(spec).residual_window};
  report.runs.push_back(
      simulateRun(problem, quintic, T, "quintic",
                  fmt::format("straight joint line, rest-to-rest quintic in {:g} s", T)));
  const std::vector<Posture> postures{posture(problem, "start", q0, query.modes),
                                      posture(problem, "mid", 0.5 * (q0 + q1), query.modes),
                                      posture(problem, "goal", q1, query.modes)};
  for (const ShaperType type :
       {ShaperType::ZV, ShaperType::ZVD, ShaperType::ZVDD, ShaperType::EI}) {
    for (const Posture& p : postures) {
      const ShapedMotion shaped(shaperFor(type, p), quintic, n);
      const MotionSampler motion =
          [&shaped](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                    Eigen::Ref<Eigen::VectorXd> qdd) { shaped.evaluate(t, q, qd, qdd); };
      const double delay = shaped.shaper().duration();
      BaselineRun run = simulateRun(
          problem, motion, T + delay, toString(type) + "@" + p.name,
          fmt::format("quintic * {} shaper ({} impulses, delay {:.3f} s) on {} at the {} posture",
                      toString(type), shaped.shaper().times.size(), delay, hzList(p), p.name));
      run.plotted = p.name == "mid" && !query.equal_duration;
      report.runs.push_back(std::move(run));
    }
  }
  const std::optional<double> residual_limit = planarFlexibleChainSections(spec).residual_limit;
  for (const ShaperType type : {ShaperType::ZV, ShaperType::ZVD, ShaperType::ZVDD, ShaperType::EI}) {
    if (query.equal_duration) report.runs.push_back(equalDurationRun(problem, type, postures[1], q0, q1, T));
  }
  for (const ShaperType type : {ShaperType::ZV, ShaperType::ZVD, ShaperType::ZVDD, ShaperType::EI}) {
    if (!query.min_time) break;
    BaselineRun run = minTimeRun(problem, type, postures[1], q0, q1, T, residual_limit);
    run.plotted = false;
    report.runs.push_back(std::move(run));
  }
  if (query.plan_x) {
    const MotionSampler motion =
        [&plan](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) { plan.evaluate(t, q, qd, qdd); };
    report.runs.push_back(simulateRun(
        problem, motion, T, query.plan_label,
        "the optimized " + plan.describe()));
  }
  report.notes.push_back(fmt::format("locked-joint modes shaped ({}): start {}; mid {}; goal {}",
                                     query.modes == 1 ? "the lowest" : "the two lowest",
                                     hzList(postures[0]), hzList(postures[1]),
                                     hzList(postures[2])));
  report.notes.push_back(
      fmt::format("every motion simulated with the problem's model to its arrival + {:g} s "
                  "(simulation.residual_window); residual = peak tip deflection in that window",
                  planarFlexibleChainSections(spec).residual_window));
  report.notes.push_back(
      "limits: q, qd, qdd on the output samples, tau against limits.tau; the plot shows the "
      "quintic, the shapers designed at the mid posture and the plan; shaded: the settling "
      "window after the quintic's arrival");
  if (query.equal_duration) {
    report.notes.push_back(fmt::format("<S>@equal: the shaper on a quintic shortened by its delay, so that the "
                                       "shaped motion lasts the plan's {:.3f} s (these are the ones plotted)", T));
  }
  if (query.min_time) {
    report.notes.push_back(fmt::format(
        "<S>@min-time: the shortest shaped quintic (1 ms) within limits.q, qd, qdd, tau{}",
        residual_limit ? fmt::format(" and a residual <= limits.residual {:.3g} mm", 1e3 * *residual_limit) : ""));
  }
  return report;
}

}  // namespace flexplan
