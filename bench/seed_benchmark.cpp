// Benchmarks of the flagship case, problems/yue2002-frm3.yaml (Yue et al. 2002), each against a
// baseline measured in the same run; a ratio table follows the Google Benchmark output.
//   (a) one simulation: problem.evaluate(x0, false) at the start point
//   (b) simulation + forward sensitivities: evaluate(x0, true) with simulation.gradient =
//       sensitivity
//   (c) gradient + Jacobian by central finite differences (FiniteDifferenceGradients, relative
//       step 1e-3 = the problem file's fd_step, one thread): 2n + 1 simulations
//   (d) CVODES BDF2 at the file's tolerances vs fixed-step RK4 at the same maximum error of the tip
//       deflection history, both measured against a BDF2 reference at rtol 1e-10, and the lever
//       table (a'): one simulation per speed-up configuration (simulation_accuracy.hpp)
//   (e) the GA (population 24, 200 generations) vs Ipopt with sensitivities
//       (obj_scaling_factor 100) until the best feasible point Ipopt has evaluated reaches the
//       GA's final objective F_GA
//   (f) the file's own solve (its SLSQP) on finite elements and on the fast configuration;
//   (g) the GA at 200 generations on the fast configuration
// Ratios use CPU time: every measured run is single-threaded (GA: FLEXPLAN_BENCH_THREADS = 1), and
// on a shared machine the wall time mostly measures the other users. (e) uses the process CPU
// clock (std::clock) around the GA and up to the Ipopt iteration that reaches F_GA.
// Counters hold only values >= 1 (scaled units): Google Benchmark 1.7's console garbles smaller
// ones. Environment: FLEXPLAN_BENCH_QUICK=1 (20 generations in (e)); FLEXPLAN_BENCH_PROBLEM
// (another flexible-arm problem file); FLEXPLAN_BENCH_THREADS (GA evaluation threads, default 1:
// the comparison is per core).
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "bench/simulation_accuracy.hpp"
#include "dynamics/flexible_chain/flexible_chain.hpp"
#include "integrators/cvodes_integrator.hpp"
#include "integrators/ode_system.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/nlp/nlp_tools.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_simulation.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_problem.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace {

using namespace flexplan;
using namespace flexplan::bench;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ------------------------------------------------------------------------------------ settings

std::string envOr(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}
bool quickMode() { return envOr("FLEXPLAN_BENCH_QUICK", "0") == "1"; }
std::string problemPath() { return envOr("FLEXPLAN_BENCH_PROBLEM", FLEXPLAN_BENCH_SEED_PROBLEM); }
long gaThreads() { return std::stol(envOr("FLEXPLAN_BENCH_THREADS", "1")); }

constexpr long kGaPopulation = 24;  // the flagship case's GA settings
long gaGenerations() { return quickMode() ? 20 : 200; }
constexpr double kFdStep = 1e-3;          // the problem file's fd_step

ProblemSpec seedSpec(const std::vector<std::string>& overrides) {
  return loadProblemFile(problemPath(), overrides);
}

