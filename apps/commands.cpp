#include "apps/commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/animate_command.hpp"
#include "apps/control_command.hpp"
#include "apps/mpi_job.hpp"
#include "apps/output_location.hpp"
#include "planning/io/problem_file.hpp"
#include "planning/io/problem_search.hpp"
#include "planning/io/run_output.hpp"
#include "planning/nlp/gradient_check.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/kinds/modes.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/solvers/solver_registry.hpp"
#include "apps/progress.hpp"
#include "apps/signals.hpp"

namespace flexplan::cli {
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Shared helpers

std::vector<std::string> problemSearchDirs() {
  return flexplan::problemSearchDirs({
#ifdef FLEXPLAN_SOURCE_PROBLEMS
      FLEXPLAN_SOURCE_PROBLEMS,
#endif
#ifdef FLEXPLAN_INSTALLED_PROBLEMS
      FLEXPLAN_INSTALLED_PROBLEMS,
#endif
  });
}

namespace {

std::string problemPath(const std::string& name_or_path) {
  try {
    return findProblem(name_or_path, problemSearchDirs());
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());  // a problem that is not there is bad input, not a failure
  }
}

}  // namespace

ProblemSpec loadSpec(const std::string& name_or_path, const std::vector<std::string>& overrides) {
  return loadProblemFile(problemPath(name_or_path), overrides);
}

ProblemSpec loadSpec(const std::string& name_or_path, std::span<const OverrideText> overrides) {
  return loadProblemFile(problemPath(name_or_path), overrides);
}

const RobotKind& kindOffering(const ProblemSpec& spec, const char* verb,
                              const std::function<bool(const RobotKind&)>& offers) {
  const RobotKind& kind = robotKind(spec.robot_type);
  if (!offers(kind)) {
    throw UsageError(fmt::format("{}: not available for robot.type {} (available for: {})", verb,
                                 kind.name, robotKindsWith(offers)));
  }
  return kind;
}

namespace {

/// Loads, checks the optimizer section early (an unknown NLopt algorithm is bad input) and
/// poses the problem.
std::unique_ptr<PlanningProblem> buildProblem(const ProblemSpec& spec) {
  validateOptimizer(spec);
  return makePlanningProblem(spec);
}

/// Plain %g, but readable for infinite bounds.
std::string num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.6g}", v);
}

/// "[a, b, c]": round-trip precision for overrides, %g for people.
std::string listText(const std::vector<double>& values, bool exact = true) {
  std::string s;
  for (double v : values) s += (s.empty() ? "" : ", ") + (exact ? fmt::format("{:.17g}", v) : num(v));
  return "[" + s + "]";
}

/// The override `text` that `option` stands for, cited with the option's argument as typed
/// (`formatted` when the command line did not record it).
OverrideText optionOverride(std::string text, const std::string& option, const TypedArguments& typed,
                            const std::string& formatted) {
  const auto it = typed.find(option);
  return {std::move(text), option, it == typed.end() ? formatted : it->second};
}

/// A constraint name's stem (without "@<time>") split as "<base><index>": "tau1@0.25" has stem
/// "tau1", base "tau", index 1; index -1 without a trailing number.
struct NameParts {
  std::string stem;  ///< the name without "@<time>"
  std::string base;  ///< the stem without its trailing number
  long index = -1;
};

NameParts nameParts(const std::string& name) {
  NameParts p;
  p.stem = name.substr(0, name.find('@'));
  const std::size_t digits = p.stem.find_last_not_of("0123456789") + 1;
  p.base = p.stem.substr(0, digits);
  if (digits < p.stem.size() && p.stem.size() - digits < 10)
    p.index = std::stol(p.stem.substr(digits));
  return p;
}

