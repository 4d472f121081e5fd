#pragma once
// flexplan kinematics | dynamics: the model-inspection verbs, generic over robot kinds (each kind
// answers through its RobotKind::kinematics / ::dynamics; a kind without one says so).
//   kinematics PROBLEM (--q v,... | --pose x,y,z,a,b,c) [--json]
//   dynamics   PROBLEM --q .. --qd .. --qdd .. | --pose .. --velocity .. --acceleration .. [--json]
// JSON numbers are printed at full (round-trip) precision; a pose is {x, y, z, alpha, beta, gamma}
// with R = Rz(alpha)·Ry(beta)·Rx(gamma).
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "planning/kinds/inspection.hpp"

namespace flexplan::cli {

struct InspectOptions {
  ProblemOptions problem;
  std::vector<double> q, qd, qdd;                    ///< joint motion
  std::vector<double> carriage;                      ///< joints held fixed with --pose
  std::vector<double> pose, velocity, acceleration;  ///< 6 each: a pose motion
  bool json = false;
  bool regressor = false;  ///< dynamics --regressor
};

CLI::App* addKinematicsCommand(CLI::App& app, InspectOptions& options);
CLI::App* addDynamicsCommand(CLI::App& app, InspectOptions& options);
int runKinematics(const InspectOptions& options);
int runDynamics(const InspectOptions& options);
/// Prints an inspection report as text (headed "<name> (<kind>): <verb>") or as one JSON object
/// (full precision); returns kExitOk.
int printReport(const flexplan::ProblemSpec& spec, const char* verb, const flexplan::InspectionReport& report,
                bool as_json);

}  // namespace flexplan::cli
