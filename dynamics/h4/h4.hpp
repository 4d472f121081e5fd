#pragma once
// H4: a four-degree-of-freedom (x, y, z, θ) parallel robot of the Delta family with an articulated
// nacelle. SI units, angles in rad; base frame with e_z up (gravity along −e_z by default).
//
// Geometry. Motor i (i = 1..4, index i−1 here) sits at P_i with the horizontal direction
// e1_i = (cos α_i, sin α_i, 0); its arm of length l_i ends at the elbow
//   B_i = P_i + l_i (cos q_i e1_i − sin q_i e_z)          (q > 0: arm below the motor plane)
// and turns about u_i = e_z × e1_i (∂B_i/∂q_i = u_i × p_i, p_i = B_i − P_i). A parallelogram
// forearm of length L_i joins B_i to the nacelle point A_i. The nacelle: a central bar of half
// length d turns by θ about the vertical through D = (x, y, z); its ends are
//   C_1 = D − d (cos θ, sin θ, 0),   C_2 = D + d (cos θ, sin θ, 0),
// and two lateral bars hang on vertical pivots at C_1, C_2 and only translate:
//   A_i = C_{j(i)} + a_i,   j = 1 for arms 1 and 4, j = 2 for arms 2 and 3, a_i constant (3).
// The pose X = (x, y, z, θ) (4); the gripper turns by r = 4θ (4:1 gears on the nacelle pivot).
//
// Inverse kinematics (closed form per arm). With w = A_i − P_i the rod constraint ‖B_i − A_i‖ = L_i
// reads  M cos q + N sin q = G,  M = 2 l (w·e1), N = −2 l (w·e_z), G = ‖w‖² + l² − L².
//   robust form:   q = atan2(N, M) + s acos(G / √(M² + N²)),   s = branch ∈ {+1, −1}
//   half-angle:    (G + M) t² − 2 N t + (G − M) = 0,  t = tan(q/2)   (singular at G + M = 0)
// Both need |G| ≤ √(M² + N²) (else the pose is outside the workspace). Branch s means
// s (M sin q − N cos q) ≥ 0 for both forms.
//
// Velocity model. Differentiating the rod constraints: J_x Ẋ = J_q q̇ with, for v_i = B_i − A_i,
// n_j = C_j − D:  row i of J_x = [v_iᵀ, (n_j × v_i)·e_z] (4 × 4), J_q = diag((p_i × v_i)·u_i);
// J = J_x⁻¹ J_q (Ẋ = J q̇). Acceleration: J_x Ẍ = J_q q̈ − c with
//   c_i = (v_i·p_i) q̇_i² − (v_i·n_j) θ̇² − ‖Ḃ_i − Ȧ_i‖²   (the convective terms, m²/s²).
//
// Dynamics (rigid, virtual work). Arm i: inertia I_arm about its motor axis (rotor included), mass
// m_arm with its centre at arm_com·l_i along the arm; each forearm's mass m_fa is split half to its
// elbow, half to the nacelle; the nacelle translates with m_n = nacelle_mass + 2 m_fa (four halves)
// and its central bar turns with inertia I_θ. With Ia = diag(I_arm + m_fa l_i²/2) (4 × 4) and
// M_X = diag(m_n, m_n, m_n, I_θ):
//   τ = Ia q̈ + g_q(q) + Jᵀ (M_X Ẍ + g_X),   Ẍ = J q̈ + J_x⁻¹(−c)
//   g_q,i = −(m_arm arm_com + m_fa/2) gravity·∂B_i/∂q_i,   g_X = (−m_n gravity, 0)
//   V = −Σ_i (m_arm arm_com + m_fa/2) gravity·(B_i − P_i) − m_n gravity·D,
//   T = ½ q̇ᵀ Ia q̇ + ½ Ẋᵀ M_X Ẋ,   dE/dt = τᵀ q̇.
// Forward dynamics: (Ia + Jᵀ M_X J) q̈ = τ − g_q − Jᵀ(M_X J_x⁻¹(−c) + g_X); the state is (q, q̇)
// and X follows from q by the forward kinematics (Newton, warm-started).
//
// Model/Data split: H4Model holds constants; H4Data is a fixed-size workspace (no allocation).
#include <Eigen/Core>
#include <array>
#include <string>

namespace flexplan {

using H4Vector = Eigen::Matrix<double, 4, 1>;
using H4Matrix = Eigen::Matrix<double, 4, 4>;

struct H4Params {
  std::array<Eigen::Vector3d, 4> motor_position{};  ///< P_i, m
  std::array<double, 4> motor_angle{};              ///< α_i, rad
  std::array<double, 4> arm_length{};               ///< l_i, m (> 0)
  std::array<double, 4> forearm_length{};           ///< L_i, m (> 0)
  double half_spacing = 0.05;                       ///< d, m (> 0): |C_j − D|
  double bar_offset = 0.12;  ///< h, m (> 0): a_1 = (−h,0,0), a_2 = (h,0,0), a_3 = a_4 = (0,h,0)
  std::array<int, 4> branch{1, 1, 1, 1};  ///< s_i ∈ {+1, −1}
  double arm_inertia = 0.01;      ///< I_arm, kg m² (>= 0) about the motor axis, rotor included
  double arm_mass = 0.3;          ///< m_arm, kg (>= 0)
  double arm_com = 0.5;           ///< centre of the arm mass as a fraction of l (0..1)
  double forearm_mass = 0.1;      ///< m_fa, kg (>= 0) per forearm (both rods)
  double nacelle_mass = 0.5;      ///< kg (>= 0), gripper included
  double nacelle_inertia = 1e-3;  ///< I_θ, kg m² (> 0) of the central bar about its pivot
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< m/s²

