#pragma once
// Differential two-wheeled mobile robot in the joint frame (Kardoš 2014, Lagrangian dynamics in
// the wheel frame).
//
// Generalized coordinates are the two wheel angles q = (q1, q2): index 0 / wheel 1 = RIGHT,
// index 1 / wheel 2 = LEFT. The planar pose p = (x, y, θ) of the body centre C follows from
// integrating the non-holonomic kinematics; θ is the heading measured counter-clockwise from the
// world x axis. All SI units, angles in rad. The robot moves on a horizontal plane, the wheels
// roll without slipping, and the body's mass centre sits on the wheel axle midpoint (as in the
// paper): under these assumptions the kinetic energy does not depend on q or p, so the inertia
// matrix is constant and there are no Coriolis/centripetal terms.
//
// Sign conventions (consistent across every function below):
//   v_i = r q̇_i,  v_C = (v_1 + v_2)/2,  ω_C = θ̇ = (v_1 − v_2)/L.
//   Right wheel faster (q̇1 > q̇2)  ⇒  ω_C > 0  ⇒  the robot turns LEFT (counter-clockwise).
//   With the left normal n(θ) = (−sin θ, cos θ):  right wheel  l_1 = l_C − (L/2) n,
//                                                  left wheel   l_2 = l_C + (L/2) n.
//   Turning radius R = v_C/ω_C = (L/2)(q̇1+q̇2)/(q̇1−q̇2) is signed: R > 0 means the
//   instantaneous centre of rotation l_C + R n lies to the robot's left.
//
// The layer knows no solver and no integrator. Every function is const, allocation-free
// (fixed-size Eigen types) and states its contract.
#include <Eigen/Core>

namespace flexplan {

/// Physical parameters (Kardoš's nomenclature in brackets). validate() throws
/// std::invalid_argument naming the field, the expected range and the actual value.
struct DifferentialDriveParams {
  double body_mass = 0.0;         ///< [m_C] kg (> 0), everything except the two wheels
  double body_radius = 0.0;       ///< [r_C] m (>= 0), cylindrical body: J_C = ½ m_C r_C²
  double wheel_mass = 0.0;        ///< [m] kg per wheel (>= 0): J = ½ m r² about the axle
  double wheel_radius = 0.0;      ///< [r] m (> 0)
  double wheel_separation = 0.0;  ///< [L] m (> 0), distance between the wheel contact points
  double viscous_friction = 0.0;  ///< [b] N m s/rad per wheel (>= 0): τ_L ∋ b q̇_i
  double rolling_resistance = 0.0;  ///< [c] N m per wheel (>= 0): τ_L ∋ c sgn(q̇_i)
  /// [ε] rad/s (>= 0). ε > 0 replaces sgn(q̇) by tanh(q̇/ε) so gradient-based solvers see a
  /// C^∞ load; ε = 0 uses the exact sign (sgn(0) = 0, static friction is not modelled).
  double rolling_smoothing = 0.0;
  /// Kardoš's decoupled model for robust control: drop the inertial coupling J12 (the coupling
  /// torque J12 q̈_j is then meant to be covered by a robust controller's bounded disturbance).
  /// Changes the model, not the robot.
  bool decoupled = false;

  void validate() const;

  /// ROBOTIS TurtleBot3 Burger (published: r = 0.033 m, L = 0.160 m, total mass ≈ 1 kg).
  /// Mass split from the ROBOTIS turtlebot3_description URDF: each wheel link 0.0285 kg,
  /// the rest (chassis, boards, battery, motors' stators, LiDAR, caster) in the body:
  /// m_C = 1.000 − 2·0.0285 = 0.943 kg. The URDF chassis yaw inertia 2.0e-3 kg m² for 0.826 kg
  /// corresponds to an equivalent cylinder radius 0.070 m, which is also half the 0.140 m
  /// footprint, so r_C = 0.070 m (J_C = 2.31e-3 kg m², LiDAR included).
  /// Loads are assumed, not measured: c = 3e-3 N m ≈ rolling-resistance coefficient 0.02 ×
  /// (1 kg · 9.81 m/s² / 2 wheels) × r; b = 5e-4 N m s/rad gives a viscous torque at full speed
  /// (6.67 rad/s) of the same order as c. Smoothing ε = 0.05 rad/s (1.7 mm/s at the tyre),
  /// because the framework's solvers are gradient based; set 0 for the exact sign.
  static DifferentialDriveParams turtlebot3Burger();
};

/// Actuator and speed limits for planners (the dynamics functions never clip).
/// Torques are per wheel at the wheel axle; speeds are magnitudes.
struct DifferentialDriveLimits {
  double stall_torque = 0.0;       ///< N m, peak (short bursts)
  double continuous_torque = 0.0;  ///< N m, sustained without overheating the motor
  /// N m, largest torque the tyre can transmit without slipping (μ N r); the rolling-without-
  /// slip model is only valid below it.
  double traction_torque = 0.0;
  double max_wheel_speed = 0.0;    ///< rad/s, |q̇_i|
  double max_linear_speed = 0.0;   ///< m/s, |v_C|
  double max_angular_speed = 0.0;  ///< rad/s, |ω_C|

  void validate() const;  ///< all fields finite and > 0, stall >= continuous

