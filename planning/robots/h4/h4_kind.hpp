#pragma once
// Robot kind h4: the H4 four-degree-of-freedom (x, y, z, θ) parallel robot with an articulated
// nacelle and a redundant encoder on the nacelle's rotation (dynamics/h4/), planned in task space
// by H4Problem and studied for static accuracy by h4AccuracyStudy. Its robot section (m, rad, kg):
//   {type: h4, gravity: [gx, gy, gz],
//    arms: [{motor_position: [x, y, z], angle, arm, forearm, branch: 1 | -1}, ×4],
//    nacelle: {half_spacing, bar_offset, mass, inertia},
//    arm_inertia, arm_mass, arm_com, forearm_mass,
//    sensor: {gear, counts_per_rev},
//    bounds: {det_jx, det_jq, gripper}, control: {kp, kd, settle},
//    accuracy: {robots, seed, theta_lever, grid: {x, y, z, theta: [lo, hi], steps},
//               errors: {arm, forearm, radius, spacing: [lo, hi]}}}
// Poses are written as 6-vectors [x, y, z, θ, 0, 0] (θ = the first Euler angle, about z).
#include <array>
#include <limits>
#include <utility>

#include "dynamics/h4/h4.hpp"
#include "dynamics/h4/h4_accuracy.hpp"
#include "planning/robots/h4/h4_simulation.hpp"
#include "planning/kinds/robot_kind.hpp"

namespace flexplan {

/// The accuracy study's settings (robot.accuracy).
struct H4AccuracySettings {
  H4ErrorRanges errors;
  int robots = 20;         ///< Monte Carlo real robots (> 0)
  unsigned long seed = 1;  ///< of the error draws and of random samples
  /// [lo, hi] of x, y, z (m) and θ (rad), `steps` values each (the grid has steps⁴ poses).
  std::array<std::pair<double, double>, 4> grid{
      {{-0.1, 0.1}, {-0.1, 0.1}, {-0.6, -0.4}, {-M_PI / 12, M_PI / 12}}};
  int steps = 5;             ///< >= 2
  double theta_lever = 0.1;  ///< m: θ errors count as ρθ in the combined (rms) error
};

/// Planning bounds (robot.bounds): |det J_x| >= det_jx, |det J_q| >= det_jq, |gear θ| <= gripper.
struct H4PlanningBounds {
  double det_jx = 0.0, det_jq = 0.0;
  double gripper = std::numeric_limits<double>::infinity();
};

struct H4RobotSpec final : RobotSpec {
  H4Params params;
  H4Encoders sensor;
  H4PlanningBounds bounds;
  H4AccuracySettings accuracy;
  H4PdGains control;    ///< robot.control: the closed-loop replay's PD gains
  double settle = 0.1;  ///< s simulated at rest after the motion (robot.control.settle)
  int joints() const override { return 4; }
};

/// The kind's descriptor (registered in registered_kinds.cpp).
RobotKind h4Kind();

/// The H4 spec of an h4 problem (std::invalid_argument otherwise).
const H4RobotSpec& h4Spec(const ProblemSpec& spec);

/// (x, y, z, θ) of a pose written [x, y, z, θ, 0, 0]; throws std::invalid_argument naming `key`
/// when β or γ is not zero.
H4Vector h4Pose(const Pose6& pose, const std::string& key);

/// trajectory.csv columns: t, x, y, z, theta, q1..q4, qd1..qd4, qdd1..qdd4, tau1..tau4, r,
/// det_jx, det_jq, condition, then X_real − X_d (ex, ey, ez, etheta) of the closed-loop replay for
/// the cases ideal (no errors), errors (usual joint control) and redundant (the θ sensor's loop).
std::vector<std::string> h4RecordColumns();

}  // namespace flexplan
