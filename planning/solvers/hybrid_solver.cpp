#include "planning/solvers/hybrid_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "planning/nlp/nlp_tools.hpp"
#include "planning/solvers/ga_solver.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "planning/nlp/forwarding_problem.hpp"

namespace flexplan {
namespace {

constexpr const char* kPrefix = "hybrid:";

struct HybridOptions {
  long starts = 3;
  double distinct = 1e-3;
};

std::string stagePrefix(bool global) { return global ? "global." : "local."; }

HybridOptions hybridOptions(const SolverSpec& spec) {
  HybridOptions o;
  for (const auto& [name, value] : spec.options) {
    if (name.rfind("global.", 0) == 0 || name.rfind("local.", 0) == 0) continue;
    const long* l = std::get_if<long>(&value);
    const double* d = std::get_if<double>(&value);
    if (name == "starts" && l && *l >= 1)
      o.starts = *l;
    else if (name == "distinct" && (d || l) && (d ? *d : double(*l)) > 0)
      o.distinct = d ? *d : double(*l);
    else if (name == "starts" || name == "distinct")
      throw SolverOptionError(name, spec.name + " option '" + name + "': expected " +
                                  (name == "starts" ? "an integer >= 1" : "a number > 0"));
    else
      throw SolverOptionError(name, spec.name + ": unknown option '" + name +
                                  "'; valid: starts, distinct, global.<option>, local.<option>");
  }
  return o;
}

/// Forwards to another problem, recording every evaluated point (thread-safe: the GA evaluates
/// in parallel).
class RecordingProblem final : public BoundedForwardingProblem {
 public:
  struct Point {
    Eigen::VectorXd x;
    double objective, violation;
  };
  explicit RecordingProblem(const NlpProblem& inner) : BoundedForwardingProblem(inner) {}

  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    inner().evaluate(x, want_gradients, out);
    const bool usable = out.ok && !std::isnan(out.objective);
    const Point p{x, usable ? out.objective : kInfinity,
                  usable ? bounds().violation(x, out) : kInfinity};
    std::lock_guard<std::mutex> lock(mutex_);
    points_.push_back(p);
  }
  std::vector<Point> points() const { return points_; }  // after the stage, single-threaded

 private:
  mutable std::mutex mutex_;
  mutable std::vector<Point> points_;
};

/// The inner problem started at `start`.
class StartedAt final : public ForwardingProblem {
 public:
  StartedAt(const NlpProblem& inner, Eigen::VectorXd start)
      : ForwardingProblem(inner), start_(std::move(start)) {}
  Eigen::VectorXd startPoint() const override { return start_; }

 private:
  Eigen::VectorXd start_;
};

/// The `count` best points by Deb's rules that are pairwise distinct.
std::vector<Eigen::VectorXd> bestDistinct(std::vector<RecordingProblem::Point> points,
                                          const ProblemBounds& b, const HybridOptions& o,
                                          double tol) {
  std::stable_sort(points.begin(), points.end(), [tol](const auto& p, const auto& q) {
    return debBetter(p.objective, p.violation, q.objective, q.violation, tol);
  });
  const Eigen::VectorXd separation = o.distinct * (b.x_hi - b.x_lo).cwiseMax(1e-12);
  std::vector<Eigen::VectorXd> chosen;
  for (const auto& p : points) {
    if (long(chosen.size()) >= o.starts) break;
    if (!std::isfinite(p.violation)) continue;  // failed evaluations are no start
    const bool distinct = std::all_of(chosen.begin(), chosen.end(), [&](const Eigen::VectorXd& c) {
      return ((p.x - c).cwiseAbs().array() > separation.array()).any();
    });
    if (distinct) chosen.push_back(p.x);
  }
  return chosen;
}

/// Appends a stage's result to the combined one: history offset by what came before.
void absorb(SolveResult& total, const SolveResult& stage, double tol, double elapsed0) {
  const int iteration0 = total.iterations;
  const long evaluations0 = total.evaluations;
  for (HistoryEntry e : stage.history) {
    e.iteration += iteration0;
    e.evaluations += evaluations0;
    e.elapsed_s += elapsed0;
    total.history.push_back(e);
  }
  total.iterations += stage.iterations;
  total.evaluations += stage.evaluations;
  total.gradient_evaluations += stage.gradient_evaluations;
  const bool first = total.x.size() == 0;
  const bool usable = stage.x.size() > 0 && !std::isnan(stage.max_violation);
  if (usable && (first || debBetter(stage.objective, stage.max_violation, total.objective,
                                    total.max_violation, tol))) {
    total.x = stage.x;
    total.objective = stage.objective;
    total.max_violation = stage.max_violation;
    total.kkt_residual = stage.kkt_residual;
    total.status = stage.status;
  }
}

}  // namespace

