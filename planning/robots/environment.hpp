#pragma once
// A problem file's environment as the clearance term's obstacles (terms/clearance.hpp), shared by
// the robot kinds that move among obstacles.
#include <vector>

#include "planning/io/problem_spec.hpp"
#include "planning/terms/clearance.hpp"

namespace flexplan {

/// One Obstacle per environment.obstacles entry, its row named clearance1, clearance2, ...
std::vector<Obstacle> clearanceObstacles(const EnvironmentSpec& environment);

}  // namespace flexplan
