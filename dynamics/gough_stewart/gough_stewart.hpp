#pragma once
// Gough–Stewart hexapod (6-UPS): six struts of variable length between base points A_j and
// platform points B_j, each a universal (cardan) joint at A_j, a prismatic actuator, and a
// spherical joint at B_j. 19 rigid bodies: the platform E and, per strut j = 1..6 (index j−1 in
// C++), a cardan ring (body 1), a stator (body 2) and a slider (body 3). All SI units, angles rad.
//
// Platform. Pose: position r_E (3, m, base frame) and rotation R_E (3x3, platform axes in base
// coordinates). Twist θ̇ = (v_E, ω_E) (6): velocity of the platform origin and angular velocity,
// both in the BASE frame; twist rate θ̈ = (a_E, ω̇_E) (6), their time derivatives (not Euler
// angle rates). Platform points ^E b_j are fixed in the platform frame.
//
// Strut kinematics. Leg frame j: origin A_j, axes R_Lj = Rz(φ_j) (x radial, y tangential for the
// usual φ_j = angle of A_j; all φ_j = 0 gives one global frame). In it the strut vector
//   r_j = R_Ljᵀ (r_E + R_E ^E b_j − A_j) = (x, y, z)
// gives the joint coordinates q_j = (α_j, β_j, l_j):
//   l = √(x² + y² + z²),  α = atan2(x, z),  β = atan2(y, √(x² + z²)),
// so that the strut axis is u = (sin α cos β, sin β, cos α cos β) (leg frame). The cardan ring
// turns by α about the leg y axis z₁; the stator turns by β about z₂ = −e_α; the slider slides by
// l along u. Modified DH (Craig), ^{i−1}T_i = Rx(α_i) Tx(a_i) Rz(θ_i) Tz(d_i), from the leg frame:
//   ring:   d = 0, θ = α + π/2, a = 0, α_MDH = −π/2
//   stator: d = 0, θ = β + π/2, a = 0, α_MDH = −π/2
//   slider: d = l, θ = 0,       a = 0, α_MDH = −π/2
// Frame 3's origin is B_j and z₃ = y₂ = u. With e_α = (cos α, 0, −sin α), e_β = (−sin α sin β,
// cos β, −cos α sin β) (leg frame), (e_α, e_β, u) is right-handed orthonormal and the body axes are
//   R₁ = [(−sin α, 0, −cos α), −e_α, e_y],  R₂ = [−e_β, u, −e_α],  R₃ = [−e_β, e_α, u].
// Joint rates: q̇_j = Φ_j θ̇ with Φ_j (3x6) rows [w_kᵀ, (R_E ^E b_j × w_k)ᵀ] for w = e_α/(l cos β),
// e_β/l, u (base frame). The l rows form the inverse Jacobian J⁻¹ = ∂l̇/∂θ̇ (6x6), row j
// [u_jᵀ, (R_E ^E b_j × u_j)ᵀ]; l̈ = J⁻¹ θ̈ + J̇⁻¹ θ̇.
//
// Inverse dynamics by virtual power (Jourdain): δθ̇ᵀ τ = δl̇ᵀ Q_a for all virtual twists, so
//   (J⁻¹)ᵀ Q_a = τ = τ_E + Σ_j Φ_jᵀ (Q_j + Q_f,j),
// with τ_E the platform's Newton–Euler wrench (force, moment about its origin, base frame), Q_j
// (3) the ring + stator + slider Newton–Euler forces projected on (α̇_j, β̇_j, l̇_j), and gravity
// entering every body as the base acceleration −g. Body i's constants, in its own frame i and
// about its frame origin: mass m, first moment s = m c, inertia I_O = I_c − m [c]ײ.
// Friction per strut joint: Q_f = r1 sgn_ε(q̇) + r2 q̇ with dry r1 and viscous r2 on l_j and dry
// only on α_j, β_j (the smooth sign sgn_ε(v) = tanh(v/ε) for ε = coulomb_smoothing > 0, the exact
// sign (sgn 0 = 0) for ε = 0). The dissipated power is P_f = Σ_j Q_f,jᵀ q̇_j ≥ 0.
// Q_a is split exactly as Q_a = inertial (g = 0, no friction) + gravity (rest, g) + friction.
//
// Parameter-linear form: Q_a = Jᵀ (H p_rb + F p_f) with H (6 x 10) the platform-space regressor
// of the 10 base parameters below and F = Σ_j Φ_jᵀ D_f,j (6 x 14) the friction regressor.
// Base parameters (regrouped; legs identical; per-body inertia diagonal in its MDH frame; the
// ring's first moment zero off its axis, the stator's along y₂, the slider's along z₃; the
// platform's products of inertia and first moment s_xE, s_yE zero; Σ_j b_j (x, y) = 0 and
// Σ_j b_xj b_yj = Σ_j b_xj b_zj = Σ_j b_yj b_zj = 0 with b_j = ^E b_j) — then the reduction is
// exact:
//   p1 = Izz1 + Iyy2 + Izz3      p2 = Ixx2 + Ixx3 − Iyy2 − Izz3   p3 = Izz2 + Iyy3
//   p4 = s_y2                    p5 = s_z3
//   p6 = IxxE + m3 Σ(b_y² + b_z²)  p7 = IyyE + m3 Σ(b_x² + b_z²)  p8 = IzzE + m3 Σ(b_x² + b_y²)
//   p9 = s_zE + m3 Σ b_z          p10 = mE + 6 m3
// (inertias about the frame origins). baseParameterAssumptions() says which one fails, if any.
// Friction parameters p_f (14): dry r1 on l_1..l_6, viscous r2 on l_1..l_6, one dry value for
// all α_j, one for all β_j (exact when those are the same on every leg).
// The full regressor (6 x 190) has the 10 standard parameters of every body:
// platform first, then per leg ring, stator, slider; each [Ixx Ixy Ixz Iyy Iyz Izz sx sy sz m].
//
// Forward dynamics: τ = M(pose) θ̈ + b(pose, θ̇) with M (6x6, platform space) and b (gravity,
// velocity terms and friction) both evaluated from the same inverse dynamics, so forward
// dynamics inverts inverse dynamics exactly: θ̈ = M⁻¹((J⁻¹)ᵀ Q_a − b).
//
// Model/Data split: GoughStewartModel holds constants; GoughStewartData is a workspace (fixed
// sizes) made once per thread. No function below allocates.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <array>
#include <string>

