#pragma once
// The accuracy study of a hybrid serial–parallel robot over random workspace poses: for each pose
// (carriage joints uniform in limits.q, platform pose uniform in robot.accuracy's boxes) the
// first-order errors of the file's robot.errors, the propagated standard deviations of
// robot.error_magnitudes (carriage end frame, hexapod at the tool, whole robot; m and rad, base
// frame), and a Monte Carlo check on the exact perturbed kinematics: `robots` real robots with
// Gaussian errors of standard deviation scale × magnitude, for scale ∈ {1, 10, 100, 1000}, their
// exact tool errors against the first-order map of the same draws.
//
// Summary: the RMS over poses of each axis's standard deviation (carriage, hexapod, tool), the
// carriage's share of the tool's position variance, Σ tr Σ_P(carriage at tool) / Σ tr Σ_P(tool)
// (and the same for orientation), its magnitude share for the file's errors, the axis with the
// largest tool position error, and per scale the Monte Carlo mean of ‖exact − first order‖ / ‖first
// order‖ and the ratio of the exact errors' RMS to the predicted one (1 while first order holds).
// The largest axis comes with its margin, (largest − smallest) / largest of the three RMS tool
// position deviations, and with the hexapod's deviations in its own base frame (the carriage end
// frame), which the carriage's rotation mixes into the base axes: the reasons an axis does or does
// not dominate.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "planning/spec/problem_spec.hpp"
#include "planning/robots/hybrid_serial_parallel/hybrid_serial_parallel_kind.hpp"

namespace flexplan {

struct HybridAccuracySample {
  Eigen::VectorXd q;             ///< n + 6
  HybridPoseErrors first_order;  ///< for robot.errors
  HybridPoseErrors exact;        ///< the same errors through the exact perturbed kinematics
  Vector6d carriage_std, hexapod_std, carriage_at_tool_std, tool_std;  ///< √diag Σ
  /// √diag of the hexapod's covariance at the tool in the carriage end frame (its own base frame)
  Vector6d hexapod_own_frame_std;
};

struct HybridMonteCarloRow {
  double scale = 1.0;
  double relative_deviation = 0.0;  ///< mean ‖exact − first‖ / ‖first‖ (tool pose, position part)
  double rms_ratio = 0.0;           ///< RMS ‖exact δP_T‖ / RMS predicted
  int failures = 0;                 ///< draws whose real hexapod could not be assembled
};

struct HybridAccuracyResult {
  std::vector<HybridAccuracySample> samples;
  Vector6d rms_carriage_std = Vector6d::Zero(), rms_hexapod_std = Vector6d::Zero(),
           rms_carriage_at_tool_std = Vector6d::Zero(), rms_tool_std = Vector6d::Zero(),
           rms_hexapod_own_frame_std = Vector6d::Zero();
  double carriage_share_position = 0.0, carriage_share_orientation = 0.0;
  /// For the file's robot.errors (one real robot): the mean over poses of
  /// |carriage part| / (|carriage part| + |hexapod part|) of the tool position error.
  double carriage_share_fixed = 0.0;
  int largest_axis_fixed = 0;  ///< axis of the largest mean |tool position error| for robot.errors
  int largest_axis = 2;        ///< 0 x, 1 y, 2 z
  /// (largest − smallest) / largest of the RMS tool position deviations (0: isotropic)
  double largest_axis_margin = 0.0;
  std::vector<HybridMonteCarloRow> monte_carlo;
};

/// The study at `samples` random poses (seeded), `robots` Monte Carlo robots per pose and scale.
HybridAccuracyResult hybridAccuracyStudy(const ProblemSpec& spec, int samples, unsigned long seed,
                                         int robots);

/// One configuration q (n + 6): its sample (no Monte Carlo).
HybridAccuracySample hybridAccuracyAt(const ProblemSpec& spec, const Eigen::VectorXd& q);

/// Writes dir/samples.csv, dir/summary.json and the plots (carriage_position.png,
/// carriage_orientation.png, hexapod_*.png, tool_*.png: each axis's first-order error per pose;
/// comparison_position.png, comparison_orientation.png: the three standard deviations' norms per
/// pose). Returns the plot warnings (gnuplot missing, ...).
std::vector<std::string> writeHybridAccuracy(const std::filesystem::path& dir,
                                             const HybridAccuracyResult& result);

/// The summary as text lines (for the command's output).
std::vector<std::string> hybridAccuracySummary(const HybridAccuracyResult& result);

}  // namespace flexplan
