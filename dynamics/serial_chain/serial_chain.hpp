#pragma once
// Rigid spatial serial robot: n one-degree-of-freedom joints (revolute or prismatic) described by
// a Denavit–Hartenberg table, one rigid link per joint. All SI units, angles in rad.
//
// Frames. Frame 0 is the base; link i (1-based in the maths, index i−1 in every C++ vector) carries
// frame i, the frame produced by row i of the table:
//   standard DH (distal):   ^{i-1}T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)
//   modified DH (proximal): ^{i-1}T_i = Rx(α_i) Tx(a_i) Rz(θ_i) Tz(d_i)
// with (a_i, α_i, d_i, θ_i) row i's a, alpha, d, theta, and the joint variable q_i added to θ_i
// (revolute) or to d_i (prismatic). In the modified convention row i's a and alpha are what
// Craig's table calls a_{i-1}, α_{i-1}: each row holds the constants used by its own joint's
// transform, so row 1 holds Craig's a_0, α_0 (usually 0). Link i's centre of mass and inertia
// are expressed in its frame i (standard: on joint axis i+1; modified: on joint axis i).
// The tool point t is fixed in frame n.
//
// Equations of motion (no external wrench):
//   τ = M(q) q̈ + c(q, q̇) + g(q) + f(q̇)
//   M   n x n joint-space mass matrix, symmetric (positive definite when every joint moves mass)
//   c   Coriolis and centrifugal torques;  g = ∂V/∂q with V = −Σ m_i gravityᵀ r_ci
//   f_i = viscous_i q̇_i + coulomb_i s(q̇_i),   s(v) = tanh(v/ε) for ε = coulomb_smoothing > 0,
//         s(v) = sign(v) (sign(0) = 0) for ε = 0.
// The same friction law serves every function (inverse and forward dynamics alike), so that
// forward dynamics inverts inverse dynamics exactly; set coulomb_smoothing = 0 for the exact
// sign. Static friction (stiction) is not modelled.
//
// Model/Data split: SerialChainModel holds the constants; SerialChainData is a workspace made once
// from a model and reused: no function below allocates (unless it throws). One Data per thread.
// Vector arguments: q, qd, qdd, tau have n entries; results go into caller-sized Eigen::Ref
// outputs. Size mismatches throw std::invalid_argument naming the argument, expected vs actual.
#include <array>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace flexplan {

struct SerialJointParams {
  enum class Type { Revolute, Prismatic };
  Type type = Type::Revolute;
  double a = 0.0;      ///< m, DH link length (modified convention: a_{i-1})
  double alpha = 0.0;  ///< rad, DH link twist (modified convention: α_{i-1})
  double d = 0.0;      ///< m, DH link offset; q adds to it for a prismatic joint
  double theta = 0.0;  ///< rad, DH joint angle offset; q adds to it for a revolute joint
  double mass = 0.0;   ///< kg (>= 0)
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< m, centre of mass in link frame i
  /// kg m², (ixx, iyy, izz, ixy, ixz, iyz) about the centre of mass, link frame axes. The
  /// products are the tensor's off-diagonal entries (no minus sign):
  ///   I = [ixx ixy ixz; ixy iyy iyz; ixz iyz izz],  positive semidefinite.
  std::array<double, 6> inertia{};
  double viscous = 0.0;  ///< N m s/rad or N s/m (>= 0)
  double coulomb = 0.0;  ///< N m or N (>= 0)
};

struct SerialChainParams {
  /// Standard = Craig's distal convention (classic DH), Modified = Craig's proximal one.
  enum class Convention { Standard, Modified };
  Convention convention = Convention::Standard;
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};                 ///< m/s², in the base frame
  std::vector<SerialJointParams> joints;                    ///< n >= 1, from the base outwards
  Eigen::Vector3d tool_position = Eigen::Vector3d::Zero();  ///< m, tool point t in frame n
  /// ε, rad/s or m/s (>= 0): velocity scale of the smooth Coulomb sign tanh(q̇/ε); 0 = exact sign.
  double coulomb_smoothing = 1e-3;

  int jointCount() const { return static_cast<int>(joints.size()); }
  /// Throws std::invalid_argument naming the field, e.g.
  /// "serial chain: joints[2].mass must be a finite number >= 0, got -1".
  void validate() const;

  /// PUMA 560, standard DH geometry and link mass properties after Armstrong, Khatib & Burdick
  /// (1986) as tabulated in Corke's Robotics Toolbox: masses 0 (link 1, only its Iyy = 0.35
  /// kg m² matters), 17.4, 4.8, 0.82, 0.34, 0.09 kg. Motor inertia and friction are left out
  /// (the published values are motor-side and direction dependent); tool point at the flange.
  static SerialChainParams puma560();
};

/// Constants of joint i and link i, precomputed from the table; vectors in link frame i.
struct SerialLinkConstants {
  SerialJointParams::Type type = SerialJointParams::Type::Revolute;
  double a = 0.0, cos_alpha = 1.0, sin_alpha = 0.0, d = 0.0, theta = 0.0;
  /// Joint motion subspace S_i = (ω, v): the link's angular velocity and the velocity of the
  /// body point at frame i's origin per unit q̇_i. Constant in frame i in both conventions.
  Eigen::Vector3d axis_angular = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_linear = Eigen::Vector3d::Zero();
  double mass = 0.0;                                         ///< m
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();    ///< h = m c
  Eigen::Matrix3d inertia_origin = Eigen::Matrix3d::Zero();  ///< I_O = I_c − m [c]ײ
  double viscous = 0.0, coulomb = 0.0;
};