/// Names joined by ", ", grouped so that thousands of per-sample rows stay readable: the rows of
/// one quantity on the time grid ("tau1@0", "tau1@0.01", ...) become "tau1 @ 201 grid times", and
/// quantities numbered in a row with the same count are joined, wherever they appear:
/// "q_max1..3, q_min1..3, tau1..3 @ 201 grid times".
std::string constraintList(const std::vector<std::string>& names) {
  struct Stem {
    long index;
    std::size_t count;
    std::string first;  // its first full name, for a row that is not on a grid
  };
  std::vector<std::string> bases;                                    // first-appearance order
  std::map<std::string, std::vector<Stem>> by_base;                  // stems of each base, in order
  std::map<std::string, std::pair<std::string, std::size_t>> where;  // stem -> (base, position)
  for (const std::string& name : names) {
    const NameParts p = nameParts(name);
    auto [it, added] = where.try_emplace(p.stem, p.base, by_base[p.base].size());
    if (added) {
      if (by_base[p.base].empty()) bases.push_back(p.base);
      by_base[p.base].push_back({p.index, 0, name});
    }
    by_base[it->second.first][it->second.second].count += 1;
  }
  std::string list;
  for (const std::string& base : bases) {
    const std::vector<Stem>& stems = by_base[base];
    for (std::size_t i = 0; i < stems.size();) {
      std::size_t j = i + 1;
      while (stems[i].index >= 0 && j < stems.size() && stems[j].index == stems[j - 1].index + 1 &&
             stems[j].count == stems[i].count)
        ++j;
      std::string item = stems[i].index >= 0 ? base + std::to_string(stems[i].index) : base;
      if (j - i > 1) item += ".." + std::to_string(stems[j - 1].index);
      if (stems[i].count > 1)
        item += fmt::format(" @ {} grid times", stems[i].count);
      else if (j - i == 1)
        item = stems[i].first;  // a single row keeps its name as it is
      list += (list.empty() ? "" : ", ") + item;
      i = j;
    }
  }
  return list;
}

/// Every entry of a command-line list is a finite number (CLI11 reads "nan" and "inf").
void requireFinite(const std::string& option, const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]))
      throw UsageError(fmt::format("{}: entry {}: expected a finite number, got {}", option, i + 1, num(values[i])));
  }
}

std::vector<double> toStd(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

/// The first comment line of a problem file, else its `name:` value.
std::string problemDescription(const std::string& path) {
  std::ifstream in(path);
  std::string line, name;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      const auto text = line.find_first_not_of("# \t", first);
      if (text != std::string::npos) return line.substr(text);
      continue;
    }
    if (name.empty() && line.rfind("name:", 0) == 0) name = line.substr(line.find_first_not_of(" \t", 5));
  }
  return name;
}

/// "interrupted by SIGTERM" / "by Ctrl-C (SIGINT)".
std::string interruptedNote() {
  return stopSignal() == SIGTERM ? "interrupted by SIGTERM" : "interrupted by Ctrl-C (SIGINT)";
}

void reportPlots(const PlotReport& report) {
  for (const std::string& w : report.warnings) fmt::print(stderr, "flexplan: warning: {}\n", w);
}

void printMetrics(const RunRecord& record) {
  for (const auto& [key, value] : record.metrics) fmt::print("  {:<26} {}\n", key, num(value));
}