/// Runs `body`; an exception becomes the benchmark's error instead of ending the program.
template <class Body>
void guarded(benchmark::State& state, Body&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

// -------------------------------------------------------------- the flagship problem, posed twice

struct SeedProblems {
  std::unique_ptr<PlanarFlexibleChainProblem> values;         ///< simulation.gradient = finite_difference
  std::unique_ptr<PlanarFlexibleChainProblem> sensitivities;  ///< = sensitivity (null if not accepted)
  std::string sensitivity_error;
  /// The same two on the modal model (modalOverrides()), and its sensitivities with the
  /// sensitivities in CVODES' error test (the problem files' default leaves them out).
  std::unique_ptr<PlanarFlexibleChainProblem> modal_values, modal_sensitivities, modal_error_controlled;
  /// Both models' sensitivities by the staggered corrector (the default is the simultaneous one).
  std::unique_ptr<PlanarFlexibleChainProblem> staggered, modal_staggered;
};

/// The fast configuration: k = 2 modes per link, integrated by the trapezoidal rule (CVODES
/// Adams, order 2) at rtol kModalRtol, atol kModalAtol. The trapezoid does not damp the resolved
/// vibration as BDF2 does, so at ten times the file's rtol its tip error is still under 5 µm (the
/// lever table shows BDF2's at several tolerances).
constexpr int kModalModes = 2;
constexpr double kModalRtol = 1e-4;
constexpr double kModalAtol = 2e-7;
std::vector<std::string> modalOverrides() {
  return {"robot.model=modal", fmt::format("robot.modes_per_link={}", kModalModes),
          "simulation.method=adams", fmt::format("simulation.rtol={:g}", kModalRtol),
          fmt::format("simulation.atol={:g}", kModalAtol)};
}
std::string modalName() {
  return fmt::format("modal k = {}, trapezoid, rtol {:g}, atol {:g}", kModalModes, kModalRtol,
                     kModalAtol);
}
std::vector<std::string> withModal(std::vector<std::string> sets) {
  for (const std::string& s : modalOverrides()) sets.push_back(s);
  return sets;
}

const SeedProblems& seedProblems() {
  static const SeedProblems problems = [] {
    SeedProblems p;
    p.values =
        std::make_unique<PlanarFlexibleChainProblem>(seedSpec({"simulation.gradient=finite_difference"}));
    try {
      p.sensitivities =
          std::make_unique<PlanarFlexibleChainProblem>(seedSpec({"simulation.gradient=sensitivity"}));
    } catch (const std::exception& e) {
      p.sensitivity_error = e.what();
    }
    p.modal_values = std::make_unique<PlanarFlexibleChainProblem>(
        seedSpec(withModal({"simulation.gradient=finite_difference"})));
    p.modal_sensitivities = std::make_unique<PlanarFlexibleChainProblem>(
        seedSpec(withModal({"simulation.gradient=sensitivity"})));
    p.modal_error_controlled = std::make_unique<PlanarFlexibleChainProblem>(seedSpec(withModal(
        {"simulation.gradient=sensitivity", "simulation.sensitivity.error_control=true"})));
    const std::vector<std::string> staggered{"simulation.gradient=sensitivity",
                                             "simulation.sensitivity.method=staggered"};
    p.staggered = std::make_unique<PlanarFlexibleChainProblem>(seedSpec(staggered));
    p.modal_staggered = std::make_unique<PlanarFlexibleChainProblem>(seedSpec(withModal(staggered)));
    return p;
  }();
  return problems;
}

/// Why (b) cannot run, or empty.
std::string sensitivitiesUnavailable() {
  const SeedProblems& p = seedProblems();
  if (!p.sensitivities) return "simulation.gradient = sensitivity rejected: " + p.sensitivity_error;
  if (!p.sensitivities->providesGradients())
    return "the arm problem provides no gradients yet (providesGradients() false)";
  return {};
}

// ------------------------------------------------------------------------------- (a), (b), (c)

void BM_A_Simulation(benchmark::State& state) {
  guarded(state, [&] {
    const PlanarFlexibleChainProblem& p =
        state.range(0) ? *seedProblems().modal_values : *seedProblems().values;
    const Eigen::VectorXd x = p.startPoint();
    NlpEvaluation e;
    for (auto _ : state) {
      p.evaluate(x, false, e);
      // A pointer: Google Benchmark 1.7's DoNotOptimize(double&) can corrupt the value under GCC
      // (a known bug of that version).
      benchmark::DoNotOptimize(e.constraints.data());
    }
    if (!e.ok) state.SkipWithError(("simulation failed: " + e.error).c_str());
    state.counters["objective_um"] = 1e6 * e.objective;
  });
}

void BM_B_SimulationWithSensitivities(benchmark::State& state) {
  const std::string why = sensitivitiesUnavailable();
  if (!why.empty()) {
    state.SkipWithError(("(b) unavailable: " + why).c_str());
    return;
  }
  guarded(state, [&] {
    const SeedProblems& problems = seedProblems();
    const PlanarFlexibleChainProblem* variants[] = {
        problems.sensitivities.get(), problems.modal_sensitivities.get(),
        problems.modal_error_controlled.get(), problems.staggered.get(),
        problems.modal_staggered.get()};
    const PlanarFlexibleChainProblem& p = *variants[state.range(0)];
    const Eigen::VectorXd x = p.startPoint();
    NlpEvaluation e;
    for (auto _ : state) {
      p.evaluate(x, true, e);
      benchmark::DoNotOptimize(e.gradient.data());
    }
    if (!e.ok) state.SkipWithError(("evaluation failed: " + e.error).c_str());
  });
}

void BM_C_FiniteDifferenceGradient(benchmark::State& state) {
  guarded(state, [&] {
    const PlanarFlexibleChainProblem& p = *seedProblems().values;
    const FiniteDifferenceGradients fd(p, {1, kFdStep});
    const Eigen::VectorXd x = p.startPoint();
    NlpEvaluation e;
    for (auto _ : state) {
      fd.evaluate(x, true, e);
      benchmark::DoNotOptimize(e.gradient.data());
    }
    if (!e.ok) state.SkipWithError(("evaluation failed: " + e.error).c_str());
    state.counters["simulations"] = double(fd.innerEvaluations()) / double(state.iterations());
  });
}

// ----------------------------------------------------------------------------------------- (d)

/// The start point's motion and the accuracy study on it, made once.
const bench::MotionCase& motionCase() {
  static const bench::MotionCase c = bench::startPointMotion(*seedProblems().values);
  return c;
}
const bench::AccuracyStudy& accuracyStudy() {
  static const bench::AccuracyStudy study = bench::runAccuracyStudy(motionCase());
  return study;
}

void BM_D_Bdf(benchmark::State& state) {
  guarded(state, [&] {
    const AccuracyStudy& s = accuracyStudy();
    if (!s.message.empty()) return state.SkipWithError(s.message.c_str());
    const MotionCase& c = motionCase();
    for (auto _ : state) benchmark::DoNotOptimize(runBdf(c, c.seed_options).tip.data());
    state.counters["error_nm"] = 1e9 * s.bdf_error;
    state.counters["steps"] = double(s.bdf_steps);
  });
}

void BM_D_Rk4EqualError(benchmark::State& state) {
  guarded(state, [&] {
    const AccuracyStudy& s = accuracyStudy();
    if (!s.message.empty()) return state.SkipWithError(s.message.c_str());
    const MotionCase& c = motionCase();
    for (auto _ : state) benchmark::DoNotOptimize(runRk4(c, s.rk4_step).tip.data());
    state.counters["error_nm"] = 1e9 * s.rk4_error;
    state.counters["steps"] = double(s.rk4_steps);
    state.counters["h_us"] = 1e6 * s.rk4_step;
  });
}

void BM_A_Lever(benchmark::State& state) {
  guarded(state, [&] {
    const AccuracyStudy& s = accuracyStudy();
    if (!s.message.empty()) return state.SkipWithError(s.message.c_str());
    const MotionCase& c = motionCase();
    const SimulationConfig& config = kConfigs[state.range(0)];
    for (auto _ : state) benchmark::DoNotOptimize(runConfig(c, config).tip.data());
    state.SetLabel(config.name);
    state.counters["error_nm"] = 1e9 * s.config_error[state.range(0)];
    state.counters["steps"] = double(s.config_stats[state.range(0)].steps);
  });
}

// ----------------------------------------------------------------------------------------- (e)

double cpuSeconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

struct GaOutcome {
  bool ran = false;
  double cpu_s = 0.0;  ///< process CPU time of the run
  SolveResult result;
};
GaOutcome g_ga;

/// Forwards to a problem and watches every evaluation for the first feasible point (violation <=
/// tol) with objective <= target: the solver's best feasible objective reaches the target then,
/// whether that point became an iterate or was only tried by a line search. Single-threaded use.
class TargetWatch final : public NlpProblem {
 public:
  TargetWatch(const NlpProblem& inner, double target, double tol)
      : inner_(inner), bounds_(ProblemBounds::of(inner)), target_(target), tol_(tol) {}

  std::string name() const override { return inner_.name(); }
  int numVariables() const override { return inner_.numVariables(); }
  int numConstraints() const override { return inner_.numConstraints(); }
  Eigen::VectorXd lowerBounds() const override { return bounds_.x_lo; }
  Eigen::VectorXd upperBounds() const override { return bounds_.x_hi; }
  Eigen::VectorXd startPoint() const override { return inner_.startPoint(); }
  Eigen::VectorXd constraintLower() const override { return bounds_.g_lo; }
  Eigen::VectorXd constraintUpper() const override { return bounds_.g_hi; }
  std::vector<std::string> variableNames() const override { return inner_.variableNames(); }
  std::vector<std::string> constraintNames() const override { return inner_.constraintNames(); }
  bool providesGradients() const override { return inner_.providesGradients(); }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    inner_.evaluate(x, want_gradients, out);
    ++evaluations_;
    if (reached_ || !out.ok || out.objective > target_ || bounds_.violation(x, out) > tol_) return;
    reached_ = true;
    wall_to_target_ = secondsSince(wall0_);
    cpu_to_target_ = cpuSeconds() - cpu0_;
    objective_at_ = out.objective;
    evaluations_at_ = evaluations_;
  }

  /// Restarts the clocks (call right before the solve).
  void start() {
    wall0_ = std::chrono::steady_clock::now();
    cpu0_ = cpuSeconds();
  }
  bool reached() const { return reached_; }
  double wallToTarget() const { return wall_to_target_; }
  double cpuToTarget() const { return cpu_to_target_; }
  double objectiveAt() const { return objective_at_; }
  long evaluationsAt() const { return evaluations_at_; }

 private:
  const NlpProblem& inner_;
  ProblemBounds bounds_;
  double target_, tol_;
  std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  double cpu0_ = 0.0;
  mutable bool reached_ = false;
  mutable long evaluations_ = 0, evaluations_at_ = 0;
  mutable double wall_to_target_ = 0.0, cpu_to_target_ = 0.0, objective_at_ = 0.0;
};

