#pragma once
// Exact directional derivatives (forward-mode tangents) of the flexible chain's prescribed-motion
// equations and the endpoint Jacobians, for forward sensitivities and Newton Jacobians.
//
// Prescribed motion (flexible_chain.hpp), with z = [q; Φ], z̈ = [q̈; Φ̈], C = α M_ff + β K:
//   r   = Q_g,f − M_fq q̈ − h_f − K Φ − C Φ̇,      Φ̈ = M_ff⁻¹ r
//   τ   = M_qq q̈ + M_qf Φ̈ + h_q − Q_g,q
// Along a direction (δq, δq̇, δq̈, δΦ, δΦ̇) (δz = [δq; δΦ], δż = [δq̇; δΦ̇]):
//   M_ff δΦ̈ = −[δM z̈ + δh − δQ_g]_f − α [δM (0; Φ̇)]_f − M_fq δq̈ − K δΦ − C δΦ̇
//   δτ      =  [δM z̈ + δh − δQ_g]_q + M_qq δq̈ + M_qf δΦ̈
// reusing the Cholesky factor of M_ff from the value pass (M_rotary is constant: δM_rotary = 0).
// With A = [√m_p J_p] stacked over the mass points p (J_p = ∂r_p/∂z), a = [√m_p J̇_p ż],
// g_s = [√m_p g]:  M = AᵀA + M_rotary, h = Aᵀa, Q_g = Aᵀg_s, so for a fixed vector w
//   δM w + δh − δQ_g = δAᵀ u + Aᵀ (δA w + δa),    u = A w + a − g_s,
// and δM is never formed. Both terms are evaluated exactly by walking the kinematic recursion
// (hand-derived, not difference quotients):
//   • δAᵀ u = (∂²/∂z²  Σ_p m_p u_p·r_p) δz is a symmetric low-rank map of δz: with per-link
//     sums of the loads u_p (each link tip also carries every load outboard of it),
//     δAᵀ u = −Σ_i [ ∂ψ_iᵀ (κ_i δψ_i + G_iᵀ δΦ) + G_i δψ_i ],
//     κ_i = Σ_p ρ_p·U_p,  G_i = Σ_p (t_i·U_p) N_pᵀ   (ρ_p = R(ψ_i)(x, v), t_i = R(ψ_i) e_x);
//   • δA w + δa is, per point, a 2-vector obtained by one forward sweep per direction; its
//     product with Aᵀ by one backward sweep (loads accumulated towards the base).
// Cost per direction is O(mass points + nf²), against O(mass points · nz²) for the value pass.

#include <Eigen/Core>
#include <vector>

#include "dynamics/flexible_chain/flexible_chain.hpp"

namespace flexplan {

/// Workspace for the tangents, made once per thread from a model (no allocation in the hot path
/// for up to `max_directions` directions; more directions may allocate once, then are kept).
struct FlexibleChainTangentData {
  explicit FlexibleChainTangentData(const FlexibleChainModel& model, int max_directions = 0);

  /// Grows the per-direction scratch to `directions` columns (allocates only when growing).
  void reserve(int directions);
  int capacity() const { return static_cast<int>(dpsi.cols()); }

  /// A mass point: a quadrature point or a link's lumped tip (then deflection = the tip's v row).
  struct MassPoint {
    int link = 0;
    double x = 0.0;     ///< distance from the joint along the undeformed link, m
    double mass = 0.0;  ///< kg
    FlexibleChainModel::ElasticRow deflection;  ///< v(x) as a row over Φ
  };
  std::vector<MassPoint> points;  ///< P = model.massPointCount(): link by link, tip last
  std::vector<int> link_end;      ///< n: one past link i's last point (its tip)
  Eigen::MatrixXd dpsi_dz;        ///< n x nz, rows ∂ψ_i/∂z

