// flexplan: the command. Parses the command line with CLI11 and hands
// over to commands.cpp; everything thrown ends here and becomes a message and an exit code:
//   0 success, 1 ran but not solved / failed, 2 bad input.
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "apps/accuracy_command.hpp"
#include "apps/animate_command.hpp"
#include "apps/baselines_command.hpp"
#include "apps/robustness_command.hpp"
#include "apps/cli_checks.hpp"
#include "apps/commands.hpp"
#include "apps/compare_command.hpp"
#include "apps/identify_command.hpp"
#include "apps/inspect_command.hpp"
#include "planning/io/problem_file.hpp"
#include "flexplan/version.hpp"
#include "apps/sweep_command.hpp"

namespace {

using namespace flexplan::cli;

void addProblemOptions(CLI::App* cmd, ProblemOptions& o) {
  cmd->add_option("PROBLEM", o.problem, "problem file, or a name from the problems path")->required();
  // One value per --set: a repeated option, never swallowing the PROBLEM that may follow it.
  cmd->add_option("--set", o.sets, "override a value of the problem file: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
}

/// A comma-separated list of numbers as one argument ("--at 0.2,0.8,0.6").
CLI::Option* addList(CLI::App* cmd, const std::string& name, std::vector<double>& values,
                     const std::string& help) {
  return addNumberList(cmd, name, values, help);
}

std::string errorMessage(const CLI::App*, const CLI::Error& e) {
  return fmt::format("flexplan: error: {}\nRun with --help for more information.\n", e.what());
}

int fail(int code, const std::string& message) {
  fmt::print(stderr, "flexplan: error: {}\n", message);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flexplan: optimization-based motion planning of flexible redundant manipulators"};
  app.set_version_flag("--version", std::string("flexplan ") + flexplan::kVersion);
  app.require_subcommand(1);
  app.failure_message(errorMessage);

  auto* list = app.add_subcommand("list", "list the named problems in the problems path");

  CheckOptions check;
  auto* check_cmd = app.add_subcommand("check", "validate a problem; print it resolved, its variables and constraints (--gradients: check its gradients)");
  addProblemOptions(check_cmd, check.problem);
  auto* gradients_flag = check_cmd->add_flag("--gradients", check.gradients,
      "compare the problem's own gradients with finite differences; exit 1 beyond --tolerance");
  auto* check_x = addList(check_cmd, "--x", check.x, "point to check, in the order `check` lists (default: the start point)");
  auto* random_opt = check_cmd->add_option("--random", check.random, "check N random points inside the bounds instead")
      ->check(positiveNumber());
  auto* seed_opt = check_cmd->add_option("--seed", check.seed, "seed of the --random points")
      ->check(nonNegativeNumber())->capture_default_str();
  auto* tolerance_opt = check_cmd->add_option("--tolerance", check.tolerance, "largest relative error that passes")
      ->check(positiveNumber())->capture_default_str();
  auto* threads_opt = check_cmd->add_option("--threads", check.threads, "threads for the perturbed evaluations")
      ->check(CLI::Range(1, 1024))->capture_default_str();
  for (CLI::Option* o : {check_x, random_opt, tolerance_opt, threads_opt}) o->needs(gradients_flag);
  random_opt->excludes(check_x);
  seed_opt->needs(random_opt);

  ModesOptions modes;
  auto* modes_cmd = app.add_subcommand("modes", "natural frequencies (Hz) of the flexible model at a configuration");
  addProblemOptions(modes_cmd, modes.problem);
  addList(modes_cmd, "--at", modes.at, "joint angles, rad (default: start.q)");
  modes_cmd->add_option("--joints", modes.joints, "joint condition")
      ->check(CLI::IsMember({"locked", "free"}))
      ->capture_default_str();
  modes_cmd->add_option("--count", modes.count, "print only the lowest N (default: all)")->check(nonNegativeNumber());
  modes_cmd->add_flag("--json", modes.json, "print a JSON object");

  SimulateOptions sim;
  auto* sim_cmd = app.add_subcommand("simulate", "simulate the start point (or --x, or a quintic --to a joint goal)");
  addProblemOptions(sim_cmd, sim.problem);
  auto* x_opt = addList(sim_cmd, "--x", sim.x, "decision vector, in the order `check` lists");
  auto* to_opt = addList(sim_cmd, "--to", sim.to, "joint goal, rad: a rest-to-rest quintic from start.q");
  auto* duration_opt = sim_cmd->add_option("--duration", sim.duration, "duration of the --to motion, s");
  to_opt->needs(duration_opt)->excludes(x_opt);
  duration_opt->needs(to_opt);
  sim_cmd->add_option("--dt", sim.dt, "output sampling, s (simulation.output_dt)")->check(positiveNumber());
  sim_cmd->add_option("--out", sim.out, "run folder (default: results/<name>/simulate)");
  sim_cmd->add_flag("--quiet,-q", sim.quiet, "no report on stdout");
  sim_cmd->add_option("--controller", sim.controller, "closed loop with one of the robot kind's controllers (e.g. gough_stewart: joint_pd, cfc_rigid, cfc_friction); run folder results/<name>/simulate-<controller>")
      ->excludes(x_opt)->excludes(to_opt);

  SolveOptions solve;
  auto* solve_cmd = app.add_subcommand("solve", "solve the planning problem and write a run folder");
  addProblemOptions(solve_cmd, solve.problem);
  auto* optimizer_opt = solve_cmd->add_option("--optimizer", solve.optimizer, "ipopt | ga | nlopt:<ALGORITHM> (optimizer.name; another optimizer than the file's drops the file's optimizer.options)")
      ->check(notBlank());
  solve_cmd->add_option("--seed", solve.seed, "random seed (optimizer.seed)")->check(nonNegativeNumber());
  solve_cmd->add_option("--out", solve.out, "run folder (default: results/<name>/<optimizer>)");
  solve_cmd->add_flag("--quiet,-q", solve.quiet, "no progress line");
  auto* animate_flag = solve_cmd->add_flag("--animate", solve.animate, "also write animation.gif into the run folder");
  solve_cmd->add_option("--fps", solve.fps, "with --animate: images per second")
      ->check(CLI::Range(0.1, 100.0))
      ->needs(animate_flag);
  solve_cmd->add_option("--scale", solve.scale, "with --animate: magnify the elastic deflection K times")
      ->check(CLI::PositiveNumber)
      ->needs(animate_flag);

  InspectOptions kinematics, dynamics;
  auto* kinematics_cmd = addKinematicsCommand(app, kinematics);
  auto* dynamics_cmd = addDynamicsCommand(app, dynamics);

  AccuracyCommandOptions accuracy;
  auto* accuracy_cmd = addAccuracyCommand(app, accuracy);

  SweepCommandOptions sweep;
  auto* sweep_cmd = addSweepCommand(app, sweep);

  CompareCommandOptions compare;
  auto* compare_cmd = addCompareCommand(app, compare);

  BaselinesOptions baselines;
  auto* baselines_cmd = addBaselinesCommand(app, baselines);

  RobustnessOptions robustness;
  auto* robustness_cmd = addRobustnessCommand(app, robustness);

  AnimateOptions animate;
  auto* animate_cmd = addAnimateCommand(app, animate);
  IdentifyOptions identify;
  auto* identify_cmd = addIdentifyCommand(app, identify);

  // CLI11 would take a mistyped verb for a stray argument and say only "A subcommand is required".
  if (const std::string unknown = unknownSubcommand(app, argc, argv); !unknown.empty())
    return fail(kExitBadInput, unknown);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help / version / the error
    return code == 0 ? kExitOk : kExitBadInput;
  }

  check.tolerance_given = tolerance_opt->count() > 0;
  sim.typed = typedArguments(*sim_cmd);
  solve.typed = typedArguments(*solve_cmd);
  try {
    if (list->parsed()) return runList();
    if (check_cmd->parsed()) return runCheck(check);
    if (modes_cmd->parsed()) return runModes(modes);
    if (kinematics_cmd->parsed()) return runKinematics(kinematics);
    if (dynamics_cmd->parsed()) return runDynamics(dynamics);
    if (accuracy_cmd->parsed()) return runAccuracyCommand(accuracy);
    if (sim_cmd->parsed()) return runSimulate(sim);
    if (solve_cmd->parsed() && optimizer_opt->count() > 0 && solve.optimizer.find_first_not_of(" \t") == std::string::npos)
      return fail(kExitBadInput, "--optimizer: expected a name, got \"" + solve.optimizer + "\"");  // CLI11 skips checks of ''
    if (solve_cmd->parsed()) return runSolve(solve);
    if (sweep_cmd->parsed()) return runSweepCommand(sweep);
    if (compare_cmd->parsed()) return runCompare(compare);
    if (baselines_cmd->parsed()) return runBaselines(baselines);
    if (robustness_cmd->parsed()) return runRobustness(robustness);
    if (animate_cmd->parsed()) return runAnimate(animate);
    if (identify_cmd->parsed()) return runIdentify(identify);
    return fail(kExitBadInput, "no command given");
  } catch (const flexplan::ProblemFileError& e) {
    return fail(kExitBadInput, e.what());  // already "file:line:col: key.path: message"
  } catch (const UsageError& e) {
    return fail(kExitBadInput, e.what());
  } catch (const std::invalid_argument& e) {
    return fail(kExitBadInput, e.what());  // the problem cannot be posed as given
  } catch (const std::exception& e) {
    return fail(kExitNotSolved, e.what());
  } catch (...) {
    return fail(kExitNotSolved, "unknown exception");
  }
}
