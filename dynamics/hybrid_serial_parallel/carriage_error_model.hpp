#pragma once
// Kinematic error model of a serial chain (the carriage of a hybrid robot) over its DH parameter
// errors. SI units: m, rad.
//
// Parameters. Each DH row i = 1..n has four constants (θ_i, d_i, a_i, α_i) (the joint variable
// adds to θ_i or d_i). The error vector Δρ (4n) is ordered by parameter kind, then by row:
//   Δρ = (Δθ_1..Δθ_n, Δd_1..Δd_n, Δa_1..Δa_n, Δα_1..Δα_n),
// and the real robot is the nominal table with every constant shifted by its error.
//
// End-frame error. The carriage end frame is the chain's tool frame: origin p = the tool point,
// axes R = ^0R_n. Its first-order error is the 6-vector, base frame,
//   δX_C = (δp, δΩ),  p_real = p + δp,  R_real = (I + [δΩ]×) R,
// and δX_C = G(q) Δρ with G (6 x 4n) the identification Jacobian. (Paul's base-frame differential
// operator δA with dT = δA·T has the same δΩ and the translation δ = δp − δΩ × p.)
// Each parameter moves every frame outboard of where it acts as one rigid motion, so G's columns
// are exact screw columns (standard DH, A_i = Rz(θ) Tz(d) Tx(a) Rx(α)):
//   θ_i: rotation about z_{i−1} through o_{i−1}:  (z_{i−1} × (p − o_{i−1}), z_{i−1})
//   d_i: translation along z_{i−1}:               (z_{i−1}, 0)
//   a_i: translation along x_i:                   (x_i, 0)
//   α_i: rotation about x_i through o_i:          (x_i × (p − o_i), x_i)
// and for modified DH (A_i = Rx(α) Tx(a) Rz(θ) Tz(d)): α_i about x_{i−1} through o_{i−1}, a_i
// along x_{i−1}, θ_i about z_i through o_i, d_i along z_i. This equals the sum of the paper's
// dA_i = A_i δA_i terms carried to the end (the product rule on A_1 … A_n).
//
// Covariance. For independent parameter errors with standard deviations σ_ρ (4n), the end-frame
// error covariance is Σ_C = G diag(σ_ρ²) Gᵀ (6 x 6).
#include <Eigen/Core>

#include "dynamics/serial_chain/serial_chain.hpp"

namespace flexplan {

/// Number of DH parameter errors of a chain with `joints` rows: 4 per row.
inline int dhErrorCount(int joints) { return 4 * joints; }

/// The chain with every DH constant shifted by its error Δρ (4n, ordering of the header): the
/// exact perturbed robot. Throws std::invalid_argument if Δρ has the wrong size.
SerialChainParams perturbedChain(const SerialChainParams& nominal,
                                 const Eigen::Ref<const Eigen::VectorXd>& dh_errors);

/// The identification Jacobian G (6 x 4n) at q (n): δX_C = G Δρ. Leaves the forwardKinematics
/// results in data (the end frame is data.tool_position, data.tool_rotation). Does not allocate.
void identificationJacobian(const SerialChainModel& model, SerialChainData& data,
                            const Eigen::Ref<const Eigen::VectorXd>& q,
                            Eigen::Ref<Eigen::MatrixXd> jacobian);

/// The 6-vector (δp, δΩ) (m, rad, base frame) that takes pose (p, R) to (p', R'): δp = p' − p,
/// δΩ = the rotation vector of R' Rᵀ (exact, not first order).
Eigen::Matrix<double, 6, 1> poseDifference(const Eigen::Vector3d& p, const Eigen::Matrix3d& R,
                                           const Eigen::Vector3d& p_real,
                                           const Eigen::Matrix3d& R_real);

}  // namespace flexplan
