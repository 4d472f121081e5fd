#pragma once
// The verbs of the flexplan command. flexplan.cpp parses the command
// line into these option structs; each run*() does the work through planning/ and returns the
// process exit code. Bad input is thrown (UsageError, ProblemFileError, std::invalid_argument)
// and turned into exit code 2 by main.
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <span>
#include <string>
#include <vector>

#include "planning/kinds/robot_kind.hpp"
#include "planning/spec/problem_spec.hpp"

namespace flexplan::cli {

inline constexpr int kExitOk = 0;         ///< solved / feasible / command succeeded
inline constexpr int kExitNotSolved = 1;  ///< ran, but not converged, infeasible or failed
inline constexpr int kExitBadInput = 2;   ///< the input is wrong; the message says where

/// Bad command-line input that CLI11 cannot see (e.g. a vector of the wrong length).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The arguments of the options given, as typed, by option name ("--to" -> "2.0,0.9"). A verb
/// applies some options as overrides of the document; their errors quote these, not the
/// override the verb wrote.
using TypedArguments = std::map<std::string, std::string>;

/// Options shared by every verb that takes a problem.
struct ProblemOptions {
  std::string problem;             ///< name or path
  std::vector<std::string> sets;   ///< --set key.path=value, in order
};

struct CheckOptions {
  ProblemOptions problem;
  bool gradients = false;          ///< check the gradients instead of printing the problem
  std::vector<double> x;           ///< point to check; empty: the start point
  int random = 0;                  ///< > 0: this many random points inside the bounds instead
  unsigned long seed = 1;          ///< of the random points
  double tolerance = 1e-5;         ///< largest relative error that passes
  /// false: --tolerance not given, so a simulated problem whose integrator the check tightens
  /// is checked at kSimulatedTolerance (commands.cpp), what integration resolves.
  bool tolerance_given = false;
  int threads = 1;                 ///< for the perturbed evaluations
};

struct ModesOptions {
  ProblemOptions problem;
  std::vector<double> at;          ///< joint angles; empty: start.q
  std::string joints = "locked";   ///< locked | free
  int count = 0;                   ///< 0: all
  bool json = false;
};

struct SimulateOptions {
  ProblemOptions problem;
  std::vector<double> x;           ///< decision vector; empty: the start point
  std::vector<double> to;          ///< joint goal of a rest-to-rest quintic; empty: the problem's
  std::optional<double> duration;  ///< with `to`, s
  std::optional<double> dt;        ///< simulation.output_dt, s
  std::string out;                 ///< run folder; empty: results/<name>/simulate
  bool quiet = false;              ///< no report on stdout (errors still on stderr)
  std::string controller;          ///< non-empty: closed loop with the kind's controller
  TypedArguments typed;            ///< --to, --duration, --dt as typed
};

struct SolveOptions {
  ProblemOptions problem;
  std::string optimizer;           ///< empty: the problem's
  std::optional<unsigned long> seed;
  std::string out;                 ///< run folder; empty: results/<name>/<optimizer>
  bool quiet = false;
  bool animate = false;            ///< also write animation.gif (animate_command.hpp)
  double fps = 20.0;               ///< with animate: images per second
  double scale = 1.0;              ///< with animate: deflection magnification
  TypedArguments typed;            ///< --optimizer, --seed as typed
};

/// Problem directories searched for names, in order: $FLEXPLAN_PROBLEMS_PATH (colon-separated),
/// ./problems, the source tree's and the installed problems/.
std::vector<std::string> problemSearchDirs();

/// The problem named or at `name_or_path`, with overrides applied (UsageError when not found).
flexplan::ProblemSpec loadSpec(const std::string& name_or_path, const std::vector<std::string>& overrides);
flexplan::ProblemSpec loadSpec(const std::string& name_or_path,
                               std::span<const flexplan::OverrideText> overrides);
/// The problem's robot kind when `offers(kind)`; else UsageError "VERB: not available for
/// robot.type K (available for: the kinds that offer it)".
const flexplan::RobotKind& kindOffering(const flexplan::ProblemSpec& spec, const char* verb,
                                        const std::function<bool(const flexplan::RobotKind&)>& offers);
/// The problem's kind's `Capability`, or the UsageError of kindOffering().
template <class Capability>
const Capability& capabilityOffered(const flexplan::ProblemSpec& spec, const char* verb) {
  const flexplan::RobotKind& kind = kindOffering(spec, verb, [](const flexplan::RobotKind& k) {
    return k.capability<Capability>() != nullptr;
  });
  return *kind.capability<Capability>();
}

int runList();
/// Without `gradients`: validate and print the resolved problem. With it: compare the problem's
/// own gradients with finite differences (gradient_check.hpp) at x, the start point or `random`
/// points; exit 1 when an entry is beyond tolerance, 2 when the problem has no gradients.
int runCheck(const CheckOptions& options);
int runModes(const ModesOptions& options);
int runSimulate(const SimulateOptions& options);
int runSolve(const SolveOptions& options);

}  // namespace flexplan::cli
