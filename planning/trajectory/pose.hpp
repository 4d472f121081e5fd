#pragma once
// Rigid-body poses in ZYX Euler angles, and the map from angle rates to angular velocity.
//
// Convention (used by every function here): a pose has coordinates s = (x, y, z, α, β, γ) in
// metres and radians, the position (x, y, z) in the base frame and the orientation
//   R = Rz(α) · Ry(β) · Rx(γ)
// (rotate about the base z by α, then about the new y by β, then about the newest x by γ).
//
// Angular velocity. With ψ = (α, β, γ), Ṙ Rᵀ = [ω]× where ω (base frame) is linear in ψ̇:
//   ω = E(ψ) ψ̇,   E(ψ) = [ e_z | Rz(α) e_y | Rz(α) Ry(β) e_x ]
//                       = [ 0  -sin α   cos α cos β ]
//                         [ 0   cos α   sin α cos β ]
//                         [ 1   0      -sin β       ],
//   ω̇ = E(ψ) ψ̈ + Ė(ψ, ψ̇) ψ̇,   Ė = ∂E/∂α · α̇ + ∂E/∂β · β̇   (E does not depend on γ).
// E is smooth everywhere, so ω and ω̇ are well defined for any angle path. det E = -cos β: only
// the inverse maps (angles from R, angle rates from ω) are singular, at gimbal lock cos β = 0.
#include <Eigen/Core>

namespace flexplan {

/// Pose coordinates s = (x, y, z, α, β, γ): metres, radians.
using PoseCoordinates = Eigen::Matrix<double, 6, 1>;

/// A rigid-body pose in the base frame.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< 3, metres
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< 3x3, body axes in base coordinates
};

/// |cos β| below which zyxFromRotation() treats the rotation as gimbal-locked: about √ε, where the
/// general formulas and the locked branch lose the same accuracy (≈ 1.5e-8 rad).
inline constexpr double kGimbalLockTolerance = 1.4901161193847656e-8;

/// R = Rz(α) Ry(β) Rx(γ) from abg = (α, β, γ) (3, radians).
Eigen::Matrix3d rotationFromZYX(const Eigen::Vector3d& abg);

/// (α, β, γ) with R = Rz(α) Ry(β) Rx(γ), for a rotation matrix R (orthonormality is assumed, not
/// checked). Ranges: α, γ ∈ [-π, π], β ∈ [-π/2, π/2].
/// Gimbal lock (|cos β| < kGimbalLockTolerance, β = ±π/2): only α - γ (β = +π/2) or α + γ
/// (β = -π/2) is determined by R; the convention is γ = 0 and α carries the whole rotation about
/// the base z. Angles are not unwrapped: before interpolating between poses, shift α and γ by
/// multiples of 2π towards the neighbouring pose if the short way round is wanted.
Eigen::Vector3d zyxFromRotation(const Eigen::Matrix3d& rotation);

/// The pose with coordinates s (6): position s(0..2), rotation rotationFromZYX(s(3..5)).
Pose poseFromCoordinates(const PoseCoordinates& s);
/// The coordinates (6) of a pose, angles from zyxFromRotation() (same ranges and gimbal case).
PoseCoordinates coordinatesFromPose(const Pose& pose);

/// E(ψ) (3x3) with ω = E(ψ) ψ̇, ψ = abg = (α, β, γ) (3).
Eigen::Matrix3d zyxRateMap(const Eigen::Vector3d& abg);
/// Ė (3x3), the time derivative of E along ψ(t) with rate abg_rate = ψ̇ (3).
Eigen::Matrix3d zyxRateMapDerivative(const Eigen::Vector3d& abg, const Eigen::Vector3d& abg_rate);
/// ψ̇ = E(ψ)⁻¹ ω (3) for an angular velocity ω (3, base frame): the angle rates to prescribe at a
/// via pose for a wanted ω. Throws std::invalid_argument at gimbal lock
/// (|cos β| < kGimbalLockTolerance): E is singular there, no angle rates give ω along Rz(α) e_x.
Eigen::Vector3d zyxRateFromAngularVelocity(const Eigen::Vector3d& abg,
                                           const Eigen::Vector3d& omega);

/// ω, ω̇ from the angles ψ, ψ̇, ψ̈ and their exact partial derivatives (the chain-rule factors of
/// a trajectory's parameter derivatives). With N(u) = [∂E/∂α u | ∂E/∂β u | 0] and
/// K = [d/dt(∂E/∂α) ψ̇ | d/dt(∂E/∂β) ψ̇ | 0]:
///   ∂ω/∂ψ̇ = ∂ω̇/∂ψ̈ = E,   ∂ω/∂ψ = N(ψ̇),   ∂ω̇/∂ψ̇ = Ė + N(ψ̇),   ∂ω̇/∂ψ = N(ψ̈) + K.
/// ∂ω/∂ψ̈ = 0. All entries are 3 or 3x3.
struct ZyxAngularMotion {
  Eigen::Vector3d omega;                ///< ω = E ψ̇, rad/s
  Eigen::Vector3d omega_dot;            ///< ω̇ = E ψ̈ + Ė ψ̇, rad/s²
  Eigen::Matrix3d rate_map;             ///< E
  Eigen::Matrix3d rate_map_derivative;  ///< Ė
  Eigen::Matrix3d domega_dangles;       ///< ∂ω/∂ψ
  Eigen::Matrix3d domega_dot_dangles;   ///< ∂ω̇/∂ψ
  Eigen::Matrix3d domega_dot_drates;    ///< ∂ω̇/∂ψ̇
};
ZyxAngularMotion zyxAngularMotion(const Eigen::Vector3d& abg, const Eigen::Vector3d& abg_rate,
                                  const Eigen::Vector3d& abg_acceleration);

}  // namespace flexplan