/// A gradient solve watched for a target objective (TargetWatch).
struct WatchedOutcome {
  bool ran = false;
  std::string unavailable;
  bool reached = false;
  double time_to_target = 0.0;  ///< wall s, from the start to the first feasible point <= target
  double cpu_to_target = 0.0;   ///< process CPU s, the same span
  double objective_at = 0.0;
  long evaluations_at = 0;
  SolveResult result;

  /// Keeps what `watch` saw and reports the solve's objective and evaluations as counters.
  void record(const TargetWatch& watch, benchmark::State& state) {
    ran = true;
    reached = watch.reached();
    time_to_target = watch.wallToTarget();
    cpu_to_target = watch.cpuToTarget();
    objective_at = watch.objectiveAt();
    evaluations_at = watch.evaluationsAt();
    state.counters["objective_um"] = 1e6 * result.objective;
    state.counters["evaluations"] = double(result.evaluations);
  }
};
WatchedOutcome g_ipopt;

void BM_E_Ga(benchmark::State& state) {
  guarded(state, [&] {
    const ProblemSpec spec =
        seedSpec({"simulation.gradient=finite_difference", "optimizer.name=ga",
                  fmt::format("optimizer.options={{population: {}, generations: {}, threads: {}}}",
                              kGaPopulation, gaGenerations(), gaThreads())});
    const PlanarFlexibleChainProblem problem(spec);
    for (auto _ : state) {
      const double cpu0 = cpuSeconds();
      g_ga.result = solve(problem, spec.optimizer);
      g_ga.cpu_s = cpuSeconds() - cpu0;
    }
    g_ga.ran = true;
    if (!isSuccess(g_ga.result.status))
      return state.SkipWithError(
          fmt::format("GA: {}: {}", toString(g_ga.result.status), g_ga.result.message).c_str());
    state.counters["objective_um"] = 1e6 * g_ga.result.objective;
    state.counters["evaluations"] = double(g_ga.result.evaluations);
  });
}

