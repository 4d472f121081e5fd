#include "bench/simulation_accuracy.hpp"

#include <cmath>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "integrators/rk4_integrator.hpp"
#include "planning/trajectory/sampling.hpp"

namespace flexplan::bench {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Tip deflection (2 x K) from an integration of (Φ, Φ̇), with the same per-sample work as
/// simulatePrescribedMotion() (q, q̇, q̈, τ and the tip), so both integrators are timed alike.
Eigen::Matrix2Xd tipHistory(const MotionCase& c, const IntegrationResult& r) {
  const FlexibleChainModel& model = *c.model;
  const int n = model.nq(), nf = model.nf();
  const Eigen::Index K = Eigen::Index(r.times.size());
  FlexibleChainData data(model);
  Eigen::VectorXd q(n), qd(n), qdd(n), tau(n), phidd(nf);
  Eigen::Matrix2Xd tip(2, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    c.motion(r.times[std::size_t(k)], q, qd, qdd);
    const auto phi = r.states.col(k).head(nf);
    if (c.torque_at[std::size_t(k)]) {
      prescribedMotion(model, data, q, qd, qdd, phi, r.states.col(k).tail(nf), phidd, tau);
    }
    tip.col(k) = endpointPosition(model, q, phi) - rigidEndpointPosition(model, q);
  }
  return tip;
}

/// The problem's model on its first k modes per link (k >= 1), made once per k.
const FlexibleChainModel& modalModel(const FlexibleChainModel& fe, int k) {
  static std::map<int, std::unique_ptr<FlexibleChainModel>> models;
  auto& model = models[k];
  if (!model) {
    FlexibleChainParams p = fe.params();
    p.model = ElasticModel::Modal;
    p.modes_per_link = k;
    model = std::make_unique<FlexibleChainModel>(p);
  }
  return *model;
}

/// Largest RK4 step whose error is <= target: halving from the output spacing until the error
/// is met, then 6 bisections on log h (bracket ratio 2 → 2^(1/64)). Above the stability limit of
/// the undamped element modes (|λ h| ≈ 2.8 on the imaginary axis) RK4 diverges: error inf.
void searchRk4Step(const MotionCase& c, const Eigen::Matrix2Xd& reference, AccuracyStudy& s) {
  auto error = [&](double h) {
    const TipRun run = runRk4(c, h);
    const double e = maxError(run, reference);
    s.trials.emplace_back(h, e);
    return std::make_pair(e, run.stats.steps);
  };
  const double target = s.bdf_error;
  double hi = c.times.size() > 1 ? c.times[1] - c.times[0] : 1e-3;
  auto [e_lo, steps_lo] = error(hi);
  double lo = hi, e_hi = e_lo;
  while (e_lo > target && lo > 1e-7) {
    hi = lo;
    e_hi = e_lo;
    lo = hi / 2.0;
    std::tie(e_lo, steps_lo) = error(lo);
  }
  if (e_lo > target) {
    s.message =
        fmt::format("RK4 did not reach the BDF error {:.3g} m down to h = {:.3g} s", target, lo);
    return;
  }
  for (int i = 0; i < 6 && hi > lo; ++i) {
    const double mid = std::sqrt(lo * hi);
    const auto [e, steps] = error(mid);
    if (e <= target) {
      lo = mid, e_lo = e, steps_lo = steps;
    } else {
      hi = mid, e_hi = e;
    }
  }
  s.rk4_step = lo;
  s.rk4_error = e_lo;
  s.rk4_steps = steps_lo;
  s.rk4_failing_step = hi;
  s.rk4_failing_error = e_hi;
}

}  // namespace

