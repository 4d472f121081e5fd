#pragma once
// Computed-force control of the Gough–Stewart hexapod along a benchmark circle, simulated.
//
// Desired motion. The platform origin runs once (or `revolutions` times) around a circle of
// radius r (m) about `centre` (3, m, base frame) in a plane inclined by `inclination` i (rad):
// the base x–y plane turned by i about the base x axis, p(φ) = centre + r (cos φ e₁ + sin φ e₂)
// with e₁ = e_x, e₂ = (0, cos i, sin i), φ = s/r from 0 (as the problem files' path section).
// The orientation is constant, R_E = Rz(a) Ry(b) Rx(c) of `orientation` = (a, b, c). The arc length
// s(t) follows a rest-to-rest time law: the path speed rises from 0 to `peak_speed` (m/s) by the
// quintic smoothstep v(τ) = v̂ (10τ³ − 15τ⁴ + 6τ⁵), τ = t/T_r, over the ramp time T_r, stays at v̂,
// and falls back symmetrically; the total length is 2π r · revolutions (each ramp covers v̂ T_r /
// 2). Desired leg lengths l_d, l̇_d, l̈_d (6 each, m, m/s, m/s²) come from the controller's model by
// inverse kinematics.
//
// Controller (sample time T_s, zero-order hold). At t_k = k T_s it measures the plant's leg
// lengths l and rates l̇ (6 each) and commands, constant on [t_k, t_k + T_s),
//   Q = Q_ff(t_k) + K_p (l_d − l) + K_d (l̇_d − l̇)   (6, N; per leg, scalar gains)
// with Q_ff = 0 (joint_pd: PD on the leg lengths only), the rigid-body inverse dynamics of the
// controller's model along the desired motion (cfc_rigid: inertial + gravity), or rigid + friction
// (cfc_friction).
//
// Plant: the full 19-body model with friction (GoughStewartParams with masses/inertias scaled by
// `plant_mass_scale` and friction by `plant_friction_scale`, 1 = the controller's model),
// integrated by CVODES in platform coordinates y = (x, y, z, a, b, c, v_E, ω_E) (12): position
// (m), ZYX Euler angles R = Rz(a) Ry(b) Rx(c) (rad), and the twist (v_E, ω_E) in the base frame
// (m/s, rad/s), with (ȧ, ḃ, ċ) = E⁻¹ ω_E, E = [e_z, Rz(a) e_y, Rz(a) Ry(b) e_x]. The integrator
// restarts at every sample (the held force jumps there). The plant starts on the desired motion,
// at rest.
//
// Defaults: the problem files' benchmark circle (centre (0, 0, 0.6) m, r = 0.1 m, i = 30°), 1 m/s,
// 0.3 s ramps; K_p = 1e5 N/m, K_d = 1e3 N s/m (leg-space bandwidth ≈ 40 Hz for the ≈ 3 kg
// effective leg mass, well inside the 2 kHz sample rate).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "dynamics/gough_stewart/gough_stewart.hpp"
#include "integrators/cvodes_integrator.hpp"

namespace flexplan {

enum class GoughStewartController { JointPd, CfcRigid, CfcFriction };
/// "joint_pd", "cfc_rigid", "cfc_friction".
const char* toString(GoughStewartController controller);
/// The controller named `name`; throws std::invalid_argument listing the three names.
GoughStewartController goughStewartControllerFromString(const std::string& name);
/// {"joint_pd", "cfc_rigid", "cfc_friction"}.
const std::vector<std::string>& goughStewartControllerNames();

/// The benchmark circle and its time law (see the top of the file).
struct GoughStewartCircle {
  Eigen::Vector3d centre{0.0, 0.0, 0.60};   ///< m, base frame
  double radius = 0.10;                     ///< m (> 0)
  double inclination = 0.5235987755982988;  ///< rad, 30° (finite)
  double peak_speed = 1.0;                  ///< m/s (> 0)
  double ramp_time = 0.3;                   ///< s (> 0), each of the start and stop ramps
  double revolutions = 1.0;                 ///< (> 0); the cruise length must be >= 0
  double dwell = 0.05;                      ///< s (>= 0) at rest after the stop, to see settling
  Eigen::Vector3d orientation = Eigen::Vector3d::Zero();  ///< (a, b, c), rad, constant
  void validate() const;                    ///< throws std::invalid_argument naming the field
  double duration() const;                  ///< s, ramps + cruise + dwell
};

/// Desired platform state at time t: position (3), rotation, twist (6), twist rate (6).
struct GoughStewartDesired {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vector6d twist = Vector6d::Zero();
  Vector6d twist_rate = Vector6d::Zero();
};
GoughStewartDesired circleDesired(const GoughStewartCircle& circle, double t);

struct GoughStewartCfcOptions {
  GoughStewartController controller = GoughStewartController::CfcFriction;
  GoughStewartCircle circle;
  double sample_time = 5e-4;          ///< T_s, s (> 0)
  double kp = 1e5;                    ///< N/m (>= 0)
  double kd = 1e3;                    ///< N s/m (>= 0)
  double plant_mass_scale = 1.0;      ///< (> 0) masses, first moments, inertias of all bodies
  double plant_friction_scale = 1.0;  ///< (>= 0) all friction coefficients
  IntegratorOptions integrator{1e-8, 1e-11};  ///< per sample interval
  void validate() const;                      ///< throws std::invalid_argument naming the field
};

/// One row per sample t_k (k = 0..N, N T_s <= duration).
struct GoughStewartCfcResult {
  bool ok = true;
  std::string message;          ///< the integrator's message when !ok (the rows reached are kept)
  std::vector<double> t;        ///< s
  std::vector<Vector6d> pose;   ///< (x, y, z, a, b, c) of the plant
  std::vector<Vector6d> twist;  ///< (v_E, ω_E) of the plant
  std::vector<Vector6d> twist_rate;  ///< plant θ̈ at t_k⁺ (with the force held from t_k)
  std::vector<Vector6d> lengths;     ///< l (m), measured
  std::vector<Vector6d> errors;      ///< e = l_d − l (m)
  std::vector<Vector6d> forces;      ///< Q applied on [t_k, t_k + T_s) (N)
  std::vector<Vector6d> rigid;       ///< model rigid-body force along the desired motion (N)
  std::vector<Vector6d> friction;    ///< model friction force along the desired motion (N)
  double rms_error = 0.0;            ///< m, over all legs and samples
  double peak_error = 0.0;           ///< m, max |e_j|
  long integrator_steps = 0;
};

/// Simulates the closed loop with the controller's model built from `params`.
GoughStewartCfcResult simulateGoughStewartCfc(const GoughStewartParams& params,
                                    const GoughStewartCfcOptions& options);

/// `params` with masses/first moments/inertias scaled by mass_scale and friction by
/// friction_scale (the plant of a mismatch study).
GoughStewartParams scaledGoughStewartParams(const GoughStewartParams& params, double mass_scale,
                                       double friction_scale);

/// trajectory.csv header: t, x y z a b c, vx vy vz wx wy wz, ax ay az dwx dwy dwz, l1..l6,
/// e1..e6, Q1..Q6, Qrb1..Qrb6, Qf1..Qf6.
std::vector<std::string> goughStewartCfcColumns();
/// Writes the result as CSV with that header (throws std::runtime_error if the file fails).
void writeGoughStewartCfcCsv(const std::string& path, const GoughStewartCfcResult& result);

}  // namespace flexplan