void BM_E_IpoptToGaObjective(benchmark::State& state) {
  if (!g_ga.ran || !isSuccess(g_ga.result.status)) {
    g_ipopt.unavailable = "needs a successful GA run first (BM_E_Ga)";
    return state.SkipWithError(("(e) " + g_ipopt.unavailable).c_str());
  }
  const std::string why = sensitivitiesUnavailable();
  if (!why.empty()) {
    g_ipopt.unavailable = "Ipopt with sensitivities: " + why;
    return state.SkipWithError(("(e) unavailable: " + g_ipopt.unavailable).c_str());
  }
  guarded(state, [&] {
    // obj_scaling_factor 100 as in the flagship case's Ipopt run (scripts/solve-seed-all.sh,
    // docs/planar_flexible_chain.md): with Ipopt's default scaling of the epigraph objective
    // (s ≈ 7e-3 m) it stayed at the start point (measured: 300 iterations, 4 296 evaluations).
    const ProblemSpec spec =
        seedSpec({"simulation.gradient=sensitivity", "optimizer.name=ipopt",
                  "optimizer.options={max_iter: 100, obj_scaling_factor: 100.0}"});
    const PlanarFlexibleChainProblem problem(spec);
    TargetWatch watch(problem, g_ga.result.objective, spec.optimizer.max_violation);
    for (auto _ : state) {
      watch.start();
      // Stops at the first iteration after the target was reached: the comparison needs no more.
      g_ipopt.result =
          solve(watch, spec.optimizer, [&](const HistoryEntry&) { return !watch.reached(); });
    }
    g_ipopt.record(watch, state);
  });
}

