#pragma once
// Robot kind hybrid_serial_parallel: a serial chain (the carriage, a serial_chain robot section)
// carrying a 6-UPS hexapod (the gough_stewart model), composed with its error model in
// dynamics/hybrid_serial_parallel/.
// Joints q = (carriage joints q_1..q_n, leg lengths l_1..l_6). Its robot section (m, rad):
//   {type: hybrid_serial_parallel,
//    carriage: {type: serial_chain, ...},            the serial_chain section; its tool frame is
//                                                    the hexapod's base frame
//    hexapod: {base: {radius, angles: [6]} | {points: [[x, y, z] × 6]},        a_i, carriage frame
//              platform: {radius, angles: [6]} | {points: [...]},              b_i, platform frame
//              home: [x, y, z, α, β, γ], cardan_limit, spherical_limit, max_condition},
//    tool: {position: [x, y, z]},                    tool point in the platform frame
//    errors: {carriage: {theta: [n], d: [n], a: [n], alpha: [n]},
//             hexapod: {legs: [6], base_points: [[3] × 6], platform_points: [[3] × 6]}},
//    error_magnitudes: the same keys, standard deviations; each entry one number for all,
//    accuracy: {samples, seed, robots, platform_position: [[lo, hi] × 3],
//               platform_angles: [[lo, hi] × 3]},
//    redundancy: {orientation_lever, motion_weight, knots},
//    seam: {start, direction, wall_normal, straight_length, arc_radius, arc_angle, work_angle,
//           speed, samples}}
// Carriage ranges and leg strokes are limits.q (n + 6 intervals).
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "dynamics/hybrid_serial_parallel/hybrid_serial_parallel.hpp"
#include "planning/kinds/robot_kind.hpp"

namespace flexplan {

/// Joint-angle and conditioning limits of the hexapod (the planning constraints).
struct HybridGoughStewartLimits {
  double cardan_limit = kInfinity;     ///< rad, angle of a leg to the base normal (U joint)
  double spherical_limit = kInfinity;  ///< rad, angle of a leg to the platform normal (S joint)
  double max_condition = kInfinity;    ///< bound on cond(J₁) (>= 1)
};

/// The random workspace poses of the accuracy study: carriage joints uniform in limits.q, the
/// platform pose (carriage frame, Z-Y-X angles) uniform in these boxes.
struct HybridAccuracySettings {
  int samples = 200;  ///< workspace poses (>= 1)
  unsigned long seed = 1;
  int robots = 200;  ///< Monte Carlo real robots per pose (>= 1)
  std::array<std::pair<double, double>, 3> platform_position{
      {{-0.05, 0.05}, {-0.05, 0.05}, {0.45, 0.55}}};  ///< m
  std::array<std::pair<double, double>, 3> platform_angles{
      {{-0.15, 0.15}, {-0.15, 0.15}, {-0.15, 0.15}}};  ///< rad
};

/// Weights of the redundancy-resolution objective (hybrid_redundancy_problem.hpp).
struct HybridRedundancySettings {
  double orientation_lever = 0.5;  ///< m: ρ, orientation variance counted as ρ² tr Σ_Ω
  double motion_weight = 0.0;  ///< weight of the carriage motion Σ‖q_{j+1} − q_j‖² (knots)
  int knots = 5;               ///< carriage spline knots along the seam (>= 2)
};

/// A weld seam on a plane wall (base frame): a straight run from `start` along `direction`, then
/// a circular arc of `arc_radius` turning by `arc_angle` (rad, positive towards n × t) in the
/// wall plane; sampled at `samples` points equally spaced in arc length, travelled at `speed`.
/// Tool frame along the seam: y_T = the tangent t (travel direction), z_T = the torch axis, −n
/// (n = wall_normal, pointing out of the wall) turned by `work_angle` about t, x_T = y_T × z_T.
struct HybridSeam {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();         ///< m
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();    ///< initial tangent (normalized)
  Eigen::Vector3d wall_normal = Eigen::Vector3d::UnitY();  ///< ⟂ direction (normalized)
  double straight_length = 0.4;                            ///< m (>= 0)
  double arc_radius = 0.3;                                 ///< m (> 0)
  double arc_angle = 0.0;                                  ///< rad
  double work_angle = 0.0;                                 ///< rad
  double speed = 0.01;                                     ///< m/s (> 0)
  int samples = 21;                                        ///< >= 2
  double length() const;
  /// Tool pose at arc length s ∈ [0, length()].
  RigidPose toolPose(double s) const;
};

struct HybridRobotSpec final : RobotSpec {
  HybridParams params;
  HybridErrors errors;      ///< robot.errors (zero when absent)
  HybridErrors magnitudes;  ///< robot.error_magnitudes (standard deviations)
  HybridGoughStewartLimits hexapod_limits;
  HybridAccuracySettings accuracy;
  HybridRedundancySettings redundancy;
  bool has_seam = false;
  HybridSeam seam;
  int carriageJoints() const { return params.carriage.jointCount(); }
  int joints() const override { return carriageJoints() + 6; }
};

/// The kind's descriptor (registered in registered_kinds.cpp).
RobotKind hybridSerialParallelKind();

/// The robot spec of a hybrid_serial_parallel problem (std::invalid_argument otherwise).
const HybridRobotSpec& hybridRobotSpec(const ProblemSpec& spec);

/// trajectory.csv columns: t (the tool pose's index), q1..q(n+6), tool_x, tool_y, tool_z,
/// sigma_x, sigma_y, sigma_z, sigma_rx, sigma_ry, sigma_rz (propagated tool-error standard
/// deviations, m and rad), carriage_share, condition, sigma_p (√tr Σ_P, m), follows_sigma_p and
/// parked_sigma_p (the same for the naive "carriage follows" and "carriage parked" resolutions at
/// the same seam points; NaN where the hexapod cannot follow).
std::vector<std::string> hybridRecordColumns(int carriage_joints);

/// Rigid pose of Z-Y-X pose coordinates (x, y, z, α, β, γ) and back.
RigidPose rigidPose(const Pose6& pose);
Pose6 poseCoordinates(const RigidPose& pose);

}  // namespace flexplan