namespace flexplan {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

inline constexpr int kGoughStewartLegs = 6;
inline constexpr int kGoughStewartBaseParameters = 10;
inline constexpr int kGoughStewartFrictionParameters = 14;
inline constexpr int kGoughStewartBodies = 19;
inline constexpr int kGoughStewartFullParameters = 10 * kGoughStewartBodies;  // 190

/// One rigid body: mass, centre of mass and inertia about the centre of mass in the body's frame.
struct GoughStewartBodyParams {
  double mass = 0.0;                              ///< kg (>= 0)
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< m, centre of mass in the body frame
  /// kg m², (ixx, iyy, izz, ixy, ixz, iyz) about the centre of mass, body axes (tensor entries).
  std::array<double, 6> inertia{};
};

struct GoughStewartStrutFriction {
  double length_dry = 0.0;      ///< N, r1 on l_j (>= 0)
  double length_viscous = 0.0;  ///< N s/m, r2 on l_j (>= 0)
  double alpha_dry = 0.0;       ///< N m, r1 on α_j (>= 0)
  double beta_dry = 0.0;        ///< N m, r1 on β_j (>= 0)
};

struct GoughStewartLegParams {
  Eigen::Vector3d base_point = Eigen::Vector3d::Zero();      ///< A_j, m, base frame
  Eigen::Vector3d platform_point = Eigen::Vector3d::Zero();  ///< ^E b_j, m, platform frame
  double frame_angle = 0.0;  ///< φ_j, rad: leg frame Rz(φ_j) (U-joint's first axis = its y)
  GoughStewartBodyParams ring;    ///< frame 1
  GoughStewartBodyParams stator;  ///< frame 2 (strut axis = y₂)
  GoughStewartBodyParams slider;  ///< frame 3 (origin B_j, strut axis = z₃)
  GoughStewartStrutFriction friction;
};

struct GoughStewartParams {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< m/s², base frame
  GoughStewartBodyParams platform;                ///< platform frame E
  std::array<GoughStewartLegParams, kGoughStewartLegs> legs;
  /// ε, m/s and rad/s (>= 0): the smooth dry-friction sign tanh(q̇/ε); 0 = exact sign.
  double coulomb_smoothing = 1e-3;

