// Our GA against pagmo's algorithms on equal terms: the same problem, the same evaluation budget
// (every run stops through the progress callback once it used the budget, at the end of that
// generation), the same feasibility tolerance, seeds 1..10. Problems: pagmo's CEC 2006
// constrained test set (g01..g24, known optima from pagmo's best_known()) and the seed case.
// Printed per problem and optimizer: median best objective, its gap to the optimum, the rate of
// feasible runs, and evaluations per second; then the ratios of each optimizer to the GA
// (baseline measured in the same process). Not a test: no thresholds.
//
//   ga_vs_pagmo_benchmark [--cec-budget N] [--seed-budget N] [--seeds K] [--no-seed-case]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <pagmo/problem.hpp>
#include <pagmo/problems/cec2006.hpp>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/nlp/nlp.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace {

using flexplan::kInfinity;

/// A pagmo CEC 2006 problem as an NlpProblem: c_eq = 0 and c_ineq <= 0 as constraint rows.
class Cec2006 final : public flexplan::NlpProblem {
 public:
  explicit Cec2006(unsigned id) : id_(id), problem_(pagmo::cec2006(id)) {}
  std::string name() const override { return fmt::format("cec2006 g{:02d}", id_); }
  int numVariables() const override { return int(problem_.get_nx()); }
  int numConstraints() const override { return int(problem_.get_nc()); }
  Eigen::VectorXd lowerBounds() const override { return toVector(problem_.get_bounds().first); }
  Eigen::VectorXd upperBounds() const override { return toVector(problem_.get_bounds().second); }
  Eigen::VectorXd startPoint() const override { return 0.5 * (lowerBounds() + upperBounds()); }
  Eigen::VectorXd constraintLower() const override {
    Eigen::VectorXd lo = Eigen::VectorXd::Constant(numConstraints(), -kInfinity);
    lo.head(Eigen::Index(problem_.get_nec())).setZero();
    return lo;
  }
  Eigen::VectorXd constraintUpper() const override {
    return Eigen::VectorXd::Zero(numConstraints());
  }
  void evaluate(const Eigen::VectorXd& x, bool, flexplan::NlpEvaluation& out) const override {
    const pagmo::vector_double f =
        problem_.fitness(pagmo::vector_double(x.data(), x.data() + x.size()));
    out.objective = f[0];
    out.constraints = toVector({f.begin() + 1, f.end()});
  }
  double optimum() const { return problem_.fitness(pagmo::cec2006(id_).best_known())[0]; }

 private:
  static Eigen::VectorXd toVector(const std::vector<double>& v) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), Eigen::Index(v.size()));
  }
  unsigned id_;
  pagmo::problem problem_;  // fitness() is const and thread-safe for the cec2006 UDP
};

