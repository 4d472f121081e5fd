// The serial chain's planning problem (problems/puma-point-to-point.yaml) at its start point, in
// the same run:
//   value           evaluate(x, false): the motion's objective and constraints
//   exact_gradient  evaluate(x, true) with simulation.gradient: sensitivity (∇f and ∂g/∂x by the
//                   chain rule through the trajectory's and the RNEA's derivatives)
//   fd_gradient     the same through FiniteDifferenceGradients (central differences of the values,
//                   2 n + 1 evaluations; what the gradient solvers do with finite_difference)
// each for fixed durations (n = 12) and free ones (n = 14). After the Google Benchmark table the
// program prints gradient time / value time for both gradients and their ratio.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/io/problem_file.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/nlp/nlp_tools.hpp"
#include "planning/robots/robot_registry.hpp"

namespace {

using flexplan::NlpEvaluation;
using flexplan::NlpProblem;

struct Case {
  std::unique_ptr<flexplan::PlanningProblem> exact, differenced;
  std::unique_ptr<flexplan::FiniteDifferenceGradients> fd;
  Eigen::VectorXd x;
};

Case makeCase(const std::vector<std::string>& sets) {
  Case c;
  std::vector<std::string> exact_sets = sets, fd_sets = sets;
  exact_sets.push_back("simulation.gradient=sensitivity");
  fd_sets.push_back("simulation.gradient=finite_difference");
  c.exact = flexplan::makePlanningProblem(flexplan::loadProblemFile(FLEXPLAN_BENCH_PUMA_PROBLEM, exact_sets));
  c.differenced = flexplan::makePlanningProblem(flexplan::loadProblemFile(FLEXPLAN_BENCH_PUMA_PROBLEM, fd_sets));
  c.fd = std::make_unique<flexplan::FiniteDifferenceGradients>(*c.differenced);
  c.x = c.exact->startPoint();
  return c;
}

/// 0: fixed durations, 1: free durations.
Case& benchmarkCase(int free) {
  static Case cases[2] = {makeCase({}), makeCase({"trajectory.free_durations=true"})};
  return cases[free];
}

void run(benchmark::State& state, const NlpProblem& problem, const Eigen::VectorXd& x, bool gradients) {
  NlpEvaluation out;
  for (auto _ : state) {
    problem.evaluate(x, gradients, out);
    benchmark::DoNotOptimize(out.objective);
  }
  if (!out.ok) state.SkipWithError(out.error.c_str());
}

void BM_value(benchmark::State& state) {
  Case& c = benchmarkCase(static_cast<int>(state.range(0)));
  run(state, *c.exact, c.x, false);
}
void BM_exact_gradient(benchmark::State& state) {
  Case& c = benchmarkCase(static_cast<int>(state.range(0)));
  run(state, *c.exact, c.x, true);
}
void BM_fd_gradient(benchmark::State& state) {
  Case& c = benchmarkCase(static_cast<int>(state.range(0)));
  run(state, *c.fd, c.x, true);
}
BENCHMARK(BM_value)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_exact_gradient)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fd_gradient)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

/// Keeps the CPU time per iteration of each run (the median when repetitions are asked for).
class CollectingReporter : public benchmark::ConsoleReporter {
 public:
  // Colour only on a terminal, so output written through tee stays plain.
  CollectingReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred || run.iterations == 0) continue;
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      if (run.run_type == Run::RT_Aggregate && !median) continue;
      const double seconds = run.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
      double& slot = median ? medians_[run.run_name.str()] : singles_[run.run_name.str()];
      slot = seconds;
    }
    ConsoleReporter::ReportRuns(runs);
  }

  /// CPU seconds per iteration of e.g. "BM_value/0", or a negative number when it did not run.
  double seconds(const std::string& name) const {
    if (const auto it = medians_.find(name); it != medians_.end()) return it->second;
    if (const auto it = singles_.find(name); it != singles_.end()) return it->second;
    return -1.0;
  }

 private:
  std::map<std::string, double> singles_, medians_;
};

void printRatios(const CollectingReporter& reporter, int free) {
  // Names as Google Benchmark prints them ("BM_value/0"), built by appending (GCC 12 warns
  // -Wrestrict, falsely, on a literal + std::string here).
  const auto name = [free](const char* benchmark) {
    std::string s(benchmark);
    s += free ? "/1" : "/0";
    return s;
  };
  const double value = reporter.seconds(name("BM_value"));
  const double exact = reporter.seconds(name("BM_exact_gradient"));
  const double fd = reporter.seconds(name("BM_fd_gradient"));
  const char* label = free ? "free durations (n = 14)" : "fixed durations (n = 12)";
  if (value <= 0.0 || exact <= 0.0 || fd <= 0.0) {
    std::printf("%s: unavailable (all three benchmarks must run)\n", label);
    return;
  }
  std::printf("%s: value %.1f us; gradient / value: exact %.2f, finite differences %.2f; "
              "finite differences / exact %.2f\n",
              label, 1e6 * value, exact / value, fd / value, fd / exact);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::printf("\n== puma-point-to-point at its start point: gradient time / value time ==\n");
  printRatios(reporter, 0);
  printRatios(reporter, 1);
  return 0;
}
