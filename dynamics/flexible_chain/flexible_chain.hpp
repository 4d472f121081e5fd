#pragma once
// Planar chain of n revolute joints and n flexible Euler–Bernoulli links (the FE model of Yue et
// al. 2002).
//
// Coordinates  z = [q; Φ] ∈ R^nz,  nz = n + nf.  q ∈ R^n joint angles; Φ = [Φ_1; …; Φ_n], where
// (finite elements, the default) Φ_i ∈ R^(2 e_i) holds (v, θ = ∂v/∂x) at nodes 1…e_i of link
// i's e_i cubic Hermite elements, in the link's floating frame, which is clamped at the joint
// (node 0: v = θ = 0); or (modal) Φ_i ∈ R^k holds the amplitudes of link i's first k FE modes,
// Φ_FE,i = T_i Φ_i (elementCoordinates()). The modal model is the FE model restricted to that
// subspace (a Galerkin projection: every term below is the FE term with v(x) = N(x) T_i Φ_i).
//
// Kinematics (rotor-beam coupling: the next frame follows the deformed tip in position AND slope):
//   ψ_1 = q_1,  ψ_{i+1} = ψ_i + θ_i(L_i) + q_{i+1}            absolute frame angle of link i
//   O_1 = 0,    O_{i+1} = O_i + R(ψ_i) [L_i, v_i(L_i)]ᵀ        joint positions
//   r_i(x) = O_i + R(ψ_i) [x, v_i(x)]ᵀ                          a point of link i's neutral axis
// Mass: distributed ρA on every link (no cross-section rotary inertia); lumped tip mass and rotary
// inertia at each link end; hub i rotates with ψ_i; payload (mass, inertia) at the endpoint.
//
// Equations of motion (virtual power, Jourdain):
//   M(z) z̈ + h(z, ż) = Q_g(z) + [τ; −K Φ − C Φ̇],     C = α M_ff(z) + β K   (Rayleigh)
//   M = Σ ∫ ρA JᵀJ dx + Σ m J_pᵀJ_p + Σ I j_kᵀj_k,   h = Σ ∫ ρA Jᵀ(J̇ż) dx + Σ m J_pᵀ(J̇_p ż)
// with J = ∂r/∂z. Integrals by 4-point Gauss–Legendre per element (exact: degree ≤ 6).
// The damping mass term uses M_ff at the current configuration (it reduces to the usual constant
// consistent mass for a single link).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "dynamics/flexible_chain/flexible_chain_params.hpp"

namespace flexplan {

class FlexibleChainModel {
 public:
  /// Validates params (std::invalid_argument naming the field) and precomputes K, the quadrature
  /// points and, for ElasticModel::Modal, each link's mode basis (see elementCoordinates()).
  explicit FlexibleChainModel(FlexibleChainParams params);

  const FlexibleChainParams& params() const { return params_; }
  ElasticModel elasticModel() const { return params_.model; }
  int nq() const { return nq_; }  ///< joints n
  int nf() const { return nf_; }  ///< elastic coordinates
  int nz() const { return nq_ + nf_; }
  /// Offset of link i's block Φ_i inside Φ (0-based link index).
  int elasticOffset(int link) const { return link_offset_[link]; }
  /// Entries of Φ_i: 2 e_i (finite elements) or k = modes_per_link (modal).
  int elasticCount(int link) const { return link_count_[link]; }

  /// A linear function of Φ that reads one contiguous block: coefficients · Φ.segment(start, n).
  /// Every deflection the kinematics needs is one (a point's v(x), a link tip's v and slope θ):
  /// finite elements: the ≤ 4 Hermite values of the point's element; modal: the k mode shapes.
  struct ElasticRow {
    int start = 0;
    Eigen::RowVectorXd coefficients;
    int count() const { return static_cast<int>(coefficients.size()); }
    template <class Vector>
    double dot(const Vector& phi) const {
      return coefficients.dot(phi.segment(start, coefficients.size()));
    }
  };
  /// v_i(L_i) and θ_i(L_i) = ∂v_i/∂x (L_i), link i's tip displacement and slope.
  const ElasticRow& tipDisplacement(int link) const { return tip_displacement_[link]; }
  const ElasticRow& tipSlope(int link) const { return tip_slope_[link]; }
  /// Index inside Φ of the tip node's displacement / slope: finite elements only (for modal
  /// coordinates use tipDisplacement()/tipSlope(); std::logic_error otherwise).
  int tipDisplacementIndex(int link) const;
  int tipSlopeIndex(int link) const;