struct Stats {
  std::vector<double> objectives;  // best feasible objective of each feasible run
  int runs = 0, feasible = 0;
  long evaluations = 0;
  double seconds = 0.0;
  double median() const {
    if (objectives.empty()) return std::nan("");
    std::vector<double> v = objectives;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
  double rate() const { return runs ? double(feasible) / runs : 0.0; }
  double perSecond() const { return seconds > 0 ? evaluations / seconds : 0.0; }
};

Stats runAll(const flexplan::NlpProblem& problem, const std::string& optimizer, long budget,
             int seeds, double tol) {
  Stats s;
  for (int seed = 1; seed <= seeds; ++seed) {
    flexplan::SolverSpec spec;
    spec.name = optimizer;
    spec.seed = static_cast<unsigned long>(seed);
    spec.max_violation = tol;
    spec.options["population"] = 50L;
    if (optimizer == "ga") spec.options["threads"] = 1L;
    flexplan::liftSolverLimits(spec);
    const auto start = std::chrono::steady_clock::now();
    const flexplan::SolveResult r = flexplan::solve(
        problem, spec,
        [budget](const flexplan::HistoryEntry& e) { return e.evaluations < budget; });
    s.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    s.evaluations += r.evaluations;
    ++s.runs;
    if (r.max_violation <= tol) {
      ++s.feasible;
      s.objectives.push_back(r.objective);
    }
  }
  return s;
}

std::string ratio(double a, double b) {
  return std::isfinite(a / b) ? fmt::format("{:.2f}", a / b) : "-";
}

void table(const std::string& name, double optimum, const std::map<std::string, Stats>& by,
           const std::vector<std::string>& order) {
  const Stats& ga = by.at("ga");
  const double ga_gap = ga.median() - optimum;
  fmt::print("{}  (optimum {:.6g})\n", name, optimum);
  fmt::print("  {:<16} {:>13} {:>11} {:>9} {:>10}   {:>10} {:>10} {:>10}\n", "optimizer",
             "median f", "gap", "feasible", "evals/s", "gap/GA", "feas/GA", "speed/GA");
  for (const std::string& o : order) {
    const Stats& s = by.at(o);
    const double gap = s.median() - optimum;
    fmt::print("  {:<16} {:>13.6g} {:>11.3g} {:>8.0f}% {:>10.0f}   {:>10} {:>10} {:>10}\n", o,
               s.median(), gap, 100 * s.rate(), s.perSecond(), ratio(gap, ga_gap),
               ratio(s.rate(), ga.rate()), ratio(s.perSecond(), ga.perSecond()));
  }
}

long argument(int argc, char** argv, const std::string& name, long fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == name) return std::atol(argv[i + 1]);
  return fallback;
}

bool flag(int argc, char** argv, const std::string& name) {
  for (int i = 1; i < argc; ++i)
    if (argv[i] == name) return true;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const long cec_budget = argument(argc, argv, "--cec-budget", 20000);
  const long seed_budget = argument(argc, argv, "--seed-budget", 400);
  const int seeds = int(argument(argc, argv, "--seeds", 10));
  const std::vector<std::string> optimizers{"ga",         "pagmo:sga", "pagmo:de",
                                            "pagmo:sade", "pagmo:pso", "pagmo:gaco"};
  fmt::print(
      "GA vs pagmo: population 50, budget {} evaluations (CEC 2006) / {} (seed case), seeds 1..{}\n"
      "gap = median best feasible f - optimum; ratios: this optimizer / our GA (gap < 1: "
      "closer)\n\n",
      cec_budget, seed_budget, seeds);
  std::map<std::string, std::map<std::string, double>> summary;  // optimizer -> wins etc.
  for (unsigned id = 1; id <= 24; ++id) {
    const Cec2006 problem(id);
    std::map<std::string, Stats> by;
    for (const std::string& o : optimizers) by[o] = runAll(problem, o, cec_budget, seeds, 1e-4);
    table(problem.name(), problem.optimum(), by, optimizers);
    for (const std::string& o : optimizers) {
      const bool better = by[o].rate() > by["ga"].rate() ||
                          (by[o].rate() == by["ga"].rate() && by[o].median() < by["ga"].median());
      summary[o]["better than ga"] += better;
    }
  }
  fmt::print(
      "\nproblems (of 24) where the optimizer beats our GA (feasibility rate, then median f):\n");
  for (const std::string& o : optimizers)
    if (o != "ga") fmt::print("  {:<12} {}\n", o, summary[o]["better than ga"]);
  if (flag(argc, argv, "--no-seed-case")) return 0;
  const flexplan::ProblemSpec spec =
      flexplan::loadProblemFile(FLEXPLAN_BENCH_SEED_PROBLEM, {"optimizer.name=ga"});
  const auto seed_problem = flexplan::makePlanningProblem(spec);
  std::map<std::string, Stats> by;
  for (const std::string& o : {std::string("ga"), std::string("pagmo:sga")})
    by[o] = runAll(*seed_problem, o, seed_budget, seeds, spec.optimizer.max_violation);
  fmt::print("\n");
  table("seed case yue2002-frm3 (GA form)", 0.0, by, {"ga", "pagmo:sga"});
  return 0;
}
