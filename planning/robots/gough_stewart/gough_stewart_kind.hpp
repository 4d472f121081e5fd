#pragma once
// Robot kind gough_stewart: a 6-UPS hexapod with cardan ring, stator and slider per strut
// (dynamics/gough_stewart/), planned in task space by GoughStewartProblem. Its robot section
// (m, rad, kg, kg m², N, s):
//   {type: gough_stewart, gravity: [gx, gy, gz],
//    base:     {radius, angles: [6]} | {points: [[x, y, z] × 6]},      A_j, base frame
//    platform: {radius, angles: [6]} | {points: [...]}, mass, com, inertia: [ixx, iyy, izz]},
//    leg_frames: radial | global,      U-joint first axis: leg frame Rz(φ_j) or the base frame
//    ring:   {mass, inertia: [transverse, axial]},                     COM at A_j
//    stator: {mass, com: distance from A_j along the strut, inertia: [transverse, axial]},
//    slider: {mass, com: distance from B_j back along the strut, inertia: [transverse, axial]},
//    friction: {length_dry, length_viscous, alpha_dry, beta_dry},  coulomb_smoothing,
//    cardan_limit, max_platform_speed, max_condition,
//    path: {center: [x, y, z], radius, inclination, orientation: [α, β, γ]}}   (form path only)
// The joints of the kind are the six leg lengths l_j (start.q / limits.q / limits.tau per leg).
#include <memory>
#include <string>
#include <vector>

#include "dynamics/gough_stewart/gough_stewart.hpp"
#include "planning/kinds/robot_kind.hpp"

namespace flexplan {

/// The circle a path-following problem moves the platform origin along, once, at a constant
/// orientation: p(θ) = center + radius (cos θ e₁ + sin θ e₂) with e₁ = e_x and e₂ = Rx(inclination)
/// e_y (the circle's plane is the x–y plane turned by `inclination` about x), θ from 0 to 2π.
struct GoughStewartCirclePath {
  Eigen::Vector3d center{0.0, 0.0, 0.6};                  ///< m
  double radius = 0.05;                                   ///< m (> 0)
  double inclination = 0.0;                               ///< rad
  Eigen::Vector3d orientation = Eigen::Vector3d::Zero();  ///< (α, β, γ), rad
};

struct GoughStewartRobotSpec final : RobotSpec {
  GoughStewartParams params;
  double cardan_limit = kInfinity;        ///< rad, |α_j|, |β_j| bound (> 0)
  double max_platform_speed = kInfinity;  ///< m/s, |v_E| bound (> 0)
  double max_condition = kInfinity;       ///< cond(J⁻¹) bound (>= 1)
  bool has_path = false;
  GoughStewartCirclePath path;
  int joints() const override { return kGoughStewartLegs; }
};

/// The kind's descriptor (registered in registered_kinds.cpp).
RobotKind goughStewartKind();

/// The robot spec of a gough_stewart problem (std::invalid_argument otherwise).
const GoughStewartRobotSpec& goughStewartSpec(const ProblemSpec& spec);

/// trajectory.csv columns: t, x, y, z, alpha, beta, gamma, vx, vy, vz, wx, wy, wz (pose and
/// twist, ω in the base frame), q1..q6 (leg lengths l_j, m), qd1..qd6 (l̇_j, m/s),
/// alpha1..alpha6, beta1..beta6 (cardan angles, rad), tau1..tau6 (actuator forces Q_j, N),
/// Q_inertial1..6, Q_gravity1..6, Q_friction1..6 (its parts, N), speed (|v_E|, m/s), condition
/// (cond J⁻¹).
std::vector<std::string> goughStewartRecordColumns();

}  // namespace flexplan
