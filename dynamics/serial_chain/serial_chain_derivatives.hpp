#pragma once
// Exact partial derivatives of the serial chain's inverse dynamics (serial_chain.hpp)
//   τ = RNEA(q, q̇, q̈) = M(q) q̈ + c(q, q̇) + g(q) + f(q̇)        (n joints)
// with respect to q, q̇ and q̈: ∂τ/∂q, ∂τ/∂q̇ (n x n each, computed by a recursion in the spirit of
// Carpentier & Mansard 2018, "Analytical derivatives of rigid body dynamics algorithms") and
// ∂τ/∂q̈ = M(q) (n x n, the mass matrix of serial_chain.hpp). Same
// conventions as inverseDynamics(): gravity enters as the base acceleration −gravity, the
// friction law is the one of serial_chain.hpp, and
//   ∂f_i/∂q̇_i = viscous_i + coulomb_i (1 − tanh²(q̇_i/ε)) / ε   for ε = coulomb_smoothing > 0,
//   ∂f_i/∂q̇_i = viscous_i                                        for ε = 0 (the exact sign: its
//                                                                 derivative is 0 off q̇_i = 0,
//                                                                 and 0 is taken at q̇_i = 0).
//
// The maths. Every spatial vector is expressed in the base frame and referred to the base origin
// O: a motion (ω, v) with v the velocity of the body point at O, a force (n, f) with n the moment
// about O. Then link i (0-based) has the motion subspace S_i (6), velocity V_i, acceleration A_i,
// spatial inertia I_i (6 x 6 in the maths; mass, first moment and inertia about O in the code):
//   V_i = V_{i−1} + S_i q̇_i,   A_i = A_{i−1} + S_i q̈_i + U_i q̇_i,   U_i = V_{i−1} × S_i,
//   F_i = I_i A_i + V_i ×* I_i V_i,   F^c_i = Σ_{k≥i} F_k,   τ_i = S_iᵀ F^c_i + f_i(q̇_i),
// with V_{−1} = 0, A_{−1} = (0, −gravity), m × m' = (ω × ω', ω × v' + v × ω'),
// m ×* f = (ω × n + v × f, ω × f), and no transforms in the backward sum (one frame).
// Moving q_j moves every link k ≥ j rigidly about axis S_j. Differentiating in the moving link
// frames (so that I_k and S_k are constant) and expressing the result in the base frame:
//   ∂V_k = U_j,   ∂A_k = B_j + U_j × V_k,   B_j = A_{j−1} × S_j − U_j × V_{j−1}      (k ≥ j)
//   ∂F_k = I_k B_j + C_k U_j,  C_k x = I_k (x × V_k) + x ×* I_k V_k + V_k ×* I_k x,
// and the base-frame force of links k ≥ j also turns with them (+ S_j ×* F_k). For q̇_j:
//   ∂V_k/∂q̇_j = S_j,  ∂A_k/∂q̇_j = S_j × V_k + 2 U_j,  ∂F_k/∂q̇_j = 2 I_k U_j + C_k S_j.
// C_k = −(P_k + P_kᵀ) + (x ↦ x ×* H_k) with P_k = I_k (V_k ×) and H_k = I_k V_k, so that the
// composites I^c_i, Σ^c_i = Σ_{k≥i} (P_k + P_kᵀ) (symmetric, its lower-right 3 x 3 block is zero)
// and H^c_i = Σ_{k≥i} H_k summarize all links outboard of i. With the force rows
//   Y_i = I^c_i S_i,   Z_i = −Σ^c_i S_i − S_i ×* H^c_i        (S_iᵀ C^c_i x = Z_i · x)
// and the force columns
//   W_j  = I^c_j B_j − Σ^c_j U_j + U_j ×* H^c_j + S_j ×* F^c_j,
//   W'_j = 2 I^c_j U_j − Σ^c_j S_j + S_j ×* H^c_j,
// the derivatives are (· pairs a force with a motion: n·ω + f·v)
//   ∂τ_i/∂q_j = Y_i·B_j + Z_i·U_j   (i ≥ j),      S_i·W_j    (i < j),
//   ∂τ_i/∂q̇_j = 2 Y_i·U_j + Z_i·S_j (i ≥ j),     S_i·W'_j   (i < j),   plus ∂f_i/∂q̇_i on the diagonal.
//   ∂τ_i/∂q̈_j = M_ij = Y_i·S_j (i ≥ j, M symmetric): the composite-rigid-body formula on the same
// composites, which costs a few flops per entry where a call of massMatrix() would repeat the
// joint transforms and a composite pass (about 1.5 RNEAs); the tests check it equals massMatrix().
// One forward and one backward pass over the links (O(n)) and O(1) work per matrix entry: O(n²).
//
// Model/Data split as in serial_chain.hpp: SerialChainDerivativeData is made once from a model
// and reused; inverseDynamicsDerivatives() does not allocate (unless it throws). One Data per
// thread. Size mismatches throw std::invalid_argument naming the argument, expected vs actual.
#include <vector>

