#pragma once
// Kinematics and first-order error model of a 6-UPS (Gough–Stewart) hexapod, written against its
// leg geometry only, so that it serves any hexapod model that can state that geometry.
// SI units: m, rad. Fixed-size Eigen types throughout: nothing here allocates.
//
// Geometry. Base frame {B}; platform frame {P} at pose (P, R) in {B}: position P (3) and rotation
// R (3 x 3, R = Rz(α) Ry(β) Rx(γ) when built from Z-Y-X Euler angles). Leg i = 1..6 joins the
// base joint a_i (U joint, {B} coordinates) to the platform joint b_i (S joint, {P} coordinates):
//   l_i u_i = P + R b_i − a_i,   l_i = |P + R b_i − a_i|,   |u_i| = 1.
//
// Error model. With s_i = R b_i, a pose error δX = (δP, δΩ) (base frame, R_real = (I + [δΩ]×) R)
// and joint-position errors δp_i = (δa_i, δb_i) (δa_i in {B}, δb_i in {P}) change the leg lengths
// to first order by
//   δl_i = u_iᵀ δP + (s_i × u_i)ᵀ δΩ − u_iᵀ δa_i + u_iᵀ R δb_i,   i.e.  δl = J₁ δX + J₂ δp,
//   J₁ (6 x 6): row i = [u_iᵀ, (s_i × u_i)ᵀ];
//   J₂ (6 x 36): row i holds [−u_iᵀ, u_iᵀ R] in columns 6i..6i+5, δp = (δa_1, δb_1, …, δa_6, δb_6).
// A hexapod whose legs are set to l + δl and whose joints sit at a_i + δa_i, b_i + δb_i reaches
//   δX_H = J₁⁻¹ δl − J₁⁻¹ J₂ δp          (actuator term, passive-joint term).
#include <Eigen/Core>
#include <Eigen/LU>
#include <array>

namespace flexplan {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
/// ∂l/∂p (6 x 36), p = (a_1, b_1, …, a_6, b_6).
using HexapodGeometryJacobian = Eigen::Matrix<double, 6, 36>;
/// Joint-position errors stacked as (δa_1, δb_1, …, δa_6, δb_6) (36, m).
using Vector36d = Eigen::Matrix<double, 36, 1>;

/// A rigid pose: position (3, m) and rotation (3 x 3, body axes in the parent's coordinates).
struct RigidPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

struct HexapodLegGeometry {
  std::array<Eigen::Vector3d, 6> base_points;      ///< a_i, m, base frame
  std::array<Eigen::Vector3d, 6> platform_points;  ///< b_i, m, platform frame
  /// Throws std::invalid_argument naming the point ("base_points[2]: must be finite") when a
  /// coordinate is not finite or two joints of the same plate coincide.
  void validate() const;

  /// Joints on two circles, a_i = r_base (cos φ_i, sin φ_i, 0), b_i = r_platform (cos ψ_i, sin ψ_i,
  /// 0), angles in rad.
  static HexapodLegGeometry circular(double r_base, const std::array<double, 6>& base_angles,
                                     double r_platform,
                                     const std::array<double, 6>& platform_angles);
};

/// The geometry with its joints moved by δp (36, the stacking of Vector36d).
HexapodLegGeometry perturbedGeometry(const HexapodLegGeometry& nominal,
                                     const Vector36d& joint_errors);

/// Leg lengths l (6, m) at a platform pose.
Vector6d hexapodLegLengths(const HexapodLegGeometry& geometry, const RigidPose& pose);

/// J₁ (6 x 6) of the header: δl = J₁ (δP, δΩ) for fixed joints.
Matrix6d hexapodInverseJacobian(const HexapodLegGeometry& geometry, const RigidPose& pose);

/// J₂ (6 x 36) of the header: δl = J₂ δp for a fixed pose.
HexapodGeometryJacobian hexapodGeometryJacobian(const HexapodLegGeometry& geometry,
                                                const RigidPose& pose);

struct HexapodForwardResult {
  RigidPose pose;
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  ///< max |l_i(pose) − l_i| at the end, m
};

/// Forward kinematics: the pose whose leg lengths are `lengths` (6, m), by Newton's method on
/// l(X) from `guess` (updates δX = J₁⁻¹ (l − l(X)), R ← exp([δΩ]×) R). Converged when the residual
/// is below `tolerance` (m); stops after max_iterations or at a singular J₁ (not converged).
HexapodForwardResult hexapodForwardKinematics(const HexapodLegGeometry& geometry,
                                              const Vector6d& lengths, const RigidPose& guess,
                                              double tolerance = 1e-13, int max_iterations = 50);

/// δX_H = J₁⁻¹ δl − J₁⁻¹ J₂ δp (6: m, rad, base frame) at a nominal pose, for leg-length errors
/// δl (6, m) and joint-position errors δp (36, m). Throws std::runtime_error if J₁ is singular.
Vector6d hexapodPoseError(const HexapodLegGeometry& geometry, const RigidPose& pose,
                          const Vector6d& leg_errors, const Vector36d& joint_errors);

}  // namespace flexplan
