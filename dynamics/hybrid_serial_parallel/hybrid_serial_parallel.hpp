#pragma once
// Hybrid serial–parallel robot: a serial chain (the carriage, dynamics/serial_chain/) whose end
// frame is the base frame of a 6-UPS Gough–Stewart hexapod (dynamics/gough_stewart/), with a tool
// point fixed in the hexapod's platform. Kinematics, tool Jacobian and the composed first-order
// error model, all built from those two models: the carriage's DH forward kinematics, tool
// Jacobian and inverse kinematics come from serial_chain; the hexapod's leg lengths, inverse
// Jacobian J₁ (= J⁻¹ of gough_stewart.hpp), forward Jacobian J₁⁻¹, joint-position Jacobian J₂
// and Newton forward kinematics from gough_stewart (gough_stewart_geometry_errors.hpp).
// SI units: m, rad; all 6-vectors are (position part, orientation part) in the global base frame
// unless a name says otherwise.
//
// Joints q = (q_C, l): the carriage's n joints, then the six leg lengths (n + 6 in all).
// Poses: carriage end frame (P_C, R_C) = the chain's tool frame at q_C (base frame); platform pose
// (P_H, R_H) in the carriage frame, from the legs by forward kinematics; tool point
//   P_T = P_C + R_C (P_H + R_H t),   R_T = R_C R_H    (t: tool point in the platform frame).
// Redundancy: given the tool pose and q_C, the platform pose and so the legs follow uniquely.
//
// Error composition (first order). Carriage end-frame error δX_C = G Δρ (carriage_error_model.hpp);
// platform error δX_H = J₁⁻¹ δl − J₁⁻¹ J₂ δp in the carriage frame
// (gough_stewart_geometry_errors.hpp). With the lever arm r = P_T − P_C, B = blockdiag(R_C, R_C)
// and K = [I, −[R_H t]×; 0, I] (moves a platform error to the tool point):
//   δX_T = J_C δX_C + J_L δl + J_P δp,
//   J_C = [I, −[r]×; 0, I],   J_L = B K J₁⁻¹,   J_P = −B K J₁⁻¹ J₂,
// i.e. δP_T = δP_C + δΩ_C × r + R_C δP_H,tool and δΩ_T = δΩ_C + R_C δΩ_H. The "hexapod error" in
// the base frame is B K δX_H; the tool error is not the sum of the carriage and hexapod errors:
// the carriage's orientation error acts through the lever arm r.
// Covariance for independent errors with standard deviations σ (Σ = diag σ²):
//   Σ_T = J_C G Σ_ρ Gᵀ J_Cᵀ + J_L Σ_l J_Lᵀ + J_P Σ_p J_Pᵀ.
// Tool Jacobian (twist (v_T, ω_T) per joint rate): [J_C J_carriage, B K J₁⁻¹] (6 x (n+6)).
#include <Eigen/Core>
#include <array>

#include "dynamics/gough_stewart/gough_stewart.hpp"
#include "dynamics/gough_stewart/gough_stewart_geometry_errors.hpp"
#include "dynamics/hybrid_serial_parallel/carriage_error_model.hpp"
#include "dynamics/serial_chain/serial_chain.hpp"

namespace flexplan {

/// A rigid pose: position (3, m) and rotation (3 x 3, body axes in the parent's coordinates).
struct RigidPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

struct HybridParams {
  SerialChainParams carriage;  ///< its tool frame is the hexapod base frame
  /// The hexapod: base points A_i in the carriage end frame, platform points b_i in the platform
  /// frame (m). Only its geometry is used (the kind is kinematic); masses may stay zero.
  GoughStewartParams hexapod;
  Eigen::Vector3d tool_point = Eigen::Vector3d::Zero();  ///< t, m, platform frame
  /// Platform pose used as the first guess of the forward kinematics (carriage frame).
  RigidPose hexapod_home;
  /// Throws std::invalid_argument naming the field ("hexapod.legs[1].base_point: ...").
  void validate() const;

  /// The IWR intersector welding robot, geometry reconstructed (the published table lost its
  /// signs and digits): standard DH carriage (α, a, d, θ) = (π/2, 0.9, d₁, 0), (π/2, 0, d₂, π/2),
  /// (π/2, 0.22, 0, θ₃), (π/2, 0.5, 0, θ₄) with d₁, d₂ prismatic; hexapod base joints on a 0.28 m
  /// circle at −15, 15, 105, 135, 225, 255°, platform joints on a 0.15 m circle at −45, 45, 75,
  /// 165, 195, 285°, home platform 0.5 m above the base, tool point at the platform origin. No
  /// masses (kinematics only).
  static HybridParams iwr();
};

/// Sets the hexapod's joints: A_i = base[i] (carriage frame), b_i = platform[i] (platform frame),
/// leg frame angles φ_i = the azimuth of A_i (m, rad).
void setGoughStewartJoints(GoughStewartParams& hexapod, const std::array<Eigen::Vector3d, 6>& base,
                      const std::array<Eigen::Vector3d, 6>& platform);

class HybridModel {
 public:
  explicit HybridModel(HybridParams params);
  const HybridParams& params() const { return params_; }
  const SerialChainModel& carriage() const { return carriage_; }
  const GoughStewartModel& hexapod() const { return hexapod_; }
  int carriageJoints() const { return carriage_.joints(); }
  int joints() const { return carriage_.joints() + 6; }
  int dhErrors() const { return dhErrorCount(carriage_.joints()); }

