#pragma once
// Task-space trajectory of a rigid body (a parallel robot's platform, an end effector, a tool):
// the pose moves from rest through via poses to a goal pose at rest, with the same quartic /
// quintic timing as the joint-space QuarticQuinticTrajectory.
//
// Parameterization. The 6 pose coordinates s = (x, y, z, α, β, γ) (metres, radians; pose.hpp
// for the ZYX convention R = Rz(α) Ry(β) Rx(γ)) are interpolated component-wise by exactly the
// joint-space scheme: a QuarticQuinticTrajectory with n = 6 "joints", where
//   q0     = start pose coordinates (at rest),
//   via_q  = via pose coordinates, 6 x m_p,
//   via_qd = via pose-coordinate rates ṡ = (ẋ, ẏ, ż, α̇, β̇, γ̇), 6 x m_p
//            (for a wanted angular velocity ω use zyxRateFromAngularVelocity()),
//   q_goal = goal pose coordinates (at rest), durations = T_0..T_mp.
// So s, ṡ, s̈ are continuous, exact at the via poses, and at rest at both ends; the parameter
// vector p and its layout are the joint-space ones with n = 6 (coordinate index c = the "joint";
// the Coordinate enum names them): P = parameterCount() = 13 m_p + 7.
// The angles are interpolated as given (no wrapping), so a motion through ±π needs unwrapped
// angles. The path may cross gimbal lock: E below is smooth, only its inverse is singular.
//
// Physical view, with ψ = s(3..5) and E, Ė from pose.hpp:
//   position = s(0..2),  R = Rz(α) Ry(β) Rx(γ),  v = ṡ(0..2),  a = s̈(0..2),
//   ω = E(ψ) ψ̇,  ω̇ = E(ψ) ψ̈ + Ė(ψ, ψ̇) ψ̇   (base frame).
// Derivatives w.r.t. p (chain rule through E; Dψ = ∂ψ/∂p etc. are the coordinate derivatives of
// the inner trajectory, N, K as in ZyxAngularMotion):
//   ∂position/∂p = ∂s(0..2)/∂p,  ∂v/∂p = ∂ṡ(0..2)/∂p,  ∂a/∂p = ∂s̈(0..2)/∂p,
//   rotation:  ∂R/∂p_k = [θ_k]× R  with  θ = E Dψ  (θ_k: base-frame rotation vector per unit p_k),
//   ∂ω/∂p  = E Dψ̇ + N(ψ̇) Dψ,
//   ∂ω̇/∂p = E Dψ̈ + (Ė + N(ψ̇)) Dψ̇ + (N(ψ̈) + K) Dψ.
// Time clamping, the via-point segment convention and the duration terms are the inner
// trajectory's (see QuarticQuinticTrajectory::evaluateWithDerivatives).
//
// Planar variant (x, y, yaw α): give z, β, γ the same value at the start, every via pose and the
// goal, with zero via rates. Those coordinates then stay exactly constant (their polynomials have
// zero coefficients beyond a0) and ω = α̇ e_z, ω̇ = α̈ e_z, since E's first column is e_z. Their
// entries remain in p; an optimizer fixes them with equal bounds or drops those columns.
#include <vector>

#include <Eigen/Core>

#include "planning/trajectory/pose.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan {

/// The motion at one instant: the coordinate view (s, ṡ, s̈) and the physical view.
struct TaskSpaceState {
  PoseCoordinates s = PoseCoordinates::Zero();             ///< 6, (x, y, z, α, β, γ), m and rad
  PoseCoordinates sd = PoseCoordinates::Zero();            ///< 6, ṡ, m/s and rad/s
  PoseCoordinates sdd = PoseCoordinates::Zero();           ///< 6, s̈, m/s² and rad/s²
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< 3, m
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< 3x3, R(α, β, γ)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< 3, v, m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();      ///< 3, ω (base frame), rad/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();          ///< 3, a, m/s²
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();  ///< 3, ω̇ (base frame), rad/s²
};

/// Derivatives of a TaskSpaceState w.r.t. p, P = parameterCount() columns each.
struct TaskSpaceStateDerivatives {
  using Coordinates = Eigen::Matrix<double, 6, Eigen::Dynamic>;
  using Vectors = Eigen::Matrix<double, 3, Eigen::Dynamic>;

  /// Every matrix zero with P columns: the shape evaluateWithDerivatives() expects.
  explicit TaskSpaceStateDerivatives(int parameter_count = 0);

  Coordinates ds_dp, dsd_dp, dsdd_dp;  ///< 6 x P, ∂s/∂p, ∂ṡ/∂p, ∂s̈/∂p
  Vectors dposition_dp;                ///< 3 x P
  Vectors drotation_dp;  ///< 3 x P, column k = θ_k with ∂R/∂p_k = [θ_k]× R (base frame)
  Vectors dvelocity_dp, dangular_velocity_dp;          ///< 3 x P, ∂v/∂p, ∂ω/∂p
  Vectors dacceleration_dp, dangular_acceleration_dp;  ///< 3 x P, ∂a/∂p, ∂ω̇/∂p
};

class TaskSpaceTrajectory {
 public:
  /// Index of each pose coordinate in s, in the rows of via_q / via_qd and in the layout.
  enum Coordinate : int { kX = 0, kY, kZ, kAlpha, kBeta, kGamma, kCoordinateCount };

  /// params in the joint-space form with n = 6 pose coordinates (see the file comment).
  /// Throws std::invalid_argument for n != 6 and for everything TrajectoryParameters rejects.
  explicit TaskSpaceTrajectory(const TrajectoryParameters& params);

  /// The coordinate view: s(t), ṡ, s̈ and their p-derivatives, extrema, coefficients.
  const QuarticQuinticTrajectory& coordinates() const { return coordinates_; }
  const TrajectoryParameterLayout& layout() const { return coordinates_.layout(); }
  int parameterCount() const { return coordinates_.parameterCount(); }
  int viaPoints() const { return coordinates_.viaPoints(); }
  int segments() const { return coordinates_.segments(); }
  double duration() const { return coordinates_.duration(); }
  /// t_k, the global start time of segment k (0 <= k <= segments()).
  double segmentStart(int segment) const { return coordinates_.segmentStart(segment); }

  /// The state at global time t (clamped to [0, duration()], at rest outside). No heap allocation.
  void evaluate(double t, TaskSpaceState& state) const;

  /// As evaluate(), plus every derivative w.r.t. p at fixed t (formulas in the file comment).
  /// derivatives must have P = parameterCount() columns (TaskSpaceStateDerivatives(P));
  /// otherwise std::invalid_argument naming the field. No heap allocation.
  void evaluateWithDerivatives(double t, TaskSpaceState& state,
                               TaskSpaceStateDerivatives& derivatives) const;

  /// Exact extrema of s, ṡ, s̈ per coordinate (6 entries, order of Coordinate), with gradients:
  /// the inner trajectory's jointExtrema(). Speeds |v|, |ω| are not polynomials and not covered.
  std::vector<JointExtrema> coordinateExtrema() const;
  /// As above into out; no heap allocation when out already has the right shape.
  void coordinateExtrema(std::vector<JointExtrema>& out) const;

 private:
  QuarticQuinticTrajectory coordinates_;
};

}  // namespace flexplan