/// The problem file's own solve (its optimizer and options: SLSQP with exact gradients, 40
/// evaluations), from the start point.
struct SeedSolveOutcome {
  bool ran = false;
  double cpu_s = 0.0;
  SolveResult result;
};
SeedSolveOutcome g_seed_solve[2];  ///< finite elements, modal

void BM_F_SeedSolve(benchmark::State& state) {
  guarded(state, [&] {
    SeedSolveOutcome& out = g_seed_solve[state.range(0)];
    const ProblemSpec spec =
        seedSpec(state.range(0) ? modalOverrides() : std::vector<std::string>{});
    // The form the solver asks for, as `flexplan solve` poses it (SLSQP: the epigraph).
    const PlanarFlexibleChainProblem problem(spec, formulationFor(spec.optimizer.name));
    for (auto _ : state) {
      const double cpu0 = cpuSeconds();
      out.result = solve(problem, spec.optimizer);
      out.cpu_s = cpuSeconds() - cpu0;
    }
    out.ran = true;
    state.counters["objective_um"] = 1e6 * out.result.objective;
    state.counters["evaluations"] = double(out.result.evaluations);
  });
}

/// The GA of (e) on the modal model, its full 200 generations on both cores (wall time is what a
/// user waits for; CPU time is reported too).
GaOutcome g_ga_modal;
constexpr int kGaModalThreads = 2;

void BM_G_GaModal(benchmark::State& state) {
  guarded(state, [&] {
    const ProblemSpec spec = seedSpec(
        withModal({"simulation.gradient=finite_difference", "optimizer.name=ga",
                   fmt::format("optimizer.options={{population: {}, generations: {}, threads: {}}}",
                               kGaPopulation, 200, kGaModalThreads)}));
    const PlanarFlexibleChainProblem problem(spec);
    for (auto _ : state) {
      const double cpu0 = cpuSeconds();
      g_ga_modal.result = solve(problem, spec.optimizer);
      g_ga_modal.cpu_s = cpuSeconds() - cpu0;
    }
    g_ga_modal.ran = true;
    state.counters["objective_um"] = 1e6 * g_ga_modal.result.objective;
    state.counters["evaluations"] = double(g_ga_modal.result.evaluations);
  });
}

/// The modal solve of (f) again, watched for the first feasible point at or below the modal
/// GA's final objective (g): the GA-time / gradient-solver-time ratio at equal objective.
WatchedOutcome g_slsqp_modal;

void BM_H_SlsqpToGaModalObjective(benchmark::State& state) {
  if (!g_ga_modal.ran || !isSuccess(g_ga_modal.result.status)) {
    g_slsqp_modal.unavailable = "needs a successful modal GA run first (BM_G_GaModal)";
    return state.SkipWithError(("(h) " + g_slsqp_modal.unavailable).c_str());
  }
  guarded(state, [&] {
    const ProblemSpec spec = seedSpec(modalOverrides());
    const PlanarFlexibleChainProblem problem(spec, formulationFor(spec.optimizer.name));
    TargetWatch watch(problem, g_ga_modal.result.objective, spec.optimizer.max_violation);
    for (auto _ : state) {
      watch.start();
      g_slsqp_modal.result = solve(watch, spec.optimizer);
    }
    g_slsqp_modal.record(watch, state);
  });
}

BENCHMARK(BM_A_Simulation)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_B_SimulationWithSensitivities)
    ->DenseRange(0, 4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_C_FiniteDifferenceGradient)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_A_Lever)
    ->DenseRange(0, kConfigCount - 1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_D_Bdf)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_D_Rk4EqualError)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_F_SeedSolve)->DenseRange(0, 1)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_G_GaModal)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_H_SlsqpToGaModalObjective)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_E_Ga)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_E_IpoptToGaObjective)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// ------------------------------------------------------------------------------ the ratio table