  /// Throws std::invalid_argument naming the field, e.g.
  /// "gough_stewart: legs[2].slider.mass must be a finite number >= 0, got -1".
  void validate() const;

  /// The 6-6 hexapod of the seed's structure with a reconstructed geometry and mass data
  /// (plausible values, not published ones): A_j = 0.40 (cos φ, sin φ, 0), φ = −15, 15, 105, 135,
  /// 225, 255°; b_j = 0.20 (cos ψ, sin ψ, 0), ψ = −45, 45, 75, 165, 195, 285°; leg frames Rz(φ_j);
  /// platform 4 kg; ring 0.5 kg (0.002 kg m² about each axis); stator 6 kg, COM 0.15 m from A_j,
  /// 0.04/0.005 kg m² transverse/axial; slider 1.5 kg, COM 0.20 m below B_j, 0.02/0.001 kg m²;
  /// friction 20 N + 60 N s/m on l_j, 0.5 N m on α_j, β_j; g = 9.81 m/s².
  static GoughStewartParams palidaReconstruction();
};

/// Body constants about the frame origin, in the body frame.
struct GoughStewartBodyConstants {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();    ///< s = m c
  Eigen::Matrix3d inertia_origin = Eigen::Matrix3d::Zero();  ///< I_O = I_c − m [c]ײ
  Eigen::Matrix<double, 10, 1> standard;  ///< [Ixx Ixy Ixz Iyy Iyz Izz sx sy sz m] of I_O, s
};

struct GoughStewartLegConstants {
  Eigen::Vector3d base_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d platform_point = Eigen::Vector3d::Zero();
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();  ///< R_Lj = Rz(φ_j)
  std::array<GoughStewartBodyConstants, 3> bodies;           ///< ring, stator, slider
  GoughStewartStrutFriction friction;
};

class GoughStewartModel {
 public:
  /// Validates params (std::invalid_argument naming the field) and precomputes the constants.
  explicit GoughStewartModel(GoughStewartParams params);
  const GoughStewartParams& params() const { return params_; }
  const GoughStewartLegConstants& leg(int j) const { return legs_[static_cast<std::size_t>(j)]; }
  const GoughStewartBodyConstants& platform() const { return platform_; }

