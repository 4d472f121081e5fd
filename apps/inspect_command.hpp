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

#include "commands.hpp"

namespace flexplan::cli {

struct InspectOptions {
  ProblemOptions problem;
  std::vector<double> q, qd, qdd;                    ///< joint motion
  std::vector<double> pose, velocity, acceleration;  ///< 6 each: a pose motion
  bool json = false;
  bool regressor = false;  ///< dynamics --regressor
};

CLI::App* addKinematicsCommand(CLI::App& app, InspectOptions& options);
CLI::App* addDynamicsCommand(CLI::App& app, InspectOptions& options);
int runKinematics(const InspectOptions& options);
int runDynamics(const InspectOptions& options);

}  // namespace flexplan::cli