struct Timing {
  double seconds = 0.0;  ///< CPU time per iteration (main thread)
  double real_seconds = 0.0;
  bool error = false;
  std::string message;
};

/// The console output as usual, plus each benchmark's time per iteration by function name.
class CollectingReporter final : public benchmark::ConsoleReporter {
 public:
  // A reporter given to RunSpecifiedBenchmarks() does not see --benchmark_color: colour only on
  // a terminal, so files written through tee stay plain.
  CollectingReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      const std::string& name = r.run_name.function_name;
      Timing& t = timings_[r.run_name.args.empty() ? name : name + "/" + r.run_name.args];
      t.seconds = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
      t.real_seconds = r.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
      t.error = r.error_occurred;
      t.message = r.error_message;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  const Timing* find(const std::string& name) const {
    const auto it = timings_.find(name);
    return it == timings_.end() || it->second.error ? nullptr : &it->second;
  }
  std::string why(const std::string& name) const {
    const auto it = timings_.find(name);
    return it == timings_.end() ? "not run" : it->second.message;
  }

 private:
  std::map<std::string, Timing> timings_;
};

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

std::string ms(const Timing* t) {
  return t ? fmt::format("{:9.1f} ms CPU ({:.1f} ms wall)", 1e3 * t->seconds, 1e3 * t->real_seconds)
           : "--";
}
std::string ratio(const Timing* a, const Timing* b) {
  return a && b && b->seconds > 0 ? fmt::format("{:.2f}", a->seconds / b->seconds) : "unavailable";
}

void printTimings(const CollectingReporter& rep) {
  const SeedProblems& p = seedProblems();
  const int n = p.values->numVariables();
  const Timing* a = rep.find("BM_A_Simulation/0");
  const Timing* b = rep.find("BM_B_SimulationWithSensitivities/0");
  const Timing* c = rep.find("BM_C_FiniteDifferenceGradient");
  fmt::print("(a) one simulation, evaluate(x0, false)             {}\n", ms(a));
  if (b) {
    fmt::print("(b) simulation + sensitivities, evaluate(x0, true)  {}\n", ms(b));
  } else {
    fmt::print("(b) unavailable: {}\n", rep.why("BM_B_SimulationWithSensitivities/0"));
  }
  fmt::print("(c) FD gradient + Jacobian, {} simulations          {}\n", 2 * n + 1, ms(c));
  fmt::print("    (b)/(a) = {}   (c)/(b) = {}   (c)/(a) = {}\n", ratio(b, a), ratio(c, b),
             ratio(c, a));
  const Timing* am = rep.find("BM_A_Simulation/1");
  const Timing* bm = rep.find("BM_B_SimulationWithSensitivities/1");
  const Timing* be = rep.find("BM_B_SimulationWithSensitivities/2");
  const std::string error =
      fmt::format("{:.2f} um", 1e6 * accuracyStudy().config_error[kModalConfig]);
  fmt::print("(a) {}: evaluate(x0, false) {}, tip error {}, FE/modal = {}\n", modalName(),
             ms(am), error, ratio(a, am));
  fmt::print("(b) {}: evaluate(x0, true)  {}, (b)/(a) = {}\n", modalName(), ms(bm),
             ratio(bm, am));
  fmt::print("    the same with the sensitivities in the error test: {}, (b)/(a) = {}\n", ms(be),
             ratio(be, am));
  const Timing* bs = rep.find("BM_B_SimulationWithSensitivities/3");
  const Timing* bms = rep.find("BM_B_SimulationWithSensitivities/4");
  fmt::print("    staggered corrector (the simultaneous one is the default): finite elements {}, "
             "(b)/(a) = {}; modal {}, (b)/(a) = {}\n",
             ms(bs), ratio(bs, a), ms(bms), ratio(bms, am));
  const Timing* before = rep.find("BM_A_Lever/0");
  fmt::print("(a) {} against the configuration before the levers ((a'), first row: the same "
             "outputs, this run): {} x faster\n",
             modalName(), ratio(before, am));
}