  /// The lateral-bar offset a_i (3) of arm i.
  Eigen::Vector3d barOffset(int i) const;
  /// Throws std::invalid_argument naming the field, expected vs actual ("h4: arm_length[2] ...").
  void validate() const;
  bool armInertiaZero() const;  ///< no arm inertia at all (I_arm = m_fa = 0)
  /// R-H4, the project's reconstructed geometry (the paper's dimensions are not known):
  /// P = (∓0.15, 0, 0), (±0.05, 0.15, 0); α = (0, π, 3π/2, 3π/2); l = 0.30, L = 0.35; d = 0.05,
  /// h = 0.12; the branch of every arm with the elbow outside (s = −1).
  static H4Params reconstructed();
};

enum class H4Status { Ok, OutsideWorkspace, HalfAngleSingular, NotConverged, Singular };
const char* toString(H4Status status);

struct H4Data {
  H4Vector q = H4Vector::Zero();  ///< rad, last evaluated joints
  H4Vector X = H4Vector::Zero();  ///< last evaluated pose (m, m, m, rad)
  std::array<Eigen::Vector3d, 4> A{}, B{}, v{}, p{}, u{}, n{};
  H4Matrix Jx = H4Matrix::Zero(), Jq = H4Matrix::Zero(), J = H4Matrix::Zero();
  int fk_iterations = 0;
};

class H4Model {
 public:
  explicit H4Model(H4Params params);  ///< validates
  const H4Params& params() const { return p_; }

  /// Nacelle points A_i (3) of the pose X (4).
  Eigen::Vector3d nacellePoint(const H4Vector& X, int i) const;
  /// Elbow B_i (3) of joint angle q_i.
  Eigen::Vector3d elbow(double q_i, int i) const;
  /// M, N, G of arm i at pose X.
  Eigen::Vector3d ikCoefficients(const H4Vector& X, int i) const;

  /// Inverse kinematics, robust atan2 form, arms' branches: Ok or OutsideWorkspace.
  H4Status inverseKinematics(const H4Vector& X, H4Vector& q) const;
  /// Inverse kinematics by the half-angle quadratic: HalfAngleSingular at |G + M| < 1e-12.
  H4Status inverseKinematicsHalfAngle(const H4Vector& X, H4Vector& q) const;
  /// Forward kinematics by Newton on the rod constraints from X (in: guess, out: pose); Ok when
  /// max |‖B − A‖² − L²| < tolerance (m²), else NotConverged or Singular (|det J_x| tiny).
  H4Status forwardKinematics(const H4Vector& q, H4Vector& X, H4Data& data, double tolerance = 1e-14,
                             int max_iterations = 50) const;
  /// Fills data.A, B, v, p, u, n, Jx, Jq and J = Jx⁻¹Jq at a consistent (q, X).
  void jacobians(const H4Vector& q, const H4Vector& X, H4Data& data) const;
  /// Convective term c (4) of J_x Ẍ = J_q q̈ − c; needs jacobians() at (q, X) first.
  H4Vector convective(const H4Data& data, const H4Vector& qd, const H4Vector& Xd) const;

  /// Rod-length residuals ‖B_i − A_i‖ − L_i (m).
  H4Vector rodResiduals(const H4Vector& q, const H4Vector& X) const;

  /// Inverse dynamics τ (N m, 4) at (q, q̇, q̈) with X consistent with q.
  void inverseDynamics(const H4Vector& q, const H4Vector& X, const H4Vector& qd,
                       const H4Vector& qdd, H4Data& data, H4Vector& tau) const;
  /// Forward dynamics q̈ (4) under motor torques τ.
  void forwardDynamics(const H4Vector& q, const H4Vector& X, const H4Vector& qd,
                       const H4Vector& tau, H4Data& data, H4Vector& qdd) const;
  /// Kinetic + potential energy (J).
  double energy(const H4Vector& q, const H4Vector& X, const H4Vector& qd, H4Data& data) const;
  /// Motor-side diagonal inertia Ia (4) and the nacelle's M_X (4).
  H4Vector armInertia() const;
  H4Vector poseInertia() const;

 private:
  H4Params p_;
  std::array<Eigen::Vector3d, 4> e1_{}, u_{}, a_{};
  std::array<int, 4> side_{};  ///< 0 for C_1, 1 for C_2
  double lumped(int i) const;  ///< m_arm arm_com + m_fa / 2 (kg)
};

/// Singularity measures at a consistent (q, X): |det J_x|, |det J_q|, cond(J).
struct H4Singularity {
  double det_jx = 0.0, det_jq = 0.0, condition = 0.0;
};
H4Singularity singularityMeasures(const H4Data& data);

/// Redundant kinematic model: gripper angle r = 4θ (rad).
inline double gripperAngle(double theta) { return 4.0 * theta; }

/// Redundant-sensor correction. The extended error e = (Δq_1..Δq_4, Δθ) (5) of the model
/// M = [I_4; j] (5 × 4, j = row θ of J at the set-point) maps to the joint correction
///   Δq̂ = M⁺ e = Δq + jᵀ(Δθ − j Δq) / (1 + ‖j‖²)   (Sherman–Morrison; M⁺ = (MᵀM)⁻¹Mᵀ).
H4Vector redundantCorrection(const Eigen::Matrix<double, 1, 4>& j, const H4Vector& dq,
                             double dtheta);

}  // namespace flexplan
