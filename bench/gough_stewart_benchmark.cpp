// Gough–Stewart hexapod (dynamics/gough_stewart) on the reconstructed PaLiDA data:
//   recursive   inverseDynamics: the 19-body virtual-power form with friction (the baseline)
//   regressor   baseRegressor + Q = Jᵀ(H p_rb + F p_f), the parameter-linear form
//   split       inverseDynamicsSplit (inertial, gravity and friction parts separately)
//   forward     forwardDynamics (platform mass matrix from 6 unit-acceleration evaluations)
// One precomputed random state per iteration. After the table the program prints the time of one
// inverse dynamics evaluation, the ratios of the others to it, the heap allocations per call
// (counted by interposing malloc) and the largest |Q_regressor − Q_recursive| on the states.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "dynamics/gough_stewart/gough_stewart.hpp"
#include "support/allocation_counter.hpp"

namespace {

using flexplan::GoughStewartData;
using flexplan::GoughStewartModel;
using flexplan::GoughStewartParams;
using flexplan::Vector6d;

constexpr int kStates = 256;

struct State {
  Eigen::Vector3d position;
  Eigen::Matrix3d rotation;
  Vector6d twist, twist_rate;
};

std::vector<State> randomStates() {
  std::mt19937 rng(2005);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<State> states;
  for (int k = 0; k < kStates; ++k) {
    Vector6d pose;
    pose << 0.05 * unit(rng), 0.05 * unit(rng), 0.60 + 0.05 * unit(rng), 0.2 * unit(rng),
        0.15 * unit(rng), 0.15 * unit(rng);
    State s;
    s.position = pose.head<3>();
    s.rotation = flexplan::goughStewartRotation(pose);
    for (int i = 0; i < 6; ++i) {
      s.twist(i) = unit(rng);
      s.twist_rate(i) = 5.0 * unit(rng);
    }
    states.push_back(s);
  }
  return states;
}

struct Fixture {
  GoughStewartModel model{GoughStewartParams::palidaReconstruction()};
  GoughStewartData data{model};
  std::vector<State> states = randomStates();
  Eigen::Matrix<double, flexplan::kGoughStewartBaseParameters, 1> base = flexplan::baseParameters(model);
  Eigen::Matrix<double, flexplan::kGoughStewartFrictionParameters, 1> friction =
      flexplan::frictionParameters(model);
  flexplan::GoughStewartRegressor regressor;
};

Fixture& fixture() {
  static Fixture shared;
  return shared;
}

void recursive(Fixture& f, const State& s, Eigen::Ref<Vector6d> forces) {
  flexplan::inverseDynamics(f.model, f.data, s.position, s.rotation, s.twist, s.twist_rate, forces);
}

void regressorForm(Fixture& f, const State& s, Eigen::Ref<Vector6d> forces) {
  flexplan::evaluateKinematics(f.model, f.data, s.position, s.rotation);
  flexplan::evaluateRates(f.model, f.data, s.twist, s.twist_rate);
  flexplan::baseRegressor(f.model, f.data, f.regressor);
  forces.noalias() = f.regressor.actuator_rigid * f.base;
  forces.noalias() += f.regressor.actuator_friction * f.friction;
}

void split(Fixture& f, const State& s, Eigen::Ref<Vector6d> forces) {
  forces =
      flexplan::inverseDynamicsSplit(f.model, f.data, s.position, s.rotation, s.twist, s.twist_rate)
          .total;
}

void forward(Fixture& f, const State& s, Eigen::Ref<Vector6d> rate) {
  flexplan::forwardDynamics(f.model, f.data, s.position, s.rotation, s.twist, s.twist_rate, rate);
}

using Function = void (*)(Fixture&, const State&, Eigen::Ref<Vector6d>);

void run(benchmark::State& state, Function function) {
  Fixture& f = fixture();
  Vector6d out;
  int k = 0;
  for (auto _ : state) {
    function(f, f.states[static_cast<std::size_t>(k)], out);
    k = (k + 1) % kStates;
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}

void BM_recursive(benchmark::State& state) { run(state, recursive); }
void BM_regressor(benchmark::State& state) { run(state, regressorForm); }
void BM_split(benchmark::State& state) { run(state, split); }
void BM_forward(benchmark::State& state) { run(state, forward); }
BENCHMARK(BM_recursive)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_regressor)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_split)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_forward)->Unit(benchmark::kNanosecond);

class CollectingReporter final : public benchmark::ConsoleReporter {
 public:
  CollectingReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred || r.iterations == 0) continue;
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type == Run::RT_Aggregate && !median) continue;
      const double seconds = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
      double& slot = timings_[r.run_name.function_name];
      if (median || slot <= 0.0) slot = seconds;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double seconds(const std::string& name) const {
    const auto it = timings_.find(name);
    return it == timings_.end() ? -1.0 : it->second;
  }

 private:
  std::map<std::string, double> timings_;
};

/// Heap allocations per call of function over all states.
double allocationsPerCall(Function function) {
  Fixture& f = fixture();
  Vector6d out;
  function(f, f.states[0], out);  // warm
#if FLEXPLAN_COUNTS_ALLOCATIONS
  g_allocations = 0;
  g_counting = true;
  for (const State& s : f.states) function(f, s, out);
  g_counting = false;
  return static_cast<double>(g_allocations.load()) / kStates;
#else
  return -1.0;
#endif
}

double largestDifference() {
  Fixture& f = fixture();
  Vector6d a, b;
  double largest = 0.0;
  for (const State& s : f.states) {
    recursive(f, s, a);
    regressorForm(f, s, b);
    largest = std::max(largest, (a - b).cwiseAbs().maxCoeff());
  }
  return largest;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::printf("\n== Gough-Stewart hexapod (reconstructed PaLiDA data), %d random states ==\n",
              kStates);
  const double base = reporter.seconds("BM_recursive");
  if (base > 0.0) {
    std::printf("inverse dynamics with friction (19 bodies, recursive form): %.1f ns per call\n",
                1e9 * base);
    for (const char* name : {"regressor", "split", "forward"}) {
      const double t = reporter.seconds(std::string("BM_") + name);
      if (t > 0.0) std::printf("ratio %s / recursive: %.2f  (%.1f ns)\n", name, t / base, 1e9 * t);
    }
  }
  const std::map<std::string, Function> functions{{"recursive", recursive},
                                                  {"regressor", regressorForm},
                                                  {"split", split},
                                                  {"forward", forward}};
  for (const auto& [name, function] : functions) {
    std::printf("heap allocations per call, %s: %g\n", name.c_str(), allocationsPerCall(function));
  }
  std::printf("max |Q_regressor - Q_recursive| on the states: %.3g N\n", largestDifference());
  return 0;
}
