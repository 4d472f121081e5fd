#pragma once
// Robot kind serial_chain: a rigid spatial serial robot from a DH table (dynamics/serial_chain/),
// planned by SerialChainProblem. Its robot section (m, rad, kg):
//   {type: serial_chain, convention: standard | modified, gravity: [gx, gy, gz],
//    joints: [{type: revolute | prismatic, a, alpha, d, theta, mass, com: [x, y, z],
//              inertia: [ixx, iyy, izz, ixy, ixz, iyz], friction: {viscous, coulomb}}, ...],
//    tool: {position: [x, y, z]}, coulomb_smoothing}
// theta and d are offsets: a joint's variable adds to theta (revolute) or d (prismatic). com and
// inertia (about the COM) are in the link's own frame.
#include <string>
#include <vector>

#include "dynamics/serial_chain/serial_chain.hpp"
#include "planning/robots/robot_kind.hpp"

namespace flexplan {

struct SerialChainRobotSpec final : RobotSpec {
  SerialChainParams params;
  int joints() const override { return params.jointCount(); }
};

/// The kind's descriptor (registered in registered_kinds.cpp).
RobotKind serialChainKind();

/// The chain parameters of a serial_chain problem (std::invalid_argument otherwise).
const SerialChainParams& serialChainParams(const ProblemSpec& spec);

/// An upper bound of the tool point's distance from the base origin, m: per link its DH
/// translation sqrt(a² + d²) (a prismatic joint's d at the far end of its stroke q_limits[j]),
/// plus |tool_position|. Infinite when a prismatic joint has no finite stroke.
double serialChainReachBound(const SerialChainParams& params,
                             const std::vector<std::pair<double, double>>& q_limits);

/// trajectory.csv columns: t, q1..qn, qd1..qdn, qdd1..qddn, tau1..taun, tool_x, tool_y, tool_z.
std::vector<std::string> serialChainRecordColumns(int joints);

struct SerialChainIkResult {
  bool converged = false;
  Eigen::VectorXd q;               ///< n, the last iterate
  double position_error = 0.0;     ///< m
  double orientation_error = 0.0;  ///< rad
  int iterations = 0;
};

/// Inverse kinematics of the tool pose (position and R = Rz(α)Ry(β)Rx(γ)) by damped least squares
/// on the geometric Jacobian from q_guess (n): converged when both errors are below 1e-10 (m,
/// rad). Chains with fewer than 6 joints solve the least-squares compromise and report the rest.
SerialChainIkResult serialChainInverseKinematics(const SerialChainModel& model, const Pose6& pose,
                                                 const Eigen::VectorXd& q_guess,
                                                 int max_iterations = 200);

}  // namespace flexplan