  const Eigen::MatrixXd& stiffness() const { return K_; }  ///< K, nf x nf, block diagonal
  /// Rotary inertias' constant contribution to M (hubs, tip and payload inertias), nz x nz.
  const Eigen::MatrixXd& rotaryMass() const { return M_rotary_; }

  struct QuadraturePoint {
    int link;
    int element;            ///< 0-based within the link
    double x;               ///< distance from the joint along the undeformed link, m
    double weight;          ///< ρA × Gauss weight × element length, kg
    ElasticRow deflection;  ///< v_i(x) as a row over Φ
  };
  const std::vector<QuadraturePoint>& quadrature() const { return points_; }
  /// Mass points visited per evaluation: the quadrature points and one lumped point per link tip.
  int massPointCount() const { return static_cast<int>(points_.size()) + nq_; }
  /// Index in the finite-element coordinates Φ_FE (2 Σ e_i entries, link by link) of element dof
  /// k (0..3 = v_a, θ_a, v_b, θ_b), or −1 for the clamped node.
  int elementDof(int link, int element, int k) const;
  /// Φ_FE = T Φ: the nodal (v, θ) of every element node. T = I (finite elements) or
  /// blockdiag(T_1, …, T_n) (modal), where the k columns of T_i (2 e_i x k) are link i's first k
  /// modes, K_i φ = ω² M_i φ, with K_i its FE stiffness and M_i its diagonal block of M_ff at the
  /// straight, undeformed arm (q = 0, Φ = 0): link i clamped at its joint, the other joints and
  /// links' deflections held, the outboard arm riding on its tip. Each mode is scaled so its
  /// largest nodal |v| is 1 (so modal amplitudes are in m, like the FE displacements).
  Eigen::VectorXd elementCoordinates(const Eigen::Ref<const Eigen::VectorXd>& phi) const;
  /// T_i, 2 e_i x elasticCount(i) (the identity for finite elements).
  const Eigen::MatrixXd& modeBasis(int link) const { return basis_[link]; }
  /// ∂ψ_i/∂z, constant because ψ is linear in z (nz).
  const Eigen::RowVectorXd& frameAngleGradient(int link) const { return dpsi_dz_[link]; }

  /// Link i's mass moments in its floating frame, over its mass points p (the quadrature points
  /// and the lumped tip, m_p kg at distance x_p with deflection row N_p, v_p = N_p Φ_i; c =
  /// elasticCount(i)). Every mass term of the link is a combination of these (Galerkin: the same
  /// sums as the point-by-point evaluation, formed once). N_p is over Φ_i (local columns).
  struct LinkInertia {
    double mass = 0.0;               ///< Σ m_p, kg
    double first = 0.0;              ///< Σ m_p x_p, kg m
    double second = 0.0;             ///< Σ m_p x_p², kg m²
    Eigen::RowVectorXd shape;        ///< Σ m_p N_p (c)
    Eigen::RowVectorXd first_shape;  ///< Σ m_p x_p N_p (c)
    Eigen::MatrixXd shape_shape;     ///< Σ m_p N_pᵀ N_p (c x c), the link's own elastic mass
  };
  const LinkInertia& linkInertia(int link) const { return inertia_[link]; }

 private:
  void buildFiniteElements();
  void buildRigidCoupling();
  void reduceToModes();
  void buildLinkInertia();

  FlexibleChainParams params_;
  int nq_ = 0;
  int nf_ = 0;
  std::vector<int> link_offset_, link_count_;
  std::vector<int> fe_offset_;  ///< link offsets in Φ_FE
  Eigen::MatrixXd K_;
  Eigen::MatrixXd M_rotary_;
  std::vector<QuadraturePoint> points_;
  std::vector<ElasticRow> tip_displacement_, tip_slope_;
  std::vector<Eigen::MatrixXd> basis_;
  std::vector<Eigen::RowVectorXd> dpsi_dz_;
  std::vector<LinkInertia> inertia_;
};

/// Workspace for one thread: made once from a model, reused for every evaluation (no allocation
/// in the hot path). Members after computeDynamicsTerms() hold the terms at the last (z, ż).
struct FlexibleChainData {
  explicit FlexibleChainData(const FlexibleChainModel& model);

  Eigen::MatrixXd M;              ///< nz x nz, symmetric positive definite
  Eigen::VectorXd h;              ///< nz, velocity-product (Coriolis/centrifugal) terms
  Eigen::VectorXd gravity_force;  ///< nz, Q_g
  double potential_energy = 0.0;  ///< gravitational, −Σ m g·r