/// One line per lever configuration: CPU time, its error against the reference, and the ratio
/// to the configuration before the levers, all measured in this run.
void printLevers(const CollectingReporter& rep) {
  const AccuracyStudy& s = accuracyStudy();
  const Timing* before = rep.find("BM_A_Lever/0");
  fmt::print(
      "(a') simulation by configuration, seed tolerances (error: max tip deflection vs the "
      "rtol {:g} reference)\n",
      kReferenceRtol);
  for (int k = 0; k < kConfigCount; ++k) {
    const Timing* t = rep.find(fmt::format("BM_A_Lever/{}", k));
    const IntegratorStats& st = s.config_stats[k];
    fmt::print("    {:<42} {}  error {:.3e} m, {} steps, {} rhs, {} Jacobians, before/this = {}\n",
               kConfigs[k].name, ms(t), s.config_error[k], st.steps, st.rhs_evaluations,
               st.jacobian_evaluations, ratio(before, t));
  }
}

void printAccuracy(const CollectingReporter& rep) {
  const Timing* bdf = rep.find("BM_D_Bdf");
  const Timing* rk4 = rep.find("BM_D_Rk4EqualError");
  if (!bdf || !rk4) {
    fmt::print("(d) unavailable: {}\n", bdf ? rep.why("BM_D_Rk4EqualError") : rep.why("BM_D_Bdf"));
    return;
  }
  const AccuracyStudy& s = accuracyStudy();
  const MotionCase& c = motionCase();
  fmt::print(
      "(d) tip-deflection error, max over the {} samples, against BDF2 rtol {:g} atol {:g} "
      "(peak {:.4g} mm, {} steps)\n",
      c.times.size(), kReferenceRtol, kReferenceAtol, 1e3 * s.reference_peak, s.reference_steps);
  fmt::print("    BDF2 rtol {:g} atol {:g}: error {:.3e} m, {} steps, {}\n", c.seed_options.rtol,
             c.seed_options.atol, s.bdf_error, s.bdf_steps, ms(bdf));
  fmt::print("    RK4 h = {:.4e} s: error {:.3e} m, {} steps, {}\n", s.rk4_step, s.rk4_error,
             s.rk4_steps, ms(rk4));
  const bool diverged = !(s.rk4_failing_error < 1e3 * s.bdf_error);
  fmt::print("    next step tried h = {:.4e} s: error {:.3e} m{}\n", s.rk4_failing_step,
             s.rk4_failing_error,
             diverged ? " (diverges: RK4 is held by its stability limit, not by accuracy)" : "");
  fmt::print("    RK4 time / BDF time at equal error = {}\n", ratio(rk4, bdf));
  std::string trials;
  for (const auto& [h, e] : s.trials) trials += fmt::format(" {:.3e}:{:.2e}", h, e);
  fmt::print("    search (h s: error m):{}\n", trials);
}

void printOptimizers() {
  if (!g_ga.ran) {
    fmt::print("(e) GA not run\n");
    return;
  }
  const SolveResult& ga = g_ga.result;
  fmt::print(
      "(e) GA ({} x {} generations, {} thread(s)): {}, F_GA = {:.5g} mm (violation {:.2g}) in "
      "{:.1f} s CPU "
      "({:.1f} s wall), {} evaluations\n",
      kGaPopulation, gaGenerations(), gaThreads(), toString(ga.status), 1e3 * ga.objective,
      ga.max_violation, g_ga.cpu_s, ga.wall_time_s, ga.evaluations);
  if (!g_ipopt.ran) {
    fmt::print("    Ipopt unavailable: {}\n",
               g_ipopt.unavailable.empty() ? "not run" : g_ipopt.unavailable);
    return;
  }
  const SolveResult& ip = g_ipopt.result;
  if (g_ipopt.reached) {
    fmt::print(
        "    Ipopt (sensitivities): a feasible objective {:.5g} mm <= F_GA at evaluation {}, after "
        "{:.2f} s CPU "
        "({:.2f} s wall); stopped at iteration {} with {:.5g} mm (violation {:.2g})\n",
        1e3 * g_ipopt.objective_at, g_ipopt.evaluations_at, g_ipopt.cpu_to_target,
        g_ipopt.time_to_target, ip.iterations, 1e3 * ip.objective, ip.max_violation);
    fmt::print("    GA time / Ipopt time to F_GA = {:.2f} (CPU), {:.2f} (wall)\n",
               g_ga.cpu_s / g_ipopt.cpu_to_target, ga.wall_time_s / g_ipopt.time_to_target);
  } else {
    fmt::print(
        "    Ipopt (sensitivities) did not reach F_GA: {}, objective {:.5g} mm, violation {:.2g}, "
        "{} "
        "iterations, {:.1f} s\n",
        toString(ip.status), 1e3 * ip.objective, ip.max_violation, ip.iterations, ip.wall_time_s);
  }
}