void printSimulationStats(const RunRecord& record) {
  fmt::print("simulation: {} samples, {} steps, {} rhs evaluations, {:.3g} s\n", record.table.rows(),
             record.stats.steps, record.stats.rhs_evaluations, record.stats.wall_time_s);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// list, check, modes

int runList() {
  const std::vector<std::string> dirs = problemSearchDirs();
  const std::vector<std::string> names = listProblems(dirs);
  std::size_t width = 0;
  for (const auto& n : names) width = std::max(width, n.size());
  for (const auto& n : names) fmt::print("{:<{}}  {}\n", n, width, problemDescription(findProblem(n, dirs)));
  if (names.empty()) fmt::print(stderr, "flexplan: no problem files found (searched the problems path)\n");
  return kExitOk;
}

namespace {
int runGradientCheck(const CheckOptions& options);
}  // namespace

int runCheck(const CheckOptions& check) {
  if (check.gradients) return runGradientCheck(check);
  const ProblemOptions& options = check.problem;
  const ProblemSpec spec = loadSpec(options.problem, options.sets);
  const auto problem = buildProblem(spec);
  fmt::print("# {} from {}, hash {}\n{}", spec.name, spec.source, problemHash(spec), spec.resolved_yaml);
  if (!spec.resolved_yaml.empty() && spec.resolved_yaml.back() != '\n') fmt::print("\n");

  const auto& vars = problem->variables();
  const Eigen::VectorXd start = problem->startPoint();  // with initial_guess applied
  std::size_t width = 4;
  for (const auto& v : vars) width = std::max(width, v.name.size());
  fmt::print("\ndecision variables: {}\n", vars.size());
  fmt::print("  {:<{}}  {:<6} {:>12} {:>12} {:>12}\n", "name", width, "unit", "lower", "upper", "start");
  for (std::size_t i = 0; i < vars.size(); ++i)
    fmt::print("  {:<{}}  {:<6} {:>12} {:>12} {:>12}\n", vars[i].name, width, vars[i].unit, num(vars[i].lower),
               num(vars[i].upper), num(start[static_cast<Eigen::Index>(i)]));
  const std::string list = constraintList(problem->constraintNames());
  fmt::print("constraints: {}{}\n", problem->numConstraints(), list.empty() ? "" : " (" + list + ")");
  fmt::print("optimizer: {}\n", spec.optimizer.name);
  fmt::print("gradients: {}\n", problem->providesGradients()
                                     ? "exact, the problem's own (simulation.gradient: sensitivity)"
                                     : "finite differences by the gradient solvers (simulation.gradient: finite_difference)");
  return kExitOk;
}

int runModes(const ModesOptions& options) {
  const ProblemSpec spec = loadSpec(options.problem.problem, options.problem.sets);
  Eigen::VectorXd q = spec.start_q;
  if (!options.at.empty()) {
    requireFinite("--at", options.at);
    if (options.at.size() != static_cast<std::size_t>(q.size()))
      throw UsageError(fmt::format("--at: expected {} joint angles (one per joint), got {}", q.size(),
                                   options.at.size()));
    q = Eigen::Map<const Eigen::VectorXd>(options.at.data(), q.size());
  }
  const RobotKind& kind = robotKind(spec.robot_type);
  const auto* modes = kind.capability<ModesCapability>();
  if (modes == nullptr) {
    throw UsageError(fmt::format("modes: robot.type {} has no flexible modes (kinds with modes: {})", kind.name,
                                 robotKindsWith<ModesCapability>()));
  }
  std::vector<double> hz = modes->modes(spec, {q, options.joints == "free"});
  if (options.count > 0 && hz.size() > static_cast<std::size_t>(options.count))
    hz.resize(static_cast<std::size_t>(options.count));

  if (options.json) {
    nlohmann::ordered_json j;
    j["problem"] = spec.name;
    j["joints"] = options.joints;
    j["q"] = toStd(q);
    j["frequencies_hz"] = hz;
    fmt::print("{}\n", j.dump(2));
    return kExitOk;
  }
  fmt::print("{}: natural frequencies at q = {} rad, joints {}\n", spec.name, listText(toStd(q), false), options.joints);
  fmt::print("  mode  frequency [Hz]\n");
  for (std::size_t i = 0; i < hz.size(); ++i) fmt::print("  {:>4}  {:>14.6g}\n", i + 1, hz[i]);
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// simulate

namespace {

/// --to/--duration/--dt as overrides after the user's --set, so they win and the resolved
/// document (and its hash) says what was simulated.
std::vector<OverrideText> simulateOverrides(const SimulateOptions& o) {
  // A simulation looks at the motion x describes: the direct objective, no epigraph bound in x
  // (a --set objective.form after this still wins).
  std::vector<OverrideText> sets = {OverrideText("objective.form=direct")};
  for (const std::string& set : o.problem.sets) sets.emplace_back(set);
  if (!o.to.empty()) {
    requireFinite("--to", o.to);
    if (!o.duration) throw UsageError("--to needs --duration");
    if (!(*o.duration > 0)) throw UsageError(fmt::format("--duration: expected a time > 0 s, got {}", *o.duration));
    const double T = *o.duration;
    const auto to = [&](std::string text) {
      return optionOverride(std::move(text), "--to", o.typed, listText(o.to, false));
    };
    const auto duration = [&](std::string text) {
      return optionOverride(std::move(text), "--duration", o.typed, num(T));
    };
    sets.push_back(to("goal={q: " + listText(o.to) + "}"));
    sets.push_back(to("trajectory.via_points=0"));
    sets.push_back(duration(fmt::format("trajectory.segment_durations=[{:.17g}]", T)));
    sets.push_back(to("trajectory.free_durations=false"));
    sets.push_back(duration(fmt::format("objective.window=[0, {:.17g}]", T)));
    sets.push_back(to("initial_guess=~"));  // names of the file's variables (via points) are gone
  } else if (o.duration) {
    throw UsageError("--duration is only used with --to");
  }
  if (o.dt) {
    sets.push_back(optionOverride(fmt::format("simulation.output_dt={:.17g}", *o.dt), "--dt", o.typed, num(*o.dt)));
  }
  return sets;
}

Eigen::VectorXd simulatePoint(const PlanningProblem& problem, const std::vector<double>& x) {
  if (x.empty()) return problem.startPoint();
  const auto names = problem.variableNames();
  if (x.size() != names.size()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw UsageError(fmt::format("--x: expected {} values ({}), got {}", names.size(),
                                 list.empty() ? "the problem has no decision variables" : list, x.size()));
  }
  const auto& vars = problem.variables();
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] >= vars[i].lower && x[i] <= vars[i].upper)) {
      throw UsageError(fmt::format("--x: {} (entry {}) expected within [{}, {}] {}, got {}", vars[i].name, i + 1,
                                   num(vars[i].lower), num(vars[i].upper), vars[i].unit, num(x[i])));
    }
  }
  return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
}