class SerialChainModel {
 public:
  /// Validates params (std::invalid_argument naming the field) and precomputes the constants.
  explicit SerialChainModel(SerialChainParams params);

  const SerialChainParams& params() const { return params_; }
  int joints() const { return static_cast<int>(links_.size()); }
  const SerialLinkConstants& link(int i) const { return links_[static_cast<std::size_t>(i)]; }

 private:
  SerialChainParams params_;
  std::vector<SerialLinkConstants> links_;
};

/// State of link i in the last evaluation. Spatial quantities are in link frame i and refer to
/// its origin: velocity (ω, v_O), spatial acceleration (ω̇, v̇_O) with v̇_O the rate of the
/// velocity field at the fixed point O (not the classical acceleration of a body point).
struct SerialLinkState {
  Eigen::Matrix3d rotation_from_parent = Eigen::Matrix3d::Identity();  ///< ^{i-1}R_i
  Eigen::Vector3d origin_in_parent = Eigen::Vector3d::Zero();          ///< ^{i-1}p_i
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< ^0R_i (kinematics functions)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();        ///< ^0p_i (kinematics functions)
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();
  /// Wrench that link i−1 exerts on link i through joint i: moment about O_i and force.
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  /// Composite rigid body of links i..n (mass, first moment, inertia about O_i), mass matrix only.
  double composite_mass = 0.0;
  Eigen::Vector3d composite_first_moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d composite_inertia = Eigen::Matrix3d::Zero();
};

/// Workspace for one thread, sized once from a model.
struct SerialChainData {
  explicit SerialChainData(const SerialChainModel& model);
  int joints() const { return static_cast<int>(links.size()); }

  std::vector<SerialLinkState> links;  ///< n
  /// Tool pose after forwardKinematics, toolJacobian or toolAccelerationBias: ^0t and ^0R_n.
  Eigen::Vector3d tool_position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d tool_rotation = Eigen::Matrix3d::Identity();
  Eigen::MatrixXd mass_matrix;  ///< n x n, M(q) of the last forwardDynamics
  Eigen::VectorXd bias;         ///< n, c + g + f of the last forwardDynamics
  Eigen::VectorXd zero;         ///< n zeros
  Eigen::LDLT<Eigen::MatrixXd> mass_ldlt;
};

/// Link frames ^0T_i (data.links[i].rotation/origin, i = 0..n−1) and the tool pose
/// (data.tool_position, data.tool_rotation = ^0R_n) at q (n).
void forwardKinematics(const SerialChainModel& model, SerialChainData& data,
                       const Eigen::Ref<const Eigen::VectorXd>& q);

/// Geometric Jacobian of the tool point at q (n), into jacobian (6 x n):
/// [ṫ; ω_n] = J q̇ with rows 0–2 the tool point's linear velocity and rows 3–5 the last link's
/// angular velocity, both in the base frame. Also leaves the forwardKinematics results in data.
void toolJacobian(const SerialChainModel& model, SerialChainData& data,
                  const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> jacobian);

/// J̇(q, q̇) q̇ (6): the tool point's linear acceleration (0–2) and the last link's angular
/// acceleration (3–5) in the base frame when q̈ = 0, so that [ẗ; ω̇_n] = J q̈ + J̇ q̇.
/// Also leaves the forwardKinematics results in data.
Eigen::Matrix<double, 6, 1> toolAccelerationBias(const SerialChainModel& model,
                                                 SerialChainData& data,
                                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                                 const Eigen::Ref<const Eigen::VectorXd>& qd);

/// Recursive Newton–Euler: tau = M(q) q̈ + c(q, q̇) + g(q) + f(q̇) (all n). Gravity enters as the
/// base acceleration −gravity.
void inverseDynamics(const SerialChainModel& model, SerialChainData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> tau);

/// The inertial part alone: tau = M(q) q̈ + c(q, q̇) (n), gravity and friction off.
void inertialTorque(const SerialChainModel& model, SerialChainData& data,
                    const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                    const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> tau);

/// Gravity torque g(q) = ∂V/∂q (n).
void gravityTorque(const SerialChainModel& model, SerialChainData& data,
                   const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> tau);

/// Joint friction f(q̇) (n), the law of the header comment.
void frictionTorque(const SerialChainModel& model, const Eigen::Ref<const Eigen::VectorXd>& qd,
                    Eigen::Ref<Eigen::VectorXd> tau);

/// Mass matrix M(q) (n x n, both triangles written) by the composite-rigid-body algorithm.
void massMatrix(const SerialChainModel& model, SerialChainData& data,
                const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> mass);

/// Forward dynamics q̈ = M(q)⁻¹ (τ − c(q, q̇) − g(q) − f(q̇)) (all n), by LDLT of M into
/// data.mass_ldlt. Requires M(q) positive definite (every joint must move some mass or inertia);
/// throws std::runtime_error naming the matrix otherwise.
void forwardDynamics(const SerialChainModel& model, SerialChainData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& tau, Eigen::Ref<Eigen::VectorXd> qdd);

/// Kinetic energy T = ½ q̇ᵀ M(q) q̇ (q, q̇: n), J.
double kineticEnergy(const SerialChainModel& model, SerialChainData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd);

/// Gravitational potential energy V = −Σ m_i gravityᵀ r_ci (q: n), J, zero at the base origin.
/// Also leaves the forwardKinematics results in data.
double potentialEnergy(const SerialChainModel& model, SerialChainData& data,
                       const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace flexplan
