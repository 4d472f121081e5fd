#pragma once
// What the modes verb (flexplan modes) asks a robot kind with a flexible model: its natural
// frequencies at a posture, joints locked or free.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/spec/problem_spec.hpp"

namespace flexplan {

/// flexplan modes: natural frequencies of a flexible model.
struct ModesQuery {
  Eigen::VectorXd q;          ///< n; empty = start.q
  bool free_joints = false;   ///< joints free instead of locked
};

/// The modes verb: natural frequencies in Hz, ascending (throws std::invalid_argument for a bad
/// posture).
struct ModesCapability {
  static constexpr const char* verb = "modes";
  std::function<std::vector<double>(const ProblemSpec&, const ModesQuery&)> modes;
};

}  // namespace flexplan
