#pragma once
// Internal to the dynamics layer: the prescribed-motion equations (flexible_chain.hpp) evaluated
// from each link's mass moments (FlexibleChainModel::linkInertia()) instead of point by point.
//
// In link i's floating frame (rotation R = R(ψ_i), origin O_i) a mass point p sits at
// u_p = (x_p, v_p), v_p = N_p Φ_i, so its Jacobian and acceleration bias are
//   J_p = R L_p,   L_p = B + (S u_p) ∂ψ_i/∂z + e_y N_p E_i,    B = Rᵀ ∂O_i/∂z  (2 x nz)
//   Rᵀ J̇_p ż = Rᵀ Ö_i,bias − ψ̇² u_p − 2 ψ̇ v̇_p e_x
// (S = R(π/2), E_i selects Φ_i). Every sum Σ m_p J_pᵀ J_p and Σ m_p J_pᵀ w_p the equations need
// is then a combination of Σ m, Σ m x, Σ m x², Σ m N, Σ m x N, Σ m NᵀN (constant) and Σ m v,
// Σ m v̇, Σ m v², Σ m v v̇, Σ m x v (per call, O(c²) each): the same numbers as the point sums
// to round-off, at a cost independent of the number of quadrature points.
#include <Eigen/Core>

#include "dynamics/flexible_chain/flexible_chain.hpp"

namespace flexplan::detail {

/// Φ̈ (nf) and, unless tau has size 0, τ (n) of prescribedMotion() at data.z = [q; Φ],
/// data.zd = [q̇; Φ̇] (set by the caller) and q̈ (n); phi, phid are Φ, Φ̇ (nf). Leaves data.M_ff,
/// data.llt_ff as MotionTerms::ElasticRows does. No allocation.
void prescribedMotionFromMoments(const FlexibleChainModel& model, FlexibleChainData& data,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                 const Eigen::Ref<const Eigen::VectorXd>& phi,
                                 const Eigen::Ref<const Eigen::VectorXd>& phid,
                                 Eigen::Ref<Eigen::VectorXd> phidd, Eigen::Ref<Eigen::VectorXd> tau);

/// Shared by the point-by-point and the moment paths: given data.M_ff = A_fᵀA_f (full, both
/// triangles) and data.rhs_f = −A_fᵀ b (nf), adds the rotary inertias, stiffness and damping and
/// solves M_ff Φ̈ = Q_g,f − M_fq q̈ − h_f − K Φ − C Φ̇ (factor kept in data.llt_ff).
void solveElasticAccelerations(const FlexibleChainModel& model, FlexibleChainData& data,
                               const Eigen::Ref<const Eigen::VectorXd>& qdd,
                               const Eigen::Ref<const Eigen::VectorXd>& phi,
                               const Eigen::Ref<const Eigen::VectorXd>& phid,
                               Eigen::Ref<Eigen::VectorXd> phidd);

/// Exact directional derivatives of Φ̈ and τ (forward mode, the derivative of the computation
/// above) along d directions (columns) dq, dqd, dqdd (n x d), dphi, dphid (nf x d), at the point
/// of the last prescribedMotionFromMoments() call on `data`, whose value pass and factor of M_ff
/// it reuses: qdd (n), phid, phidd (nf) are that call's q̈, Φ̇ and result. dphidd: nf x d; dtau:
/// n x d, or no columns to skip δτ (one more pass over the links per direction; a wrong shape
/// throws std::invalid_argument). Cost O(d · n · nz) plus one triangular solve per direction;
/// the directions run together, link by link (data.tangent_batch, allocated only when a call
/// needs more lanes than any before it on `data`).
void prescribedMotionTangentFromMoments(
    const FlexibleChainModel& model, FlexibleChainData& data,
    const Eigen::Ref<const Eigen::VectorXd>& qdd, const Eigen::Ref<const Eigen::VectorXd>& phid,
    const Eigen::Ref<const Eigen::VectorXd>& phidd,
    const Eigen::Ref<const Eigen::MatrixXd>& dq, const Eigen::Ref<const Eigen::MatrixXd>& dqd,
    const Eigen::Ref<const Eigen::MatrixXd>& dqdd, const Eigen::Ref<const Eigen::MatrixXd>& dphi,
    const Eigen::Ref<const Eigen::MatrixXd>& dphid, Eigen::Ref<Eigen::MatrixXd> dphidd,
    Eigen::Ref<Eigen::MatrixXd> dtau);

}  // namespace flexplan::detail