/// A peak or an RMS from two or three samples is not a measurement: --dt must leave at least
/// kMinSamples samples in the simulated motion.
void requireSamplesInMotion(double dt, const RunRecord& record) {
  constexpr Eigen::Index kMinSamples = 10;
  if (record.table.rows() == 0 || record.table.rows() >= kMinSamples) return;
  const double simulated = record.table(record.table.rows() - 1, 0) - record.table(0, 0);
  throw UsageError(fmt::format("--dt: expected at most {} s (a tenth of the simulated {} s), got {} s",
                               num(simulated / (kMinSamples - 1)), num(simulated), num(dt)));
}

}  // namespace

int runSimulate(const SimulateOptions& options) {
  if (!options.controller.empty()) return runControlledSimulate(options);
  const ProblemSpec spec = loadSpec(options.problem.problem, simulateOverrides(options));
  const auto problem = makePlanningProblem(spec);
  const Eigen::VectorXd x = simulatePoint(*problem, options.x);
  const OutputFolder folder = prepareRunFolder(options.out, spec.name, "simulate");
  const fs::path& dir = folder.path();
  const RunRecord record = recordAt(*problem, x);
  if (options.dt) requireSamplesInMotion(*options.dt, record);

  const FinalWriteGuard writing;
  const RunContext context = makeRunContext("simulate", spec, problem->variableNames());
  writeSimulationSummaryJson(dir, context, x, record);  // the small, essential file first
  if (record.table.rows() > 0) writeTrajectoryCsv(dir, record);
  const PlotReport plots = writePlots(dir, record, nullptr);
  reportPlots(plots);  // warnings, on stderr

  if (!record.ok) fmt::print(stderr, "flexplan: {}: simulation failed: {}\n", spec.name, record.message);
  if (!options.quiet) {
    if (record.ok) fmt::print("{}: simulated\n", spec.name);
    printSimulationStats(record);
    printMetrics(record);
    fmt::print("run folder: {}\n", dir.string());
  }
  return record.ok ? kExitOk : kExitNotSolved;
}

// ---------------------------------------------------------------------------------------------
// solve

namespace {

/// --optimizer and --seed as overrides after the user's --set. optimizer.options belong to one
/// back-end (the seed file's max_iter is Ipopt's; the GA rejects it), so switching to another
/// optimizer drops the file's options first; the user's --set optimizer.options.* still apply.
std::vector<OverrideText> solveOverrides(const SolveOptions& o, const std::string& path) {
  const auto optimizer = [&](std::string text) {
    return optionOverride(std::move(text), "--optimizer", o.typed, o.optimizer);
  };
  std::vector<OverrideText> sets;
  // The file's optimizer after the user's --set, learnt without its options: they may belong to
  // another optimizer than the one the user's options are for, which the loader would refuse.
  std::vector<std::string> probe = o.problem.sets;
  probe.push_back("optimizer.options={}");
  if (!o.optimizer.empty() && loadProblemFile(path, probe).optimizer.name != o.optimizer)
    sets = {optimizer("optimizer.name=" + o.optimizer), optimizer("optimizer.options={}")};
  for (const std::string& set : o.problem.sets) sets.emplace_back(set);
  if (!o.optimizer.empty()) sets.push_back(optimizer("optimizer.name=" + o.optimizer));
  if (o.seed) {
    sets.push_back(optionOverride(fmt::format("optimizer.seed={}", *o.seed), "--seed", o.typed,
                                  std::to_string(*o.seed)));
  }
  return sets;
}

void printResult(const SolveResult& r, const PlanningProblem& problem) {
  fmt::print("{:<16} {}\n", "status", toString(r.status));
  if (!r.message.empty()) fmt::print("{:<16} {}\n", "message", r.message);
  fmt::print("{:<16} {}\n", "optimizer", r.optimizer);
  fmt::print("{:<16} {}\n", "objective", num(r.objective));
  fmt::print("{:<16} {}\n", "max violation", num(r.max_violation));
  fmt::print("{:<16} {}\n", "iterations", r.iterations);
  fmt::print("{:<16} {} ({} with gradients)\n", "evaluations", r.evaluations, r.gradient_evaluations);
  fmt::print("{:<16} {:.3f} s\n", "wall time", r.wall_time_s);
  const auto& vars = problem.variables();
  if (r.x.size() != static_cast<Eigen::Index>(vars.size())) return;
  std::size_t width = 1;
  for (const auto& v : vars) width = std::max(width, v.name.size());
  fmt::print("x:\n");
  for (std::size_t i = 0; i < vars.size(); ++i)
    fmt::print("  {:<{}}  {:>14.8g} {}\n", vars[i].name, width, r.x[static_cast<Eigen::Index>(i)], vars[i].unit);
}

}  // namespace

