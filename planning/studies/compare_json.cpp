// A compare run as JSON and back: what a rank of a distributed comparison sends rank 0. Every
// double round-trips exactly (nlohmann writes the shortest text that reads back to the same
// bits); NaN and ±inf, which JSON lacks, are the strings "nan", "inf" and "-inf".
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "planning/studies/compare.hpp"

namespace flexplan {
namespace {

using json = nlohmann::json;

json real(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

double realOf(const json& j) {
  if (!j.is_string()) return j.get<double>();
  const std::string s = j.get<std::string>();
  if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
  if (s == "inf") return std::numeric_limits<double>::infinity();
  if (s == "-inf") return -std::numeric_limits<double>::infinity();
  throw std::invalid_argument(fmt::format("expected a number, \"nan\" or \"±inf\", got \"{}\"", s));
}

json vector(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(real(v[i]));
  return a;
}

Eigen::VectorXd vectorOf(const json& j) {
  Eigen::VectorXd v(Eigen::Index(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[Eigen::Index(i)] = realOf(j[i]);
  return v;
}

SolveStatus statusOf(const std::string& text) {
  for (SolveStatus s : {SolveStatus::Solved, SolveStatus::Feasible, SolveStatus::MaxIterations,
                        SolveStatus::Infeasible, SolveStatus::EvaluationFailed,
                        SolveStatus::InvalidProblem, SolveStatus::SolverError, SolveStatus::Stalled}) {
    if (text == toString(s)) return s;
  }
  throw std::invalid_argument(fmt::format("unknown solve status \"{}\"", text));
}

json resultJson(const SolveResult& r) {
  json history = json::array();
  for (const HistoryEntry& h : r.history)
    history.push_back(
        {h.iteration, real(h.objective), real(h.violation), h.evaluations, real(h.elapsed_s)});
  return {{"status", toString(r.status)},
          {"message", r.message},
          {"optimizer", r.optimizer},
          {"x", vector(r.x)},
          {"objective", real(r.objective)},
          {"max_violation", real(r.max_violation)},
          {"kkt_residual", r.kkt_residual ? real(*r.kkt_residual) : json(nullptr)},
          {"iterations", r.iterations},
          {"evaluations", r.evaluations},
          {"gradient_evaluations", r.gradient_evaluations},
          {"wall_time_s", real(r.wall_time_s)},
          {"history", history}};
}

SolveResult resultOf(const json& j) {
  SolveResult r;
  r.status = statusOf(j.at("status").get<std::string>());
  r.message = j.at("message").get<std::string>();
  r.optimizer = j.at("optimizer").get<std::string>();
  r.x = vectorOf(j.at("x"));
  r.objective = realOf(j.at("objective"));
  r.max_violation = realOf(j.at("max_violation"));
  if (const json& k = j.at("kkt_residual"); !k.is_null()) r.kkt_residual = realOf(k);
  r.iterations = j.at("iterations").get<int>();
  r.evaluations = j.at("evaluations").get<long>();
  r.gradient_evaluations = j.at("gradient_evaluations").get<long>();
  r.wall_time_s = realOf(j.at("wall_time_s"));
  for (const json& h : j.at("history"))
    r.history.push_back({h.at(0).get<int>(), realOf(h.at(1)), realOf(h.at(2)), h.at(3).get<long>(),
                         realOf(h.at(4))});
  return r;
}

}  // namespace

std::string compareRunJson(const CompareRun& run) {
  json trace = json::array(), metrics = json::array();
  for (const CompareTracePoint& p : run.trace)
    trace.push_back({p.evaluations, real(p.elapsed_s), real(p.objective)});
  for (const auto& [name, value] : run.metrics) metrics.push_back({name, real(value)});
  return json{{"optimizer", run.optimizer},
              {"run", run.run},
              {"seed", run.seed},
              {"stochastic", run.stochastic},
              {"perturbed_start", run.perturbed_start},
              {"variable_names", run.variable_names},
              {"start", vector(run.start)},
              {"result", resultJson(run.result)},
              {"trace", trace},
              {"evaluations", run.evaluations},
              {"elapsed_s", real(run.elapsed_s)},
              {"metrics", metrics},
              {"rank", run.rank}}
      .dump();
}

CompareRun compareRunFromJson(const std::string& text) {
  try {
    const json j = json::parse(text);
    CompareRun run;
    run.optimizer = j.at("optimizer").get<std::string>();
    run.run = j.at("run").get<int>();
    run.seed = j.at("seed").get<unsigned long>();
    run.stochastic = j.at("stochastic").get<bool>();
    run.perturbed_start = j.at("perturbed_start").get<bool>();
    run.variable_names = j.at("variable_names").get<std::vector<std::string>>();
    run.start = vectorOf(j.at("start"));
    run.result = resultOf(j.at("result"));
    for (const json& p : j.at("trace"))
      run.trace.push_back({p.at(0).get<long>(), realOf(p.at(1)), realOf(p.at(2))});
    run.evaluations = j.at("evaluations").get<long>();
    run.elapsed_s = realOf(j.at("elapsed_s"));
    for (const json& m : j.at("metrics"))
      run.metrics.emplace_back(m.at(0).get<std::string>(), realOf(m.at(1)));
    run.rank = j.at("rank").get<int>();
    return run;
  } catch (const json::exception& e) {
    throw std::invalid_argument(fmt::format("compare run: malformed JSON: {}", e.what()));
  }
}

}  // namespace flexplan