bool isHybridName(const std::string& name) { return name.rfind(kPrefix, 0) == 0; }

std::pair<std::string, std::string> hybridParts(const std::string& name) {
  const std::string rest = isHybridName(name) ? name.substr(7) : "";
  const auto plus = rest.find('+');
  if (plus == std::string::npos || plus == 0 || plus + 1 == rest.size())
    throw std::invalid_argument(
        "optimizer '" + name +
        "': expected hybrid:<GLOBAL>+<LOCAL>, e.g. hybrid:ga+nlopt:LD_SLSQP");
  return {rest.substr(0, plus), rest.substr(plus + 1)};
}

SolverSpec hybridStageSpec(const SolverSpec& spec, bool global) {
  const auto [global_name, local_name] = hybridParts(spec.name);
  SolverSpec s;
  s.name = global ? global_name : local_name;
  s.seed = spec.seed;
  s.max_violation = spec.max_violation;
  s.kkt_tolerance = spec.kkt_tolerance;
  const std::string prefix = stagePrefix(global);
  for (const auto& [name, value] : spec.options) {
    if (name.rfind(prefix, 0) == 0) s.options[name.substr(prefix.size())] = value;
  }
  return s;
}

void setHybridStageOptions(SolverSpec& spec, bool global, const OptionMap& options) {
  const std::string prefix = stagePrefix(global);
  std::erase_if(spec.options, [&](const auto& entry) { return entry.first.rfind(prefix, 0) == 0; });
  for (const auto& [name, value] : options) spec.options[prefix + name] = value;
}

void validateHybridSpec(const SolverSpec& spec) {
  hybridParts(spec.name);
  hybridOptions(spec);
  validateSolverSpec(hybridStageSpec(spec, true));
  validateSolverSpec(hybridStageSpec(spec, false));
}

SolveResult solveWithHybrid(const NlpProblem& problem, const SolverSpec& spec,
                            const ProgressCallback& progress) {
  SolveResult total;
  total.optimizer = spec.name;
  const auto start = std::chrono::steady_clock::now();
  HybridOptions o;
  try {
    o = hybridOptions(spec);
  } catch (const std::invalid_argument& e) {
    total.status = SolveStatus::InvalidProblem;
    total.message = e.what();
    return total;
  }
  bool stopped = false;
  const ProgressCallback forward = [&](const HistoryEntry& e) {
    stopped = progress && !progress(e);
    return !stopped;
  };
  RecordingProblem recording(problem);
  const SolverSpec global = hybridStageSpec(spec, true);
  const SolveResult first = solve(recording, global, forward);
  absorb(total, first, spec.max_violation, 0.0);
  total.message = "global " + global.name + ": " + first.message;
  if (first.status == SolveStatus::InvalidProblem || first.status == SolveStatus::SolverError)
    return total;
  const SolverSpec local = hybridStageSpec(spec, false);
  const std::vector<Eigen::VectorXd> starts =
      bestDistinct(recording.points(), recording.bounds(), o, spec.max_violation);
  for (std::size_t k = 0; k < starts.size() && !stopped; ++k) {
    const StartedAt started(problem, starts[k]);
    // The local run's own history starts at 0: forward it with the offsets absorb() applies.
    const int iteration0 = total.iterations;
    const long evaluations0 = total.evaluations;
    const double elapsed0 = secondsSince(start);
    const SolveResult run = solve(started, local, [&](const HistoryEntry& e) {
      HistoryEntry shifted = e;
      shifted.iteration += iteration0;
      shifted.evaluations += evaluations0;
      shifted.elapsed_s += elapsed0;
      return forward(shifted);
    });
    absorb(total, run, spec.max_violation, elapsed0);
    total.message +=
        "; local " + local.name + " from start " + std::to_string(k + 1) + ": " + run.message;
    if (run.status == SolveStatus::InvalidProblem) {
      total.status = run.status;
      break;
    }
  }
  if (stopped) total.message += "; stopped by the progress callback";
  total.wall_time_s = secondsSince(start);
  return total;
}

}  // namespace flexplan