MotionCase startPointMotion(const PlanarFlexibleChainProblem& p) {
  const Eigen::VectorXd x = p.startPoint();
  MotionCase m;
  m.model = &p.model();
  m.trajectory = std::make_unique<QuarticQuinticTrajectory>(p.trajectoryParameters(x));
  const QuarticQuinticTrajectory* trajectory = m.trajectory.get();
  m.motion = [trajectory](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                          Eigen::Ref<Eigen::VectorXd> qdd) {
    trajectory->evaluate(t, q, qd, qdd);
  };
  m.times = uniformTimes(p.simulatedDuration(x), p.spec().simulation.output_dt);
  const PlanarFlexibleChainOutputOptions outputs = p.evaluationOutputs(m.times.size());
  m.torque_at.assign(m.times.size(), outputs.torque_samples.empty() ? 1 : 0);
  for (const Eigen::Index k : outputs.torque_samples) m.torque_at[std::size_t(k)] = 1;
  m.seed_options.rtol = p.spec().simulation.rtol;
  m.seed_options.atol = p.spec().simulation.atol;
  m.seed_options.max_steps = p.spec().simulation.max_steps;
  m.seed_options.max_order = 2;  // as PlanarFlexibleChainProblem: BDF2, A-stable on the element modes
  return m;
}

TipRun runBdf(const MotionCase& c, const IntegratorOptions& options) {
  PlanarFlexibleChainOutputOptions outputs;
  for (std::size_t k = 0; k < c.torque_at.size(); ++k) {
    if (c.torque_at[k]) outputs.torque_samples.push_back(Eigen::Index(k));
  }
  const PlanarFlexibleChainResponse r = simulatePrescribedMotion(*c.model, c.motion, c.times, options, outputs);
  return {r.tip_deflection, r.integration.stats, r.ok()};
}

TipRun runRk4(const MotionCase& c, double h) {
  PrescribedMotionOde ode(*c.model, c.motion);
  Rk4Options options;
  options.step = h;
  const IntegrationResult r =
      Rk4Integrator(options).integrate(ode, 0.0, Eigen::VectorXd::Zero(ode.size()), c.times);
  return {tipHistory(c, r), r.stats, r.ok()};
}

TipRun runConfig(const MotionCase& c, const SimulationConfig& config) {
  if (config.modes > 0) {
    MotionCase reduced;
    reduced.model = &modalModel(*c.model, config.modes);
    reduced.motion = c.motion;
    reduced.times = c.times;
    reduced.torque_at = c.torque_at;
    reduced.seed_options = c.seed_options;
    SimulationConfig fe = config;
    fe.modes = 0;
    return runConfig(reduced, fe);
  }
  PrescribedMotionOde ode(*c.model, c.motion, config.terms);
  IntegratorOptions options = c.seed_options;
  options.use_system_jacobian = config.exact_jacobian;
  options.max_order = config.max_order;
  options.method = config.method;
  if (config.sundials_solver) options.linear_solver = DenseLinearSolver::SundialsDense;
  if (config.sundials_vector_ops) options.vector_operations = VectorOperations::Sundials;
  options.first_order_elimination = !config.full_lu;
  options.rtol *= config.rtol_factor;
  options.atol *= config.atol_factor;
  const IntegrationResult r =
      CvodesIntegrator(options).integrate(ode, 0.0, Eigen::VectorXd::Zero(ode.size()), c.times);
  return {tipHistory(c, r), r.stats, r.ok()};
}

double maxError(const TipRun& run, const Eigen::Matrix2Xd& reference) {
  if (!run.ok || run.tip.cols() != reference.cols()) return kInf;
  const double e = (run.tip - reference).colwise().norm().maxCoeff();
  return std::isfinite(e) ? e : kInf;
}

AccuracyStudy runAccuracyStudy(const MotionCase& c) {
  AccuracyStudy s;
  IntegratorOptions tight = c.seed_options;
  tight.rtol = kReferenceRtol;
  tight.atol = kReferenceAtol;
  const TipRun reference = runBdf(c, tight);
  if (!reference.ok) {
    s.message = "the reference simulation failed";
    return s;
  }
  s.reference_peak = reference.tip.colwise().norm().maxCoeff();
  s.reference_steps = reference.stats.steps;
  const TipRun bdf = runBdf(c, c.seed_options);
  s.bdf_error = maxError(bdf, reference.tip);
  s.bdf_steps = bdf.stats.steps;
  if (!std::isfinite(s.bdf_error)) {
    s.message = "the BDF simulation at the seed tolerances failed";
    return s;
  }
  for (int k = 0; k < kConfigCount; ++k) {
    const TipRun run = runConfig(c, kConfigs[k]);
    s.config_error[k] = maxError(run, reference.tip);
    s.config_stats[k] = run.stats;
  }
  searchRk4Step(c, reference.tip, s);
  return s;
}

}  // namespace flexplan::bench