  // Value-pass quantities at the current point (P columns / n entries), per channel c: channel 0
  // weights w = z̈ + α (0; Φ̇) and gives the Φ̈ rows; channel 1 weights w = z̈ and gives the τ rows
  // (used only when α > 0 and dtau is asked for; otherwise channel 0 serves both).
  Eigen::VectorXd zdd, w[2];         ///< nz: z̈ and the channels' w
  Eigen::Matrix2Xd rho;              ///< 2 x P: R(ψ_i) (x, v)
  Eigen::VectorXd vdot, vw[2];       ///< P: v̇ and N_p·w_Φ per channel
  Eigen::Matrix2Xd load[2];          ///< 2 x P: m (J w + J̇ż − g) per channel
  Eigen::Matrix2Xd tangent, normal;  ///< 2 x n: R(ψ_i) e_x, R(ψ_i) e_y
  Eigen::VectorXd psid, psiw[2];     ///< n: ψ̇_i and ∂ψ_i/∂z·w per channel
  Eigen::VectorXd kappa[2];          ///< n: κ_i of δAᵀu (see the top of this header)
  Eigen::MatrixXd G[2];              ///< nf x n: columns G_i (their Φ rows)
  Eigen::MatrixXd damping;           ///< nf x nf, C = α M_ff + β K
  Eigen::Matrix2Xd sigma_load[2];    ///< 2 x P: m (δ(J w) + δa) of one direction
  // Per-direction scratch (capacity columns).
  Eigen::MatrixXd dpsi, dpsid;  ///< n x d: δψ, δψ̇
  Eigen::MatrixXd lambda[2];  ///< n x d: [δM w + δh − δQ_g] = ∂ψᵀ λ + (0; elastic − G δψ)
  Eigen::MatrixXd elastic;  ///< nf x d: the Φ rows of Aᵀ(δA w + δa) beyond ∂ψᵀ(…)
};

/// Compute: the value pass at the given point (always correct). Reuse: `data` and `tangent` hold
/// the value pass of the previous call at this very point (same model, q, q̇, q̈, Φ, Φ̇; the caller
/// vouches for it, e.g. CVODES' sensitivity corrector iterating at a fixed state), so only the
/// directions are computed; tau and dtau must then have size 0.
enum class ValuePass { Compute, Reuse };

/// Value and directional derivatives of prescribedMotion() (flexible_chain.hpp) along d directions
/// at once. Point: q, qd, qdd (n), phi, phid (nf). Directions (columns): dq, dqd, dqdd (n x d),
/// dphi, dphid (nf x d). Outputs: phidd (nf) and tau (n, or size 0 to skip), exactly as
/// prescribedMotion() gives them; dphidd (nf x d) and dtau (n x d, or 0 columns to skip) =
/// the exact derivatives of Φ̈ and τ along each direction (forward mode, not difference quotients).
/// d = 0 is allowed. Leaves `data` as prescribedMotion() does. Throws std::invalid_argument
/// naming the argument on any dimension mismatch, or if `tangent` was made for another model.
void prescribedMotionTangent(
    const FlexibleChainModel& model, FlexibleChainData& data, FlexibleChainTangentData& tangent,
    const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
    const Eigen::Ref<const Eigen::VectorXd>& qdd, const Eigen::Ref<const Eigen::VectorXd>& phi,
    const Eigen::Ref<const Eigen::VectorXd>& phid, const Eigen::Ref<const Eigen::MatrixXd>& dq,
    const Eigen::Ref<const Eigen::MatrixXd>& dqd, const Eigen::Ref<const Eigen::MatrixXd>& dqdd,
    const Eigen::Ref<const Eigen::MatrixXd>& dphi, const Eigen::Ref<const Eigen::MatrixXd>& dphid,
    Eigen::Ref<Eigen::VectorXd> phidd, Eigen::Ref<Eigen::VectorXd> tau,
    Eigen::Ref<Eigen::MatrixXd> dphidd, Eigen::Ref<Eigen::MatrixXd> dtau,
    ValuePass value_pass = ValuePass::Compute);

/// Workspace for prescribedMotionStateJacobian(): the tangent scratch for 2 nf directions and the
/// constant unit directions, made once per thread (no allocation per call).
struct PrescribedMotionJacobianData {
  explicit PrescribedMotionJacobianData(const FlexibleChainModel& model);
  FlexibleChainTangentData tangent;
  Eigen::MatrixXd zero_q;     ///< n x 2nf, δq = δq̇ = δq̈ = 0
  Eigen::MatrixXd unit_phi;   ///< nf x 2nf, [I 0]
  Eigen::MatrixXd unit_phid;  ///< nf x 2nf, [0 I]
  Eigen::VectorXd phidd;      ///< nf
  Eigen::VectorXd no_tau;     ///< size 0
  Eigen::MatrixXd no_dtau;    ///< n x 0
};

/// The elastic state's Jacobian under a prescribed joint motion (q, q̇, q̈ held fixed), exact:
///   J = [∂Φ̈/∂Φ, ∂Φ̈/∂Φ̇]  (nf x 2 nf)  at q, qd, qdd (n), phi, phid (nf),
/// with Φ̈ of prescribedMotion(); the Newton matrix of an implicit integrator of y = (Φ, Φ̇) is
/// built from it. Leaves `data` as prescribedMotion() does.
void prescribedMotionStateJacobian(
    const FlexibleChainModel& model, FlexibleChainData& data, PrescribedMotionJacobianData& work,
    const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
    const Eigen::Ref<const Eigen::VectorXd>& qdd, const Eigen::Ref<const Eigen::VectorXd>& phi,
    const Eigen::Ref<const Eigen::VectorXd>& phid, Eigen::Ref<Eigen::MatrixXd> J);

/// ∂r_n(L_n)/∂z: the deformed endpoint's Jacobian w.r.t. z = [q; Φ] (q: n, phi: nf), J: 2 x nz.
///   J = Σ_i [ S R(ψ_i) (L_i, v_i(L_i)) ∂ψ_i/∂z + R(ψ_i) e_y ∂v_i(L_i)/∂z ]
void endpointJacobian(const FlexibleChainModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& phi, Eigen::Ref<Eigen::Matrix2Xd> J);
/// ∂(rigid endpoint)/∂q (q: n), J: 2 x n — the endpoint Jacobian at Φ = 0 restricted to q.
void rigidEndpointJacobian(const FlexibleChainModel& model,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           Eigen::Ref<Eigen::Matrix2Xd> J);

}  // namespace flexplan
