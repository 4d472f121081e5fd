#include "planning/solvers/solver_registry.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include <fmt/format.h>

#include "planning/nlp/kkt_check.hpp"
#include "planning/solvers/ga_solver.hpp"
#include "planning/solvers/hybrid_solver.hpp"
#include "planning/solvers/ipopt_solver.hpp"
#include "planning/solvers/nlopt_solver.hpp"
#include "planning/solvers/pagmo_solver.hpp"

namespace flexplan {
namespace {

constexpr const char* kNloptPrefix = "nlopt:";

bool isNlopt(const std::string& name) { return name.rfind(kNloptPrefix, 0) == 0 && name.size() > 6; }

/// "nlopt:LD_SLSQP", "nlopt:AUGLAG:LD_LBFGS", "nlopt:G_MLSL_LDS:LD_MMA": any gradient part.
bool nloptUsesGradients(const std::string& name) {
  for (std::size_t at = name.find(':'); at != std::string::npos; at = name.find(':', at + 1)) {
    const std::string part = name.substr(at + 1, 3);
    if (part == "LD_" || part == "GD_") return true;
  }
  return false;
}

SolverBackend ipoptBackend() {
  SolverBackend b;
  b.family = "ipopt";
  b.pattern = "ipopt";
  b.matches = [](const std::string& name) { return name == "ipopt"; };
  b.abilities = [](const std::string&) { return SolverAbilities{true, false, true, false}; };
  b.validate = [](const SolverSpec& spec) { validateIpoptOptions(spec.options); };
  b.solve = &solveWithIpopt;
  b.set_threads = [](SolverSpec& spec, long threads) { spec.options["fd_threads"] = threads; };
  b.lift_limits = [](SolverSpec& spec) { spec.options["max_iter"] = 100000000L; };
  return b;
}

SolverBackend gaBackend() {
  SolverBackend b;
  b.family = "ga";
  b.pattern = "ga";
  b.matches = [](const std::string& name) { return name == "ga"; };
  b.abilities = [](const std::string&) { return SolverAbilities{false, false, true, true, true}; };
  b.validate = [](const SolverSpec& spec) { GaOptions::fromOptions(spec.options); };
  b.solve = &solveWithGa;
  b.set_threads = [](SolverSpec& spec, long threads) { spec.options["threads"] = threads; };
  b.lift_limits = [](SolverSpec& spec) { spec.options["generations"] = 1000000000L; };
  return b;
}

SolverBackend nloptBackend() {
  SolverBackend b;
  b.family = "nlopt";
  b.pattern = "nlopt:<ALGORITHM>";
  b.matches = &isNlopt;
  b.abilities = [](const std::string& name) {
    const bool gradients = nloptUsesGradients(name);
    const bool stochastic = name.rfind("nlopt:G", 0) == 0;  // GN_*, GD_*, G_MLSL*
    return SolverAbilities{gradients, gradients, nloptTakesEqualities(name), stochastic};
  };
  b.validate = &validateNloptSpec;  // throws for an unknown algorithm as well
  b.solve = &solveWithNlopt;
  b.set_threads = [](SolverSpec& spec, long threads) { spec.options["fd_threads"] = threads; };
  b.lift_limits = [](SolverSpec& spec) {
    spec.options["maxeval"] = 0L;
    spec.options["maxtime"] = 0.0;
  };
  return b;
}

SolverBackend pagmoBackend() {
  SolverBackend b;
  b.family = "pagmo";
  b.pattern = "pagmo:<ALGORITHM>";
  b.matches = [](const std::string& name) { return name.rfind("pagmo:", 0) == 0; };
  b.abilities = [](const std::string& name) {
    if (!isPagmoName(name)) throw std::invalid_argument(unknownPagmoAlgorithm(name));
    return SolverAbilities{false, false, true, true};
  };
  b.validate = &validatePagmoSpec;
  b.solve = &solveWithPagmo;
  b.set_threads = [](SolverSpec&, long) {};  // pagmo evaluates serially here
  b.lift_limits = [](SolverSpec& spec) { spec.options["generations"] = 1000000000L; };
  return b;
}

/// Applies `change` to one stage's spec of a hybrid and stores the stage's options back.
void changeHybridStage(SolverSpec& spec, bool global, const std::function<void(SolverSpec&)>& change) {
  SolverSpec stage = hybridStageSpec(spec, global);
  change(stage);
  setHybridStageOptions(spec, global, stage.options);
}

SolverBackend hybridBackend() {
  SolverBackend b;
  b.family = "hybrid";
  b.pattern = "hybrid:<GLOBAL>+<LOCAL>";
  b.matches = &isHybridName;
  b.abilities = [](const std::string& name) {
    const auto [global, local] = hybridParts(name);
    const SolverAbilities g = solverAbilities(global), l = solverAbilities(local);
    // Posed as the global stage wants it (the local stage starts from its points).
    return SolverAbilities{l.uses_gradients, g.prefers_epigraph, g.handles_equalities && l.handles_equalities,
                           g.stochastic || l.stochastic};
  };
  b.validate = &validateHybridSpec;
  b.solve = &solveWithHybrid;
  b.set_threads = [](SolverSpec& spec, long threads) {
    for (bool global : {true, false}) changeHybridStage(spec, global, [threads](SolverSpec& s) { setSolverThreads(s, threads); });
  };
  // The global stage keeps its own budget; the local stage runs until an outside budget stops it.
  b.lift_limits = [](SolverSpec& spec) { changeHybridStage(spec, false, &liftSolverLimits); };
  return b;
}

/// Holds a deterministic back-end's Solved to the KKT check: Solved stays only when the point is
/// verified stationary, else Stalled. A point without derivatives cannot be verified: Stalled.
void verifyStationarity(const NlpProblem& problem, const SolverSpec& spec, SolveResult& result) {
  const KktReport kkt = checkKkt(problem, result.x);
  // result.evaluations counts every evaluate() call on the problem, the check's too; one more
  // history entry (and iteration) for the check keeps the history's last count equal to it.
  result.evaluations += kkt.evaluations;
  HistoryEntry entry;
  entry.iteration = std::max(++result.iterations, result.history.empty() ? 0 : result.history.back().iteration + 1);
  entry.objective = result.objective, entry.violation = result.max_violation;
  entry.evaluations = result.evaluations, entry.elapsed_s = result.wall_time_s;
  result.history.push_back(entry);
  if (kkt.ok) result.kkt_residual = kkt.residual;
  const bool stationary = kkt.ok && kkt.residual <= spec.kkt_tolerance;
  if (!stationary) result.status = SolveStatus::Stalled;
  result.message += fmt::format("; {} [check: {} evaluations]", kkt.message, kkt.evaluations);
  if (kkt.ok && !stationary) {
    result.message += fmt::format(" > kkt_tolerance {:g}: stopped, not verified stationary", spec.kkt_tolerance);
  }
}

std::string registeredNames() {
  std::string names = "ipopt, ga, nlopt:<ALGORITHM> with <ALGORITHM> one of";
  for (const std::string& a : nloptAlgorithmNames()) names += " " + a;
  names += " (AUGLAG, AUGLAG_EQ, G_MLSL and G_MLSL_LDS take a local one: nlopt:AUGLAG:LD_LBFGS)";
  names += ", hybrid:<GLOBAL>+<LOCAL> (any two of these, e.g. hybrid:ga+nlopt:LD_SLSQP)";
  if (pagmoAvailable()) {
    names += ", pagmo:<ALGORITHM> with <ALGORITHM> one of";
    for (const std::string& a : pagmoAlgorithmNames()) names += " " + a;
  }
  return names;
}

}  // namespace

const std::vector<SolverBackend>& solverBackends() {
  static const std::vector<SolverBackend> backends = [] {
    // One by one, not from an initializer list: copying the list's elements draws a false
    // -Wmaybe-uninitialized from GCC 12 at -O3.
    std::vector<SolverBackend> all;
    all.push_back(ipoptBackend());
    all.push_back(nloptBackend());
    all.push_back(gaBackend());
    all.push_back(hybridBackend());
    if (pagmoAvailable()) all.push_back(pagmoBackend());
    return all;
  }();
  return backends;
}

const SolverBackend& solverBackend(const std::string& name) {
  for (const SolverBackend& b : solverBackends()) {
    if (b.matches(name)) return b;
  }
  throw std::invalid_argument("unknown optimizer '" + name + "'; valid names: " + registeredNames());
}

SolverAbilities solverAbilities(const std::string& name) { return solverBackend(name).abilities(name); }

Formulation formulationFor(const std::string& optimizer_name) {
  Formulation f;
  f.smooth_peaks = solverAbilities(optimizer_name).prefers_epigraph;
  return f;
}

void runSingleThreaded(SolverSpec& spec) { setSolverThreads(spec, 1); }

void setSolverThreads(SolverSpec& spec, long threads) { solverBackend(spec.name).set_threads(spec, threads); }

void liftSolverLimits(SolverSpec& spec) { solverBackend(spec.name).lift_limits(spec); }

void validateSolverSpec(const SolverSpec& spec) {
  if (!(spec.max_violation >= 0.0) || !std::isfinite(spec.max_violation)) {
    throw std::invalid_argument("solver '" + spec.name + "': max_violation must be finite and >= 0, got " +
                                std::to_string(spec.max_violation));
  }
  if (!(spec.kkt_tolerance > 0.0)) {
    throw std::invalid_argument(fmt::format("solver '{}': kkt_tolerance: expected a number > 0, got {}",
                                            spec.name, spec.kkt_tolerance));
  }
  solverBackend(spec.name).validate(spec);
}

bool usesGradients(const std::string& optimizer_name) {
  const SolverBackend* backend = nullptr;
  for (const SolverBackend& b : solverBackends()) {
    if (b.matches(optimizer_name)) backend = &b;
  }
  return backend && backend->abilities(optimizer_name).uses_gradients;
}

SolveResult solve(const NlpProblem& problem, const SolverSpec& spec, const ProgressCallback& progress) {
  const SolverBackend& backend = solverBackend(spec.name);
  SolveResult result = backend.solve(problem, spec, progress);
  // A stochastic back-end's Solved means its own stopping rule, not stationarity (a GA's best
  // point is no KKT point); only deterministic local methods are held to first-order optimality.
  const bool checked = result.status == SolveStatus::Solved && !backend.abilities(spec.name).stochastic &&
                       result.x.size() == problem.numVariables();
  if (checked) verifyStationarity(problem, spec, result);
  return result;
}

}  // namespace flexplan