int runSolve(const SolveOptions& options) {
  const std::string path = problemPath(options.problem.problem);
  const ProblemSpec spec = loadProblemFile(path, solveOverrides(options, path));
  const auto problem = buildProblem(spec);
  problem->startPoint();  // an unknown initial_guess name is bad input before any work is done
  SolverSpec solver = spec.optimizer;
  MpiJob job;  // one rank unless started by mpirun / srun: then the GA's generations are shared
  if (job.size() > 1) {
    if (job.rank() > 0) return job.serveEvaluations(*problem);
    solver.batch_evaluator = job.batchEvaluator();
    if (!solverAbilities(solver.name).batch_evaluations)
      fmt::print(stderr,
                 "flexplan: note: {} does not spread its evaluations over MPI ranks; ranks 1..{} "
                 "stay idle\n",
                 solver.name, job.size() - 1);
  }
  // The run folder exists, is writable and is ours before an hour of optimization starts.
  const OutputFolder folder = prepareRunFolder(options.out, spec.name, spec.optimizer.name);
  const fs::path& dir = folder.path();

  SolveResult result;
  {
    ProgressReporter progress(!options.quiet);
    result = solve(*problem, solver, [&](const HistoryEntry& e) { return progress.update(e); });
    progress.finish();
  }
  if (result.status == SolveStatus::InvalidProblem) {
    // Options the back-end rejected are bad input, found only once it started.
    throw UsageError(fmt::format("optimizer {}: {}", spec.optimizer.name, result.message));
  }

  const FinalWriteGuard writing;  // a repeated signal now must not cut the write short
  const RunRecord record = recordOfResult(*problem, result);
  printResult(result, *problem);  // on stdout first: kept even if the disk fails below
  if (!record.ok) fmt::print(stderr, "flexplan: simulation of the result failed: {}\n", record.message);
  if (ProgressReporter::interrupted()) fmt::print("{:<16} {}\n", "note", interruptedNote());
  reportPlots(writeSolveRunFolder(dir, spec, *problem, result, record, true));
  if (options.animate && result.x.size() == problem->numVariables()) {
    animateRun(dir, *problem, result.x, {options.fps, options.scale});
  }
  fmt::print("{:<16} {}\n", "run folder", dir.string());
  return isSuccess(result.status) ? kExitOk : kExitNotSolved;
}

// ---------------------------------------------------------------------------------------------
// check --gradients