  // Scratch for the kinematic recursion and the solves.
  Eigen::Matrix<double, 2, Eigen::Dynamic> J, J_origin;
  Eigen::MatrixXd J_stack;           ///< 2P x nz: √m J of every mass point
  Eigen::VectorXd a_stack, g_stack;  ///< 2P: √m J̇ż and √m g
  Eigen::VectorXd b_stack, c_stack;  ///< 2P: b = A_q q̈ + a − g and b + A_f Φ̈ (ElasticRows)
  Eigen::VectorXd zdd;               ///< nz: z̈ (ElasticRows torque)
  Eigen::MatrixXd M_ff;
  Eigen::VectorXd rhs_f, phidd;
  Eigen::VectorXd generalized;
  Eigen::VectorXd z, zd;
  Eigen::LLT<Eigen::MatrixXd> llt_full, llt_ff;

  // Scratch of the link-moment path (MotionTerms::LinkMoments), per link i: the frame's
  // Jacobian rows B_i = R(ψ_i)ᵀ ∂O_i/∂z, its bias and the Φ_i-dependent moments, kept from the
  // Φ̈ pass for the τ pass.
  struct LinkMotion {
    Eigen::Matrix2d R;         ///< R(ψ_i)
    double psid = 0.0;         ///< ψ̇_i
    Eigen::Vector2d bias;      ///< R(ψ_i)ᵀ (Ö_i bias − g)
    double v = 0.0, vd = 0.0;  ///< Σ m v, Σ m v̇
    double vv = 0.0, vvd = 0.0, xv = 0.0;  ///< Σ m v², Σ m v v̇, Σ m x v
    Eigen::Vector2d tip;       ///< (L_i, v_i(L_i)), the tip in the link frame
    double tip_vd = 0.0;       ///< v̇_i(L_i)
    Eigen::Vector2d beta;      ///< B_i,q q̈ + bias (the Φ̈ pass's β)
    double gamma = 0.0;        ///< ∂ψ_i/∂q q̈
    Eigen::Vector3d loads;     ///< the Φ̈ pass's Σ m w_x, Σ m w_y, Σ m (x w_y − v w_x)
    Eigen::Matrix3d C;         ///< the moment matrix of (1, x, v): Σ m [1 x v]ᵀ[1 x v]-like
    // Tangent preparation for w = Φ̈ + α Φ̇ (direction-independent): V w, C V w, Σ m N w_i.
    Eigen::Vector3d Vw, CVw;
    double shape_w = 0.0;
    // The τ pass's β, γ and loads at ζ = z̈ (tangents with δτ only).
    Eigen::Vector2d torque_beta;
    double torque_gamma = 0.0;
    Eigen::Vector3d torque_loads;
  };
  std::vector<LinkMotion> link_motion;  ///< n
  Eigen::MatrixXd frame_B;              ///< 2n x nz: rows 2i, 2i+1 = B_i
  Eigen::MatrixXd frame_J;              ///< 2n x nz: rows 2i, 2i+1 = ∂O_i/∂z
  Eigen::VectorXd tangent_w;            ///< nf: Φ̈ + α Φ̇ of the tangents' value pass
  // Scratch of the link-moment tangents, d directions at once, each quantity stored
  // direction-fastest in L lanes (entry (k, j) at j + L k; L = d rounded up to a multiple of 4,
  // the padding lanes hold zero directions); grown on the first call with more lanes than before.
  struct TangentBatch {
    int directions = 0;                      ///< d
    int lanes = 0;                           ///< L
    int capacity = 0;                        ///< the largest L the buffers hold
    Eigen::VectorXd dq, dqd, dqdd;           ///< L n
    Eigen::VectorXd dphi, dphid, rhs, step;  ///< L nf (rhs: M_ff δΦ̈, then δΦ̈)
    Eigen::VectorXd dJ;                      ///< L 2nz: δ ∂O/∂z of the current link's origin
    Eigen::VectorXd dB;                      ///< L 2nz n: every link's δB_i
    Eigen::VectorXd link, work, dP;          ///< per-link δ fields, the link's sums, δ(NᵀN Φ)
  } tangent_batch;
  Eigen::Matrix<double, 3, Eigen::Dynamic> frame_V, frame_CV;  ///< 3 x nf
  Eigen::VectorXd shape_phi;                                   ///< max c: Σ m N_pᵀ N_p Φ_i
  Eigen::MatrixXd link_shape_phi;       ///< max c x n: column i = Σ m N_pᵀ N_p Φ_i of link i
  Eigen::VectorXd generalized_f;        ///< nf
};

/// Fills data.M, data.h, data.gravity_force, data.potential_energy at (z, ż), both nz.
void computeDynamicsTerms(const FlexibleChainModel& model, FlexibleChainData& data,
                          const Eigen::Ref<const Eigen::VectorXd>& z,
                          const Eigen::Ref<const Eigen::VectorXd>& zd);

/// Forward dynamics: z̈ (nz) from z, ż (nz) and joint torques τ (n).
void forwardDynamics(const FlexibleChainModel& model, FlexibleChainData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& z,
                     const Eigen::Ref<const Eigen::VectorXd>& zd,
                     const Eigen::Ref<const Eigen::VectorXd>& tau, Eigen::Ref<Eigen::VectorXd> zdd);

/// Which dynamics terms prescribedMotion() leaves in `data`.
enum class MotionTerms {
  /// Only what Φ̈ and τ need: data.M_ff and its factor data.llt_ff, data.z, data.zd (the fast
  /// path of a simulation's right-hand side; data.M, h, gravity_force are not updated).
  ElasticRows,
  /// Also data.M (all nz x nz), data.h, data.gravity_force, as computeDynamicsTerms() (what the
  /// tangents of flexible_chain_derivatives.hpp read).
  Full,
  /// As ElasticRows (the same data members), from each link's mass moments (linkInertia()) in
  /// its floating frame instead of point by point: the cost no longer grows with the quadrature
  /// points (flexible_chain_moments.hpp). The simulations' default.
  LinkMoments,
};

/// Prescribed joint motion (the equations of motion above split into their elastic and joint
/// rows): given q, q̇, q̈ (n) and Φ, Φ̇ (nf), returns
///   Φ̈ = M_ff⁻¹ (Q_g,f − M_fq q̈ − h_f − KΦ − CΦ̇)                       (nf)
///   τ  = M_qq q̈ + M_qf Φ̈ + h_q − Q_g,q                                   (n)
/// tau may be an empty Ref-able vector of size 0 to skip the torque.
/// With A = [√m_p J_p] over the mass points and b = A_q q̈ + [√m_p J̇_p ż] − [√m_p g], the
/// ElasticRows path evaluates Q_g,f − M_fq q̈ − h_f = −A_fᵀ b − M_rot,fq q̈ and
/// τ = A_qᵀ (b + A_f Φ̈) + [M_rot z̈]_q, and forms only M_ff = A_fᵀA_f + M_rot,ff, link by link over
/// the columns each link's points depend on: no nz x nz product, no allocation.
void prescribedMotion(const FlexibleChainModel& model, FlexibleChainData& data,
                      const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      const Eigen::Ref<const Eigen::VectorXd>& phi,
                      const Eigen::Ref<const Eigen::VectorXd>& phid,
                      Eigen::Ref<Eigen::VectorXd> phidd, Eigen::Ref<Eigen::VectorXd> tau,
                      MotionTerms terms = MotionTerms::LinkMoments);

/// Endpoint r_n(L_n) of the deformed arm (q: n, phi: nf).
Eigen::Vector2d endpointPosition(const FlexibleChainModel& model,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& phi);
/// Endpoint of the rigid arm (Φ = 0) at the same joint angles.
Eigen::Vector2d rigidEndpointPosition(const FlexibleChainModel& model,
                                      const Eigen::Ref<const Eigen::VectorXd>& q);
/// Joint positions O_1..O_n and the endpoint (n + 1 points, columns) of the deformed arm.
Eigen::Matrix2Xd jointPositions(const FlexibleChainModel& model,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& phi);
/// Points of the deformed neutral axes, `per_element` samples per element plus the joints, for
/// drawing the arm (columns, from the base to the endpoint).
Eigen::Matrix2Xd armShape(const FlexibleChainModel& model,
                          const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& phi, int per_element = 4);

struct ChainEnergy {
  double kinetic = 0.0;    ///< ½ żᵀ M ż
  double elastic = 0.0;    ///< ½ Φᵀ K Φ
  double potential = 0.0;  ///< gravitational
  double total() const { return kinetic + elastic + potential; }
};
ChainEnergy energy(const FlexibleChainModel& model, FlexibleChainData& data,
                   const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::Ref<const Eigen::VectorXd>& zd);

enum class JointCondition { Locked, Free };

/// Linearized natural frequencies (Hz, ascending) about (q, Φ = 0, at rest):
///   locked:  K φ = ω² M_ff(q, 0) φ                        (nf values)
///   free:    blockdiag(0, K) φ = ω² M(q, 0) φ             (nz values, n of them zero)
/// Gravity's geometric stiffness is not included.
std::vector<double> naturalFrequencies(const FlexibleChainModel& model,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       JointCondition condition);

}  // namespace flexplan
