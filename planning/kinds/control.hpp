#pragma once
// What closed-loop runs (flexplan simulate --controller NAME) ask a robot kind and get back: the
// controllers it offers and one run of one of them on the problem's motion.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/spec/problem_spec.hpp"
#include "planning/kinds/inspection.hpp"

namespace flexplan {

/// flexplan simulate --controller NAME: a closed-loop run of the kind's own controller.
struct ControlledRun {
  bool ok = true;
  std::string message;               ///< why it failed, when !ok
  std::vector<std::string> columns;  ///< trajectory.csv header (first "t")
  Eigen::MatrixXd table;             ///< samples x columns.size()
  InspectionReport summary;          ///< e.g. rms_error, peak_error
};

/// Closed-loop runs: the controllers' names and the run of one of them (throws
/// std::invalid_argument for a bad controller or problem). Both or neither: one capability.
struct ControlCapability {
  static constexpr const char* verb = "simulate --controller";
  std::vector<std::string> controllers;
  std::function<ControlledRun(const ProblemSpec&, const std::string& controller)> simulate;
};

}  // namespace flexplan
