#pragma once
// Geometry (joint-position) errors of the Gough–Stewart hexapod of gough_stewart.hpp: how errors
// of the base points A_j and platform points ^E b_j and of the leg lengths move the platform, to
// first order. SI units: m, rad. Fixed-size Eigen types: nothing here allocates, except
// withJointErrors (it builds a parameter set).
//
// Leg vector r_j = r_E + R_E ^E b_j − A_j (base frame), l_j = |r_j|, u_j = r_j / l_j. Its
// derivatives w.r.t. the joint positions are ∂r_j/∂A_j = −I and ∂r_j/∂(^E b_j) = R_E (b_j in
// platform coordinates), so
//   ∂l_j/∂A_j = −u_jᵀ,   ∂l_j/∂(^E b_j) = u_jᵀ R_E.
// With the joint-position errors stacked as δp = (δA_1, δb_1, …, δA_6, δb_6) (36, m; δA_j in the
// base frame, δb_j in the platform frame) and a pose error δX = (δr_E, δΩ) (6, base frame,
// R_real = (I + [δΩ]×) R_E), the leg lengths change to first order by
//   δl = J⁻¹ δX + J₂ δp,
// J⁻¹ (6 x 6) the inverse Jacobian of gough_stewart.hpp (row j [u_jᵀ, (R_E b_j × u_j)ᵀ]) and J₂
// (6 x 36) holding row j's [−u_jᵀ, u_jᵀ R_E] in columns 6j..6j+5. A hexapod whose legs are set to
// l + δl and whose joints sit at A_j + δA_j, b_j + δb_j therefore reaches the pose error
//   δX = J (δl − J₂ δp),   J = (J⁻¹)⁻¹,
// an actuator term J δl and a passive-joint term −J J₂ δp.
#include <Eigen/Core>

#include "dynamics/gough_stewart/gough_stewart.hpp"

namespace flexplan {

inline constexpr int kGoughStewartJointCoordinates = 36;
/// Joint-position errors (δA_1, δb_1, …, δA_6, δb_6), 36, m.
using Vector36d = Eigen::Matrix<double, kGoughStewartJointCoordinates, 1>;
/// J₂ = ∂l/∂p (6 x 36) on the stacking of Vector36d.
using GoughStewartJointJacobian = Eigen::Matrix<double, kGoughStewartLegs, kGoughStewartJointCoordinates>;

/// J₂ (6 x 36) at the pose of the last evaluateKinematics.
void jointPositionJacobian(const GoughStewartData& data, GoughStewartJointJacobian& jacobian);

/// The forward Jacobian J = (J⁻¹)⁻¹ (6 x 6, δX = J δl) at the pose of the last
/// evaluateKinematics. Returns false (and leaves jacobian untouched) when J⁻¹ is singular.
bool forwardJacobian(const GoughStewartData& data, Matrix6d& jacobian);

/// δX = J (δl − J₂ δp) (6: m, rad, base frame) at the pose of the last evaluateKinematics, for
/// leg-length errors δl (6, m) and joint-position errors δp (36, m). Returns false (and leaves
/// pose_error untouched) when J⁻¹ is singular.
bool geometryPoseError(const GoughStewartData& data, const Vector6d& leg_errors,
                       const Vector36d& joint_errors, Vector6d& pose_error);

/// The parameters with every joint moved by δp (36, the stacking of Vector36d): the exact
/// perturbed hexapod.
GoughStewartParams withJointErrors(const GoughStewartParams& nominal,
                                   const Vector36d& joint_errors);

/// Pose coordinates s = (x, y, z, α, β, γ) of forwardKinematics (R = Rz(α) Ry(β) Rx(γ)) of a
/// position (3, m) and rotation (3 x 3); β in [−π/2, π/2]. The inverse of goughStewartRotation away
/// from β = ±π/2.
Vector6d goughStewartPoseCoordinates(const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation);

}  // namespace flexplan