namespace {

/// Finite differences of simulated values divide the integrator's error by the step (1e-2 ..
/// 1e-8 relative): at a problem's working tolerances that noise swamps the reference and the
/// check fails gradients that are right. The check therefore integrates more accurately than
/// the file asks (both sides, so they describe the same model), and says so: with the kind's
/// own integrator settings for gradient checks where it has them (the simulation.* entries of
/// its gradientCheckOverrides, e.g. a higher BDF order: at BDF2 a 1e-10 tolerance takes so many
/// steps that round-off spoils the reference again), else kTightening times the file's.
constexpr double kTightening = 1e-3;
constexpr double kTightestRtol = 1e-10;  // CVODES' limit in double precision, about
/// Default tolerance when the integrator was tightened: even at rtol 1e-10 the sensitivities
/// and the differenced simulations of a stiff flexible mesh agree to ~1e-4 relative, so 1e-5
/// failed right gradients; 1e-3 still catches a wrong derivative (errors of order one).
constexpr double kSimulatedTolerance = 1e-3;

/// The simulation.* entries of the kind's gradientCheckOverrides; never its model coarsening,
/// so the check is of the file's model.
std::vector<std::string> kindIntegratorSettings(const ProblemSpec& spec) {
  const RobotKind& kind = robotKind(spec.robot_type);
  std::vector<std::string> sets;
  if (!kind.gradientCheckOverrides) return sets;
  for (std::string& set : kind.gradientCheckOverrides(spec)) {
    if (set.rfind("simulation.", 0) == 0) sets.push_back(std::move(set));
  }
  return sets;
}

std::vector<std::string> tightIntegrator(const std::string& problem, const std::vector<std::string>& sets,
                                         std::string& note) {
  const SimulationSpec sim = loadSpec(problem, sets).simulation;
  std::vector<std::string> tight = kindIntegratorSettings(loadSpec(problem, sets));
  if (tight.empty()) {
    tight.push_back(fmt::format("simulation.rtol={:.17g}", std::max(sim.rtol * kTightening, kTightestRtol)));
    tight.push_back(fmt::format("simulation.atol={:.17g}", std::max(sim.atol * kTightening, kTightestRtol * 1e-2)));
  }
  tight.push_back(fmt::format("simulation.max_steps={}", std::max<long>(sim.max_steps, 20 * sim.max_steps)));
  std::vector<std::string> all = sets;
  all.insert(all.end(), tight.begin(), tight.end());
  const SimulationSpec after = loadSpec(problem, all).simulation;
  if (!(after.rtol < sim.rtol || after.atol < sim.atol)) return {};  // the file is as tight already
  std::string settings;
  for (const std::string& set : tight) {
    const bool tolerance = set.rfind("simulation.rtol=", 0) == 0 || set.rfind("simulation.atol=", 0) == 0 ||
                           set.rfind("simulation.max_steps=", 0) == 0;
    if (!tolerance) settings += (settings.empty() ? "" : ", ") + set;
  }
  note = fmt::format(
      "# integrator tightened for an accurate finite-difference reference: rtol {} -> {}, atol {} -> {}{}\n",
      num(sim.rtol), num(after.rtol), num(sim.atol), num(after.atol),
      settings.empty() ? std::string() : "; the robot kind's settings " + settings);
  return tight;
}

int runGradientCheck(const CheckOptions& options) {
  std::vector<std::string> sets = options.problem.sets;
  std::string note;
  const std::vector<std::string> tight = tightIntegrator(options.problem.problem, sets, note);
  sets.insert(sets.end(), tight.begin(), tight.end());
  const ProblemSpec spec = loadSpec(options.problem.problem, sets);
  const auto problem = buildProblem(spec);
  if (!problem->providesGradients()) {
    throw UsageError(fmt::format(
        "check --gradients: problem {} provides no gradients of its own (simulation.gradient = {}), so there "
        "is nothing to compare; where the robot type has them, try --set simulation.gradient=sensitivity",
        spec.name, spec.simulation.gradient.empty() ? "the robot's default" : spec.simulation.gradient));
  }
  const std::vector<Eigen::VectorXd> points =
      options.random > 0 ? randomPointsInBounds(*problem, options.random, options.seed)
                         : std::vector<Eigen::VectorXd>{simulatePoint(*problem, options.x)};
  const bool simulated_default = !tight.empty() && !options.tolerance_given;
  const double tolerance = simulated_default ? kSimulatedTolerance : options.tolerance;
  if (simulated_default) {
    note += fmt::format("# tolerance {} for simulated gradients (what the tightened integration resolves; "
                        "--tolerance to change)\n", num(tolerance));
  }
  const GradientCheckOptions check{tolerance, 0.0, options.threads};
  check.validate();
  fmt::print("# {} from {}, hash {}\n{}", spec.name, spec.source, problemHash(spec), note);
  std::size_t passed = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (points.size() > 1) fmt::print("\npoint {} of {}:\n", k + 1, points.size());
    const GradientCheckReport report = checkGradients(*problem, points[k], check);
    fmt::print("{}", formatGradientReport(report));
    passed += report.passed ? 1 : 0;
  }
  if (points.size() > 1) fmt::print("\n{} of {} points passed\n", passed, points.size());
  return passed == points.size() ? kExitOk : kExitNotSolved;
}

}  // namespace

}  // namespace flexplan::cli
