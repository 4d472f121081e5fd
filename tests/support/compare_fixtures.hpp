#pragma once
// Problems, options and hand-made reports shared by the compare tests (tests/planning/studies/compare*_test.cpp).
#include "planning/studies/compare.hpp"
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>
#include "planning/io/problem_file.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/robots/robot_registry.hpp"
#include "support/test_problems.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan::compare_fixtures {

namespace fs = std::filesystem;

inline const std::string kParking = std::string(FLEXPLAN_TEST_PROBLEMS) + "/diffdrive-parking.yaml";
inline const std::string kSeedArm = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";

inline std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

inline const CompareRun& findRun(const CompareReport& report, const std::string& optimizer, int run) {
  for (const CompareRun& r : report.runs)
    if (r.optimizer == optimizer && r.run == run) return r;
  throw std::runtime_error("no run " + std::to_string(run) + " of " + optimizer);
}

inline Eigen::VectorXd valuesByName(const CompareRun& run, const std::vector<std::string>& names) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto it = std::find(run.variable_names.begin(), run.variable_names.end(), names[i]);
    if (it == run.variable_names.end())
      throw std::runtime_error(names[i] + " not in " + run.optimizer);
    v[static_cast<Eigen::Index>(i)] = run.start[it - run.variable_names.begin()];
  }
  return v;
}











inline CompareOptions parkingOptions(long budget) {
  CompareOptions o;
  o.optimizers = {"ipopt", "nlopt:LD_SLSQP", "ga"};
  o.runs = 2;
  o.budget.kind = CompareBudget::Kind::Evaluations;
  o.budget.value = double(budget);
  o.optimizer_options["ga"]["population"] = 10L;
  return o;
}







inline CompareRun madeRun(const std::string& optimizer, int run, double objective, double violation,
                   long evaluations, double wall_s, std::vector<CompareTracePoint> trace) {
  CompareRun r;
  r.optimizer = optimizer;
  r.run = run;
  r.seed = 1 + static_cast<unsigned long>(run);
  r.stochastic = optimizer == "ga";
  r.perturbed_start = run > 0 && !r.stochastic;
  r.result.status = violation <= 1e-6 ? SolveStatus::Solved : SolveStatus::Infeasible;
  r.result.optimizer = optimizer;
  r.result.objective = objective;
  r.result.max_violation = violation;
  r.result.evaluations = evaluations;
  r.result.iterations = 3;
  r.result.wall_time_s = wall_s;
  r.result.message = "made, by hand";
  r.trace = std::move(trace);
  r.evaluations = evaluations;
  r.elapsed_s = wall_s;
  return r;
}

/// Best known 1.0 (a, run 0). Tolerance 1 %: the target is f <= 1.01.
inline CompareReport madeReport() {
  CompareReport report;
  report.problem_name = "made";
  report.problem_source = "by hand";
  report.problem_hash = "0123456789abcdef";
  report.options.optimizers = {"a", "ga"};
  report.options.runs = 3;
  report.options.seed = 1;
  report.options.tolerance = 0.01;
  report.max_violation = 1e-6;
  report.num_variables = {4, 4};
  report.num_constraints = {2, 2};
  report.runs = {
      madeRun("a", 0, 1.0, 0.0, 100, 1.0, {{10, 0.1, 3.0}, {40, 0.4, 1.005}, {90, 0.9, 1.0}}),
      madeRun("ga", 0, 1.008, 0.0, 400, 4.0, {{50, 0.5, 2.0}, {200, 2.0, 1.008}}),
      madeRun("a", 1, 1.5, 0.0, 60, 0.5, {{60, 0.5, 1.5}}),
      madeRun("ga", 1, 1.009, 0.0, 300, 2.0, {{20, 0.2, 1.009}}),
      madeRun("a", 2, 0.5, 0.1, 80, 2.0, {}),  // lower, but infeasible: not the best known
      madeRun("ga", 2, 1.2, 0.0, 500, 6.0, {{100, 1.0, 1.2}}),
  };
  return report;
}


/// compare.csv without the columns that may differ between a serial and a distributed run.
inline std::string csvWithout(const std::string& text, const std::set<std::string>& dropped) {
  std::string out;
  std::vector<bool> keep;
  for (const std::string& line : lines(text)) {
    std::vector<std::string> cells;
    std::stringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    if (keep.empty())
      for (const std::string& c : cells) keep.push_back(!dropped.count(c));
    for (std::size_t j = 0; j < cells.size() && j < keep.size(); ++j)
      if (keep[j]) out += cells[j] + ",";
    out += "\n";
  }
  return out;
}

inline CompareOptions smallParking() {
  CompareOptions o;
  o.optimizers = {"nlopt:LN_COBYLA", "ga", "nlopt:LD_SLSQP"};
  o.runs = 2;
  o.seed = 5;
  o.budget = CompareBudget::parse("evaluations=25");
  o.optimizer_options["ga"]["population"] = 8L;
  return o;
}

}  // namespace flexplan::compare_fixtures
