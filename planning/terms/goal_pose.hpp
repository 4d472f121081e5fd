#pragma once
// Reaching a goal pose at the end of the motion.
//
// GoalPoseTerm (SE(3)): the reached pose (p, R) and its Jacobian (6 x n): rows 0-2 ∂p/∂x, rows
// 3-5 the angular part ω, defined by δR = [ω]x R (ω in the world frame). Rows:
//   position    Components: goal_x, goal_y, goal_z = p - p_goal          in [-tol_p, tol_p]
//               Distance:   goal_distance = |p - p_goal|                 in (-inf, tol_p]
//   orientation RotationVector: goal_rx, goal_ry, goal_rz = φ            in [-tol_R, tol_R]
//               Angle:          goal_angle = |φ|                          in (-inf, tol_R]
//   with φ = log(R_goalᵀ R) (rotation vector in the goal frame, |φ| <= π). Either part may be None.
// Jacobians: ∂e_p/∂x = ∂p/∂x; ∂φ/∂x = J_l⁻¹(φ) R_goalᵀ ω (rotationLogJacobian), because
// δ(R_goalᵀ R) = [R_goalᵀ ω]x R_goalᵀ R is a left perturbation; ∂|e|/∂x = eᵀ ∂e/∂x / |e|.
//
// PlanarGoalTerm (x, y, heading θ): the reached pose (3) and its Jacobian (3 x n). Rows:
//   position    Components: goal_x, goal_y                              in [-tol_p, tol_p]
//               Distance:   goal_distance = |(x, y) - (x, y)_goal|      in (-inf, tol_p]
//   heading     goal_heading = wrap(θ - θ_goal) = atan2(sin a, cos a)    in [-tol_θ, tol_θ]
//
// Non-smooth spots: the distance and the angle at 0 (zero gradient there); φ jumps to -φ where the
// error rotation crosses a half turn (|φ| = π), and the heading wraps at ±π (the Jacobian is the
// one-sided derivative, 1 for the heading).
#include <string>

#include <Eigen/Core>

#include "planning/terms/term.hpp"

namespace flexplan {

/// A pose in space: position (m) and rotation matrix (orthonormal, det +1).
struct Pose3 {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

/// Rotation vector φ (|φ| in [0, π]) with exp([φ]x) = R, via the unit quaternion (robust near 0
/// and π). R must be a rotation to round-off.
Eigen::Vector3d rotationLog(const Eigen::Matrix3d& R);
/// exp([φ]x) (Rodrigues; series below |φ| = 1e-8).
Eigen::Matrix3d rotationExp(const Eigen::Vector3d& phi);
/// J_l⁻¹(φ), the derivative of the log map under a left perturbation:
///   log(exp([δ]x) exp([φ]x)) = φ + J_l⁻¹(φ) δ + O(|δ|²),
///   J_l⁻¹(φ) = I - [φ]x / 2 + c(θ) [φ]x²,  c(θ) = 1/θ² - cos(θ/2) / (2 θ sin(θ/2)),  θ = |φ|,
/// with c by its series 1/12 + θ²/720 + θ⁴/30240 below θ = 1e-3 (the closed form cancels there).
/// Finite for |φ| <= π.
Eigen::Matrix3d rotationLogJacobian(const Eigen::Vector3d& phi);

class GoalPoseTerm {
 public:
  enum class PositionError { None, Components, Distance };
  enum class OrientationError { None, RotationVector, Angle };
  struct Options {
    PositionError position = PositionError::Components;
    OrientationError orientation = OrientationError::RotationVector;
    double position_tolerance = 0.0;     ///< m, >= 0
    double orientation_tolerance = 0.0;  ///< rad, >= 0
  };

  /// Throws std::invalid_argument for a negative or NaN tolerance or a goal rotation that is not
  /// orthonormal (to 1e-9).
  GoalPoseTerm(const Pose3& goal, const Options& options);
  const TermRows& rows() const { return rows_; }
  int size() const { return rows_.size(); }
  const Pose3& goal() const { return goal_; }

  /// Values only.
  void evaluate(const Pose3& reached, TermOutput out) const;
  /// pose_jacobian: 6 x n (n = out.columns()), [∂p/∂x; ω]; ignored without a Jacobian.
  void evaluate(const Pose3& reached, const Eigen::Ref<const Eigen::MatrixXd>& pose_jacobian,
                TermOutput out) const;

 private:
  Pose3 goal_;
  Options options_;
  TermRows rows_;
};

class PlanarGoalTerm {
 public:
  enum class PositionError { Components, Distance };
  struct Options {
    PositionError position = PositionError::Distance;
    double position_tolerance = 0.0;  ///< m, >= 0
    double heading_tolerance = 0.0;   ///< rad, >= 0
  };

  /// goal: (x, y, θ). Throws std::invalid_argument for a negative or NaN tolerance.
  PlanarGoalTerm(const Eigen::Vector3d& goal, const Options& options);
  const TermRows& rows() const { return rows_; }
  int size() const { return rows_.size(); }

  /// Values only. reached: (x, y, θ).
  void evaluate(const Eigen::Vector3d& reached, TermOutput out) const;
  /// pose_jacobian: 3 x n (n = out.columns()), ∂(x, y, θ)/∂x; ignored without a Jacobian.
  void evaluate(const Eigen::Vector3d& reached,
                const Eigen::Ref<const Eigen::MatrixXd>& pose_jacobian, TermOutput out) const;

 private:
  Eigen::Vector3d goal_;
  Options options_;
  TermRows rows_;
};

}  // namespace flexplan
