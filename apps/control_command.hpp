#pragma once
// flexplan simulate PROBLEM --controller NAME: a closed-loop simulation with one of the robot
// kind's own controllers (RobotKind::controllers / ::simulateControlled), generic over kinds; a
// kind without controllers, or an unknown controller, is bad input (exit 2). Writes
// trajectory.csv (the kind's columns) and summary.json ({problem, robot_type, controller, ok,
// message, and the kind's summary items}) into --out (default results/<name>/simulate-<NAME>).
#include "apps/commands.hpp"

namespace flexplan::cli {

int runControlledSimulate(const SimulateOptions& options);

}  // namespace flexplan::cli