  /// Dynamixel XL430-W250-T on the Burger's 11.1 V battery: stall 1.4 N m (datasheet: 1.0 at
  /// 9 V, 1.5 at 12 V); continuous 0.4 N m (≈ 30 % of stall, a usual thermal rating).
  /// Traction: the drive wheels carry ≈ 63 % of the weight (the caster 8.1 cm behind the axle,
  /// the mass centre ≈ 3 cm behind), i.e. ≈ 3.1 N each; μ ≈ 0.6 rubber on floor gives
  /// 0.6 · 3.1 N · 0.033 m ≈ 0.06 N m — in practice the binding limit.
  /// Speeds: published 0.22 m/s → 0.22/0.033 = 6.67 rad/s per wheel; published 2.84 rad/s
  /// yaw rate (note: spinning in place at 6.67 rad/s reaches only 2r·6.67/L = 2.75 rad/s, so the
  /// wheel speed limit is the binding one).
  static DifferentialDriveLimits turtlebot3Burger();
};

enum class DifferentialDriveWheel : int { Right = 0, Left = 1 };  ///< index into q, q̇, τ

/// Constant model built from validated parameters (Pinocchio style: build once, query often).
class DifferentialDriveModel {
 public:
  using Vector2 = Eigen::Vector2d;          ///< wheel-space vector (right, left)
  using Matrix2 = Eigen::Matrix2d;
  using Pose = Eigen::Vector3d;             ///< (x, y, θ)
  using Matrix3 = Eigen::Matrix3d;
  using Matrix32 = Eigen::Matrix<double, 3, 2>;

  /// Validates params (throws std::invalid_argument) and precomputes J and J⁻¹.
  explicit DifferentialDriveModel(const DifferentialDriveParams& params);

  const DifferentialDriveParams& params() const { return params_; }

  // ---- inertia --------------------------------------------------------------------------
  /// J (2×2, symmetric positive definite):
  ///   J11 = J22 = m_C r²/4 + m r² + J_C r²/L² + J,  J12 = J21 = m_C r²/4 − J_C r²/L²
  /// (J12 = 0 when params().decoupled).
  const Matrix2& inertia() const { return inertia_; }
  const Matrix2& inverseInertia() const { return inverse_inertia_; }  ///< J⁻¹ (2×2)
  double bodyYawInertia() const;  ///< J_C = ½ m_C r_C², kg m²
  double wheelSpinInertia() const;  ///< J = ½ m r², kg m² (each wheel about its axle)

  // ---- loads -----------------------------------------------------------------------------
  /// τ_L,i = b q̇_i + c s(q̇_i), s = tanh(q̇_i/ε) if ε > 0 else sgn(q̇_i). qd: 2 → 2, N m.
  Vector2 loadTorque(const Vector2& qd) const;
  /// ∂τ_L/∂q̇ (2×2, diagonal): b + (c/ε) sech²(q̇_i/ε); for ε = 0 just b (the sign's jump at
  /// q̇_i = 0 has no classical derivative and is ignored).
  Matrix2 loadTorqueJacobian(const Vector2& qd) const;

  // ---- dynamics: J q̈ = τ − τ_L(q̇) ------------------------------------------------------
  /// q̈ = J⁻¹ (τ − τ_L(q̇)). qd, tau: 2 → qdd: 2 (rad/s²).
  Vector2 forwardDynamics(const Vector2& qd, const Vector2& tau) const;
  /// ∂q̈/∂q̇ = −J⁻¹ ∂τ_L/∂q̇ (2×2). (∂q̈/∂τ = J⁻¹ = inverseInertia(); q̈ does not depend on q.)
  Matrix2 forwardDynamicsVelocityJacobian(const Vector2& qd) const;
  /// τ = J q̈ + τ_L(q̇). qd, qdd: 2 → tau: 2 (N m).
  Vector2 inverseDynamics(const Vector2& qd, const Vector2& qdd) const;
  /// E = ½ q̇ᵀ J q̇ of the model in use (J). With the coupled model this is the physical kinetic
  /// energy; in decoupled mode it differs from it by J12 q̇1 q̇2 but is still the energy whose
  /// balance τᵀq̇ = dE/dt + τ_Lᵀq̇ the decoupled dynamics satisfy.
  double kineticEnergy(const Vector2& qd) const;

  // ---- kinematics ------------------------------------------------------------------------
  /// (v_C, ω_C) = (r (q̇1+q̇2)/2, r (q̇1−q̇2)/L). qd: 2 → 2 (m/s, rad/s).
  Vector2 bodyVelocity(const Vector2& qd) const;
  /// ∂(v_C, ω_C)/∂q̇ (2×2, constant): [r/2 r/2; r/L −r/L].
  Matrix2 bodyVelocityJacobian() const;
  /// ṗ = (v_C cos θ, v_C sin θ, ω_C). pose: 3, qd: 2 → 3.
  Pose poseRate(const Pose& pose, const Vector2& qd) const;
  /// ∂ṗ/∂p (3×3): only column θ is non-zero: (−v_C sin θ, v_C cos θ, 0).
  Matrix3 poseRateJacobianPose(const Pose& pose, const Vector2& qd) const;
  /// ∂ṗ/∂q̇ (3×2): [r/2 cos θ, r/2 cos θ; r/2 sin θ, r/2 sin θ; r/L, −r/L]; independent of q̇.
  Matrix32 poseRateJacobianWheelRates(const Pose& pose) const;
  /// Contact point of a wheel in the plane: l_C ∓ (L/2)(−sin θ, cos θ), − for Right, + for Left.
  Vector2 wheelPosition(const Pose& pose, DifferentialDriveWheel wheel) const;
  /// Signed instantaneous turning radius R = (L/2)(q̇1+q̇2)/(q̇1−q̇2), m (R > 0: centre on the
  /// left). Returns +∞ when q̇1 == q̇2 (straight line or standstill); 0 when spinning in place.
  double turningRadius(const Vector2& qd) const;

 private:
  DifferentialDriveParams params_;
  Matrix2 inertia_;
  Matrix2 inverse_inertia_;
};

}  // namespace flexplan
