#pragma once
// A problem file's environment as the clearance term's obstacles (terms/clearance.hpp), shared by
// the robot kinds that move among obstacles.
#include <vector>

#include "planning/spec/problem_spec.hpp"
#include "planning/terms/clearance.hpp"

namespace flexplan {

/// One Obstacle per environment.obstacles entry, its row named clearance1, clearance2, ...
std::vector<Obstacle> clearanceObstacles(const EnvironmentSpec& environment);

/// Refuses a start or goal whose ball (centre p, m; radius m, >= 0) overlaps an obstacle: no
/// motion from or to it is feasible, so `check` and `simulate` say so instead of only `solve`.
/// Throws std::invalid_argument "<key>: inside obstacle <k> (environment.obstacles[<k-1>]) ...".
void requireClearOfObstacles(const EnvironmentSpec& environment, const Eigen::Vector3d& p, double radius,
                             const std::string& key);

}  // namespace flexplan
