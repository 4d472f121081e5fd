#pragma once
// What the identify verb (flexplan identify) asks a robot kind and gets back: its dynamic
// parameters estimated by weighted least squares from measured data along a trajectory.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/spec/problem_spec.hpp"
#include "planning/output/data_table.hpp"

namespace flexplan {

/// flexplan identify: parameters from measured data along a trajectory.
struct IdentifyQuery {
  DataTable data;
  std::vector<double> weights;  ///< per-actuator weights (kind-defined count); empty = all 1
};

/// What flexplan identify reports: per parameter its name, estimate, standard deviation and the
/// problem file's nominal value; the weighted regressor's condition number and rank.
struct IdentificationReport {
  std::vector<std::string> names;
  Eigen::VectorXd estimate, std_dev, nominal;
  double condition_number = 0.0;  ///< +inf when a parameter is not excited
  double residual_rms = 0.0;      ///< RMS of the force residual, in the data's force unit
  long rows = 0;                  ///< stacked regressor rows
  int rank = 0;
};

/// The identify verb (throws std::invalid_argument for missing columns or bad weights).
struct IdentificationCapability {
  static constexpr const char* verb = "identify";
  std::function<IdentificationReport(const ProblemSpec&, const IdentifyQuery&)> identify;
};

}  // namespace flexplan