void printSeedSolve() {
  for (int m = 0; m < 2; ++m) {
    const std::string model = m ? modalName() : "finite elements";
    if (!g_seed_solve[m].ran) {
      fmt::print("(f) seed solve, {}: not run\n", model);
      continue;
    }
    const SolveResult& r = g_seed_solve[m].result;
    fmt::print(
        "(f) seed solve (the file's optimizer), {}: {}, objective {:.5g} mm (violation "
        "{:.2g}), {} evaluations, {} iterations, {:.2f} s wall ({:.2f} s CPU)\n",
        model, toString(r.status), 1e3 * r.objective, r.max_violation, r.evaluations, r.iterations,
        r.wall_time_s, g_seed_solve[m].cpu_s);
  }
  if (g_ga_modal.ran) {
    const SolveResult& ga = g_ga_modal.result;
    fmt::print(
        "(g) GA on the modal model ({} x 200 generations, {} thread(s)): {}, {:.5g} mm "
        "(violation {:.2g}) in {:.1f} s CPU ({:.1f} s wall), {} evaluations\n",
        kGaPopulation, kGaModalThreads, toString(ga.status), 1e3 * ga.objective,
        ga.max_violation, g_ga_modal.cpu_s, ga.wall_time_s, ga.evaluations);
    if (g_seed_solve[1].ran && g_seed_solve[1].cpu_s > 0) {
      fmt::print(
          "    GA time / SLSQP time, both modal = {:.1f} (CPU); objectives {:.5g} / {:.5g} mm\n",
          g_ga_modal.cpu_s / g_seed_solve[1].cpu_s, 1e3 * ga.objective,
          1e3 * g_seed_solve[1].result.objective);
    }
  }
  const WatchedOutcome& h = g_slsqp_modal;
  if (!h.ran) {
    fmt::print("(h) SLSQP to the modal GA's objective: {}\n",
               h.unavailable.empty() ? "not run" : h.unavailable);
  } else if (!h.reached) {
    fmt::print("(h) SLSQP (modal) did not reach the GA's {:.5g} mm: stopped at {:.5g} mm\n",
               1e3 * g_ga_modal.result.objective, 1e3 * h.result.objective);
  } else {
    fmt::print(
        "(h) SLSQP (modal): a feasible {:.5g} mm <= the GA's {:.5g} mm at evaluation {}, after "
        "{:.3f} s CPU ({:.3f} s wall)\n    GA time / SLSQP time to the GA's objective = {:.0f} "
        "(CPU), {:.0f} (wall)\n",
        1e3 * h.objective_at, 1e3 * g_ga_modal.result.objective, h.evaluations_at, h.cpu_to_target,
        h.time_to_target, g_ga_modal.cpu_s / h.cpu_to_target,
        g_ga_modal.result.wall_time_s / h.time_to_target);
  }
}

void printSummary(const CollectingReporter& rep) {
  const SeedProblems& p = seedProblems();
  fmt::print("\n== seed benchmark: {} ({} variables, {} constraints, start point) ==\n",
             problemPath(), p.values->numVariables(), p.values->numConstraints());
  fmt::print("machine: {} hardware threads, {}; mode: {}\n", std::thread::hardware_concurrency(),
             cpuModel(), quickMode() ? "quick (FLEXPLAN_BENCH_QUICK=1)" : "full");
  printTimings(rep);
  printLevers(rep);
  printAccuracy(rep);
  printSeedSolve();
  printOptimizers();
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    seedProblems();  // a bad problem file is reported once, here, not per benchmark
  } catch (const std::exception& e) {
    fmt::print(stderr, "seed_benchmark: {}\n", e.what());
    return 2;
  }
  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  printSummary(reporter);
  benchmark::Shutdown();
  return 0;
}