#include <Eigen/Core>

#include "dynamics/serial_chain/serial_chain.hpp"

namespace flexplan {

/// A spatial vector in the base frame: a motion (angular velocity, velocity of the body point at
/// the base origin) or a force (moment about the base origin, force), by context.
struct SerialSpatialVector {
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
};

/// Per-link quantities of the last evaluation, base frame, referred to the base origin (the
/// symbols of the header comment).
struct SerialLinkDerivativeState {
  SerialSpatialVector axis;           ///< S_i, motion
  SerialSpatialVector velocity;       ///< V_i, motion
  SerialSpatialVector acceleration;   ///< A_i, motion
  SerialSpatialVector axis_rate;      ///< U_i = V_{i−1} × S_i, motion
  SerialSpatialVector q_shift;        ///< B_i, motion
  /// Composite of links i..n−1: spatial inertia I^c_i (mass, first moment, inertia about O).
  double composite_mass = 0.0;
  Eigen::Vector3d composite_first_moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d composite_inertia = Eigen::Matrix3d::Zero();
  SerialSpatialVector composite_momentum;  ///< H^c_i, force
  SerialSpatialVector composite_force;     ///< F^c_i, force
  /// Σ^c_i = [sigma_block, [sigma]×; −[sigma]×, 0] (upper-left 3 x 3 symmetric, sigma 3).
  Eigen::Matrix3d sigma_block = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
  SerialSpatialVector row_inertia;   ///< Y_i, force
  SerialSpatialVector row_coupling;  ///< Z_i, force
  SerialSpatialVector column_q;      ///< W_i, force
  SerialSpatialVector column_qd;     ///< W'_i, force
};

/// Workspace for one thread, sized once from a model.
struct SerialChainDerivativeData {
  explicit SerialChainDerivativeData(const SerialChainModel& model);
  int joints() const { return static_cast<int>(links.size()); }

  SerialChainData chain;                        ///< the link frames ^0T_i
  std::vector<SerialLinkDerivativeState> links;  ///< n
  Eigen::VectorXd friction;                      ///< n, f(q̇) of the last evaluation
};

/// τ = inverseDynamics(q, q̇, q̈) (n) and its exact partial derivatives at (q, qd, qdd) (n each):
/// dtau_dq = ∂τ/∂q, dtau_dqd = ∂τ/∂q̇, dtau_dqdd = ∂τ/∂q̈ = M(q) (n x n each, entry (i, j) =
/// ∂τ_i/∂x_j). Leaves the forwardKinematics() results in data.chain.
void inverseDynamicsDerivatives(const SerialChainModel& model, SerialChainDerivativeData& data,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd,
                                const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                Eigen::Ref<Eigen::VectorXd> tau,
                                Eigen::Ref<Eigen::MatrixXd> dtau_dq,
                                Eigen::Ref<Eigen::MatrixXd> dtau_dqd,
                                Eigen::Ref<Eigen::MatrixXd> dtau_dqdd);

}  // namespace flexplan
