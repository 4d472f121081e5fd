#pragma once
// Accuracy-aware redundancy resolution of a hybrid serial–parallel robot along a weld seam
// (robot.seam): the tool must follow the seam's poses T_k (k = 1..K samples); the carriage's n
// joints are a cubic (Catmull–Rom) spline through M knots equally spaced in arc length, and the
// hexapod legs follow by inverse kinematics at every sample.
//
// Decision variables (n M): knot<j>.q<i>, the carriage joints at knot j (bounds: limits.q).
// Objective ("pose_error"), mm² and m² / rad² (m) weighted:
//   f = (1/K) Σ_k 10⁶ (tr Σ_P,k + ρ² tr Σ_Ω,k) + w Σ_j ‖q_{j+1} − q_j‖²
// with Σ_k the propagated tool-pose covariance (dynamics/hybrid_serial_parallel/) for the standard
// deviations robot.error_magnitudes, ρ = robot.redundancy.orientation_lever, w = motion_weight.
// Constraints at every sample k (19 K rows, names "<row><k>"):
//   leg<i>        l_i                         in limits.q of leg i (the stroke)
//   cardan<i>     angle(u_i, base normal)     <= robot.hexapod.cardan_limit
//   spherical<i>  angle(u_i, platform normal) <= robot.hexapod.spherical_limit
//   condition     cond(J₁)                     <= robot.hexapod.max_condition
// The carriage ranges are the variables' bounds (between knots the spline may overshoot them
// slightly; the record reports the sampled joints). Gradients: finite differences (solvers).
// Start: the "carriage follows" resolution — the carriage joints that place the hexapod at its
// home pose under each knot's tool pose, by damped least squares — which, with the "carriage
// parked" one (every knot at start.q), is also reported in the record for comparison: for the
// result and each naive resolution <r>_ the metrics mean_pose_variance (mm², f without the motion
// term), rms_tool_position_std and max_tool_position_std (m, √tr Σ_P over the samples), and
// error_reduction_vs_<r> = 1 − rms_tool_position_std / <r>_rms_tool_position_std (and
// pose_variance_reduction_vs_<r> for the mean pose variance); trajectory.csv holds √tr Σ_P of all
// three along the seam (hybridRecordColumns); largest_tool_position_axis (0 x, 1 y, 2 z) is the
// base axis of the largest mean tool position variance of the result.
#include <memory>
#include <string>
#include <vector>

#include "planning/robots/hybrid_serial_parallel/hybrid_serial_parallel_kind.hpp"
#include "planning/kinds/planning_problem.hpp"

namespace flexplan {

/// One sample of the seam under a carriage resolution.
struct HybridSeamSample {
  double s = 0.0;     ///< arc length, m
  Eigen::VectorXd q;  ///< n + 6 joints
  RigidPose tool, platform;
  HybridCovariance covariance;
  double pose_variance = 0.0;                ///< 10⁶ (tr Σ_P + ρ² tr Σ_Ω), mm²
  double carriage_share = 0.0;               ///< tr Σ_P of the carriage's part / tr Σ_P
  double condition = 0.0;                    ///< cond(J₁)
  Eigen::Matrix<double, 19, 1> constraints;  ///< leg1..6, cardan1..6, spherical1..6, condition
};

class HybridRedundancyProblem final : public PlanningProblem {
 public:
  /// Throws std::invalid_argument naming the key when the spec cannot be posed.
  explicit HybridRedundancyProblem(const ProblemSpec& spec);

  const std::vector<DecisionVariable>& variables() const override { return variables_; }
  int numConstraints() const override { return 19 * samples(); }
  Eigen::VectorXd constraintLower() const override { return lower_; }
  Eigen::VectorXd constraintUpper() const override { return upper_; }
  std::vector<std::string> constraintNames() const override { return names_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;
  RunRecord record(const Eigen::VectorXd& x) const override;

  int samples() const { return robot_.seam.samples; }
  int knots() const { return robot_.redundancy.knots; }
  /// Carriage joints (n) at arc length s for knot values x (n M).
  Eigen::VectorXd carriageAt(const Eigen::VectorXd& x, double s) const;
  /// Every seam sample for knot values x; throws std::runtime_error at a singular hexapod.
  std::vector<HybridSeamSample> seamSamples(const Eigen::VectorXd& x) const;
  /// The objective of the samples and knots.
  double objective(const std::vector<HybridSeamSample>& samples, const Eigen::VectorXd& x) const;
  /// The two naive resolutions (knot vectors, n M each).
  const Eigen::VectorXd& carriageFollows() const { return follows_; }
  Eigen::VectorXd carriageParked() const;
  /// Largest violation of the constraint bounds by these samples (0 when feasible).
  double violation(const std::vector<HybridSeamSample>& samples) const;

 private:
  /// One sample; data and maps are workspaces reused across the samples (maps.G sized once).
  HybridSeamSample sampleAt(const HybridModel& model, HybridData& data, HybridErrorMaps& maps,
                            const Eigen::VectorXd& q_C, double s) const;

  HybridRobotSpec robot_;
  std::shared_ptr<const HybridModel> model_;
  std::vector<DecisionVariable> variables_;
  Eigen::VectorXd lower_, upper_;
  std::vector<std::string> names_;
  Eigen::VectorXd follows_;
};

}  // namespace flexplan