 private:
  HybridParams params_;
  SerialChainModel carriage_;
  GoughStewartModel hexapod_;
};

/// Workspace made once from a model; one per thread.
struct HybridData {
  explicit HybridData(const HybridModel& model);
  SerialChainData carriage;
  GoughStewartData hexapod;           ///< at the platform pose of the last call
  Eigen::MatrixXd carriage_jacobian;  ///< 6 x n
};

/// Leg lengths l (6, m) with the platform at `platform` (carriage frame); leaves data.hexapod at
/// that pose. Does not allocate.
Vector6d hybridLegLengths(const HybridModel& model, HybridData& data, const RigidPose& platform);

struct HybridPoses {
  RigidPose carriage;     ///< carriage end frame, base frame
  RigidPose platform;     ///< hexapod platform, carriage frame
  RigidPose tool;         ///< tool point and R_T, base frame
  bool converged = true;  ///< false when the hexapod forward kinematics did not converge
};

/// Tool, carriage and platform poses at q (n + 6); hexapod forward kinematics (gough_stewart's
/// Newton iteration, leg residual below 1e-13 m) from platform_guess.
HybridPoses hybridForwardKinematics(const HybridModel& model, HybridData& data,
                                    const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const RigidPose& platform_guess);
/// The same with the carriage at q_C (n) and the platform at a given pose (carriage frame).
HybridPoses hybridPoses(const HybridModel& model, HybridData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& carriage_q,
                        const RigidPose& platform);

/// Inverse kinematics of the redundant robot for chosen carriage joints q_C (n): the platform
/// pose (carriage frame) that puts the tool at `tool` (base frame).
RigidPose hybridPlatformPose(const HybridModel& model, HybridData& data,
                             const Eigen::Ref<const Eigen::VectorXd>& carriage_q,
                             const RigidPose& tool);

/// Tool Jacobian (6 x (n + 6)) of the header at q_C (n) and the platform pose.
void hybridToolJacobian(const HybridModel& model, HybridData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& carriage_q,
                        const RigidPose& platform, Eigen::Ref<Eigen::MatrixXd> jacobian);

/// Every error source of the hybrid robot (m, rad); or, as magnitudes, their standard deviations.
struct HybridErrors {
  Eigen::VectorXd dh;                    ///< Δρ, 4n, carriage_error_model.hpp ordering
  Vector6d legs = Vector6d::Zero();      ///< δl
  Vector36d joints = Vector36d::Zero();  ///< δp = (δa_1, δb_1, …, δa_6, δb_6)
  static HybridErrors zero(const HybridModel& model);
};

/// The maps of the composition at one configuration.
struct HybridErrorMaps {
  Eigen::MatrixXd G;         ///< 6 x 4n, δX_C = G Δρ
  Matrix6d J_C;              ///< carriage end-frame error → tool error
  Matrix6d J_L;              ///< leg errors → tool error
  GoughStewartJointJacobian J_P;  ///< joint-position errors → tool error
  Matrix6d to_base;          ///< B K: platform error (carriage frame) → hexapod error at the tool
  Matrix6d J1_inverse;       ///< J₁⁻¹
  GoughStewartJointJacobian J2;
};

/// Fills maps at q_C (n) and the platform pose; maps.G must be 6 x 4n (made here if not, else no
/// allocation). Leaves data.hexapod at the platform pose. Throws std::runtime_error when J₁ is
/// singular.
void hybridErrorMaps(const HybridModel& model, HybridData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& carriage_q, const RigidPose& platform,
                     HybridErrorMaps& maps);

/// Errors of one configuration, 6-vectors in the base frame.
struct HybridPoseErrors {
  Vector6d carriage = Vector6d::Zero();          ///< δX_C, carriage end frame
  Vector6d hexapod = Vector6d::Zero();           ///< B K δX_H, the hexapod's error at the tool
  Vector6d carriage_at_tool = Vector6d::Zero();  ///< J_C δX_C
  Vector6d tool = Vector6d::Zero();              ///< δX_T
};

/// First-order errors from the maps.
HybridPoseErrors firstOrderErrors(const HybridErrorMaps& maps, const HybridErrors& errors);

/// Exact errors: the perturbed carriage chain at q_C, the perturbed hexapod with its legs at the
/// nominal lengths + δl (forward kinematics from the nominal platform pose), composed; each error
/// is the exact poseDifference from the nominal. The hexapod part is the platform's difference in
/// the carriage frame moved to the tool point and rotated by R_C; carriage_at_tool is the tool
/// error with the hexapod errors zero. Allocates (builds the perturbed chain): study code.
/// Throws std::runtime_error if the perturbed forward kinematics does not converge.
HybridPoseErrors exactErrors(const HybridModel& model,
                             const Eigen::Ref<const Eigen::VectorXd>& carriage_q,
                             const RigidPose& platform, const HybridErrors& errors);

/// Covariances (6 x 6, base frame) of the error sources given their standard deviations.
struct HybridCovariance {
  Matrix6d carriage, hexapod, carriage_at_tool, tool;
};
/// Does not allocate.
HybridCovariance propagateCovariance(const HybridErrorMaps& maps, const HybridErrors& std_devs);

}  // namespace flexplan
