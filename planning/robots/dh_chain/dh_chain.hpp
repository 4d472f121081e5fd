#pragma once
// A rigid serial chain from a DH table as a problem file writes it: the section's key table and
// parser, a reach bound and damped-least-squares inverse kinematics. Shared by the robot kinds
// built on such a chain (serial_chain; hybrid_serial_parallel's carriage). Units m, rad, kg:
//   {type, convention: standard | modified, gravity: [gx, gy, gz],
//    joints: [{type: revolute | prismatic, a, alpha, d, theta, mass, com: [x, y, z],
//              inertia: [ixx, iyy, izz, ixy, ixz, iyz], friction: {viscous, coulomb}}, ...],
//    tool: {position: [x, y, z]}, coulomb_smoothing}
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dynamics/serial_chain/serial_chain.hpp"
#include "planning/spec/problem_spec.hpp"

namespace flexplan {
namespace schema {
struct MapSchema;
class MapReader;
}  // namespace schema

struct SerialChainRobotSpec final : RobotSpec {
  SerialChainParams params;
  int joints() const override { return params.jointCount(); }
};

/// The chain section's keys ("type" included).
const schema::MapSchema& dhChainSchema();
/// Parses and validates a chain section (a located schema error for bad values).
std::shared_ptr<const SerialChainRobotSpec> parseDhChain(const schema::MapReader& r);

/// An upper bound of the tool point's distance from the base origin, m: per link its DH
/// translation sqrt(a² + d²) (a prismatic joint's d at the far end of its stroke q_limits[j]),
/// plus |tool_position|. Infinite when a prismatic joint has no finite stroke.
double serialChainReachBound(const SerialChainParams& params,
                             const std::vector<std::pair<double, double>>& q_limits);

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