 private:
  GoughStewartParams params_;
  GoughStewartBodyConstants platform_;
  std::array<GoughStewartLegConstants, kGoughStewartLegs> legs_;
};

/// Per-strut results of the last evaluation; vectors in the base frame.
struct GoughStewartLegState {
  Eigen::Vector3d platform_point = Eigen::Vector3d::Zero();  ///< R_E ^E b_j
  Eigen::Vector3d strut = Eigen::Vector3d::Zero();           ///< B_j − A_j
  Eigen::Vector3d local = Eigen::Vector3d::Zero();           ///< (x, y, z) in the leg frame
  Eigen::Vector3d q = Eigen::Vector3d::Zero();               ///< (α, β, l)
  Eigen::Vector3d u = Eigen::Vector3d::UnitZ();              ///< strut axis
  Eigen::Vector3d e_alpha = Eigen::Vector3d::UnitX(), e_beta = Eigen::Vector3d::UnitY();
  Eigen::Vector3d axis1 = Eigen::Vector3d::UnitY();             ///< z₁ (ring axis)
  Eigen::Matrix3d ring_rotation = Eigen::Matrix3d::Identity();  ///< R_L R₁ (base ← frame 1)
  Eigen::Matrix<double, 3, 6> rate_map = Eigen::Matrix<double, 3, 6>::Zero();  ///< Φ_j
  Eigen::Vector3d point_velocity = Eigen::Vector3d::Zero();                    ///< v_Bj
  Eigen::Vector3d point_acceleration = Eigen::Vector3d::Zero();  ///< a_Bj (kinematic, no g)
  Eigen::Vector3d qd = Eigen::Vector3d::Zero();                  ///< (α̇, β̇, l̇)
  Eigen::Vector3d qdd = Eigen::Vector3d::Zero();                 ///< (α̈, β̈, l̈)
  Eigen::Vector3d joint_force = Eigen::Vector3d::Zero();         ///< Q_j (rigid bodies of the leg)
  Eigen::Vector3d friction_force = Eigen::Vector3d::Zero();      ///< Q_f,j
};

struct GoughStewartData {
  explicit GoughStewartData(const GoughStewartModel& model);
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< r_E of the last kinematics
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< R_E of the last kinematics
  Vector6d twist = Vector6d::Zero();                       ///< θ̇ of the last evaluateRates
  Vector6d twist_rate = Vector6d::Zero();                  ///< θ̈ of the last evaluateRates
  std::array<GoughStewartLegState, kGoughStewartLegs> legs;
  Matrix6d inverse_jacobian = Matrix6d::Zero();       ///< J⁻¹
  Matrix6d inverse_jacobian_rate = Matrix6d::Zero();  ///< J̇⁻¹ (after evaluateRates)
  Eigen::PartialPivLU<Matrix6d> transpose_lu;  ///< LU of (J⁻¹)ᵀ (after evaluateKinematics)
  Eigen::PartialPivLU<Matrix6d> mass_lu;       ///< LU of M (after forwardDynamics)
  Vector6d wrench = Vector6d::Zero();          ///< τ of the last inverse dynamics
  Matrix6d mass_matrix = Matrix6d::Zero();     ///< M of the last massMatrix
};

/// Leg vectors and q_j, Φ_j, J⁻¹ and the LU of (J⁻¹)ᵀ at the pose (position 3, rotation 3x3).
/// Does not check for singularity: see conditionNumber() and forceTransform().
void evaluateKinematics(const GoughStewartModel& model, GoughStewartData& data,
                        const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation);
/// q̇_j, q̈_j, v_Bj, a_Bj and J̇⁻¹ for twist (6) and twist_rate (6); needs evaluateKinematics.
void evaluateRates(const GoughStewartModel& model, GoughStewartData& data, const Vector6d& twist,
                   const Vector6d& twist_rate);

/// 2-norm condition number of J⁻¹ (after evaluateKinematics); +inf when singular.
double conditionNumber(const GoughStewartData& data);

/// Base-frame transforms of MDH frames 1, 2, 3 of leg j at joint coordinates (α, β, l), from the
/// MDH table above (independent of evaluateKinematics; for checks and drawings).
std::array<Eigen::Isometry3d, 3> strutChainFrames(const GoughStewartModel& model, int leg,
                                                  const Eigen::Vector3d& joints);

/// Which parts of inverse dynamics to include.
struct GoughStewartForceTerms {
  bool inertial = true;  ///< accelerations and velocity terms
  bool gravity = true;
  bool friction = true;
};

/// Platform-space wrench τ (6) of the chosen terms, at the state of the last evaluateKinematics +
/// evaluateRates. Fills legs[j].joint_force / friction_force and data.wrench.
void platformWrench(const GoughStewartModel& model, GoughStewartData& data,
                    const GoughStewartForceTerms& terms, Eigen::Ref<Vector6d> wrench);

/// Actuator forces Q_a (6, N) = Jᵀ τ: evaluateKinematics + evaluateRates + platformWrench + solve.
void inverseDynamics(const GoughStewartModel& model, GoughStewartData& data,
                     const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     const Vector6d& twist, const Vector6d& twist_rate, Eigen::Ref<Vector6d> forces,
                     const GoughStewartForceTerms& terms = {});

/// Q_a and its exact split (all 6, N): total = inertial + gravity + friction.
struct GoughStewartForceSplit {
  Vector6d total = Vector6d::Zero(), inertial = Vector6d::Zero(), gravity = Vector6d::Zero(),
           friction = Vector6d::Zero();
};
GoughStewartForceSplit inverseDynamicsSplit(const GoughStewartModel& model, GoughStewartData& data,
                                       const Eigen::Vector3d& position,
                                       const Eigen::Matrix3d& rotation, const Vector6d& twist,
                                       const Vector6d& twist_rate);

/// Q = Jᵀ τ for a platform wrench τ (6), with the LU of the last evaluateKinematics.
Vector6d forceTransform(const GoughStewartData& data, const Vector6d& wrench);

/// Regressors at the state of the last evaluateKinematics + evaluateRates (platform space, and
/// the actuator-space versions Jᵀ H, Jᵀ F): Q_a = actuator_rigid p_rb + actuator_friction p_f.
struct GoughStewartRegressor {
  Eigen::Matrix<double, 6, kGoughStewartBaseParameters> rigid;
  Eigen::Matrix<double, 6, kGoughStewartFrictionParameters> friction;
  Eigen::Matrix<double, 6, kGoughStewartBaseParameters> actuator_rigid;
  Eigen::Matrix<double, 6, kGoughStewartFrictionParameters> actuator_friction;
};
void baseRegressor(const GoughStewartModel& model, GoughStewartData& data,
                   GoughStewartRegressor& regressor);
/// Full platform-space rigid-body regressor (6 x 190): τ_rb = H_full fullParameters(params).
void fullRegressor(const GoughStewartModel& model, GoughStewartData& data,
                   Eigen::Ref<Eigen::Matrix<double, 6, kGoughStewartFullParameters>> regressor);

Eigen::Matrix<double, kGoughStewartBaseParameters, 1> baseParameters(const GoughStewartModel& model);
Eigen::Matrix<double, kGoughStewartFrictionParameters, 1> frictionParameters(
    const GoughStewartModel& model);
Eigen::Matrix<double, kGoughStewartFullParameters, 1> fullParameters(const GoughStewartModel& model);
/// Empty when the base-parameter reduction is exact for the model (tolerance tol, relative to the
/// model's scale), else the first assumption that fails, e.g. "legs[3].stator differs from
/// legs[0]".
std::string baseParameterAssumptions(const GoughStewartModel& model, double tol = 1e-12);
/// Names of the base parameters ("Izz1+Iyy2+Izz3", ...) and friction parameters ("r1_l1", ...).
const std::array<const char*, kGoughStewartBaseParameters>& baseParameterNames();
const std::array<const char*, kGoughStewartFrictionParameters>& frictionParameterNames();

/// Platform-space mass matrix M (6x6, twist coordinates) at the pose; into data.mass_matrix.
void massMatrix(const GoughStewartModel& model, GoughStewartData& data,
                const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                Eigen::Ref<Matrix6d> mass);
/// θ̈ (6) from actuator forces (6) at the pose and twist: M⁻¹((J⁻¹)ᵀ Q_a − b). Returns false (and
/// leaves twist_rate untouched) when J⁻¹ or M is singular (no finite answer).
bool forwardDynamics(const GoughStewartModel& model, GoughStewartData& data,
                     const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     const Vector6d& twist, const Vector6d& forces,
                     Eigen::Ref<Vector6d> twist_rate);

/// Kinetic energy T (J) of all 19 bodies at the pose and twist.
double kineticEnergy(const GoughStewartModel& model, GoughStewartData& data,
                     const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     const Vector6d& twist);
/// Potential energy U = −gᵀ Σ (m_i r_Oi + R_i s_i) (J) of all bodies, zero at the base origin.
double potentialEnergy(const GoughStewartModel& model, GoughStewartData& data,
                       const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation);
/// Power P_f = Σ_j Q_f,jᵀ q̇_j (W) dissipated in the 18 strut joints at the pose and twist.
double frictionPower(const GoughStewartModel& model, GoughStewartData& data,
                     const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     const Vector6d& twist);

/// sgn_ε(v): tanh(v/ε) for ε > 0, the exact sign (0 at 0) for ε = 0.
double smoothSign(double v, double epsilon);

/// Forward kinematics: the pose coordinates s = (x, y, z, α, β, γ) (R = Rz(α)Ry(β)Rx(γ)) with
/// leg lengths l(s) = lengths (6, m), by Newton's method from a start pose.
enum class GoughStewartFkStatus { Converged, MaxIterations, Singular, InvalidInput };
const char* toString(GoughStewartFkStatus status);
struct GoughStewartFkOptions {
  int max_iterations = 50;   ///< > 0
  double tolerance = 1e-12;  ///< m, max |l_j(s) − lengths_j| (> 0)
  void validate() const;     ///< throws std::invalid_argument naming the field
};
struct GoughStewartFkResult {
  GoughStewartFkStatus status = GoughStewartFkStatus::InvalidInput;
  Vector6d pose = Vector6d::Zero();  ///< last iterate
  int iterations = 0;
  double residual = 0.0;  ///< max |l_j − lengths_j|, m
};
GoughStewartFkResult forwardKinematics(const GoughStewartModel& model, GoughStewartData& data,
                                  const Vector6d& lengths, const Vector6d& start,
                                  const GoughStewartFkOptions& options = {});
/// R = Rz(α) Ry(β) Rx(γ) from the last three pose coordinates.
Eigen::Matrix3d goughStewartRotation(const Vector6d& pose);

}  // namespace flexplan
