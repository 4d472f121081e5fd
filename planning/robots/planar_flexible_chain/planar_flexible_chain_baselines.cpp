#include "planning/robots/planar_flexible_chain/planar_flexible_chain_baselines.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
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
  const double end = arrival + s.simulation.residual_window;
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

std::string hzList(const Posture& p) {
  std::string s;
  for (std::size_t i = 0; i < p.hz.size(); ++i)
    s += fmt::format("{}{:.3f} Hz (zeta {:.3g})", i ? ", " : "", p.hz[i], p.zeta[i]);
  return s;
}

}  // namespace

BaselineReport armBaselines(const ProblemSpec& spec, const BaselineQuery& query) {
  query.validate();
  if (!(spec.simulation.residual_window > 0.0)) {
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
  const TrajectoryParameters params = problem.trajectoryParameters(x);
  const double T = params.durations.sum();
  const int n = problem.model().nq();
  const Eigen::VectorXd q0 = params.q0, q1 = params.q_goal;
  const MotionSampler quintic = straightQuintic(q0, q1, T);

  BaselineReport report;
  report.problem_name = spec.name;
  report.columns = columns(n);
  report.signal_label = "tip deflection [mm]";
  report.shaded = std::pair<double, double>{T, T + spec.simulation.residual_window};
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
      run.plotted = p.name == "mid";
      report.runs.push_back(std::move(run));
    }
  }
  if (query.plan_x) {
    const QuarticQuinticTrajectory plan(params);
    const MotionSampler motion =
        [&plan](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) { plan.evaluate(t, q, qd, qdd); };
    report.runs.push_back(simulateRun(
        problem, motion, T, query.plan_label,
        fmt::format("the optimized quartic/quintic plan ({} via points)", params.viaPoints())));
  }
  report.notes.push_back(fmt::format("locked-joint modes shaped ({}): start {}; mid {}; goal {}",
                                     query.modes == 1 ? "the lowest" : "the two lowest",
                                     hzList(postures[0]), hzList(postures[1]),
                                     hzList(postures[2])));
  report.notes.push_back(
      fmt::format("every motion simulated with the problem's model to its arrival + {:g} s "
                  "(simulation.residual_window); residual = peak tip deflection in that window",
                  spec.simulation.residual_window));
  report.notes.push_back(
      "limits: q, qd, qdd on the output samples, tau against limits.tau; the plot shows the "
      "quintic, the shapers designed at the mid posture and the plan; shaded: the settling "
      "window after the quintic's arrival");
  return report;
}

}  // namespace flexplan
