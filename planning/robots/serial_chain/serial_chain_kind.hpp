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
#include "planning/robots/dh_chain/dh_chain.hpp"
#include "planning/kinds/robot_kind.hpp"

namespace flexplan {


/// The kind's descriptor (registered in registered_kinds.cpp).
RobotKind serialChainKind();

/// The chain parameters of a serial_chain problem (std::invalid_argument otherwise).
const SerialChainParams& serialChainParams(const ProblemSpec& spec);


/// trajectory.csv columns: t, q1..qn, qd1..qdn, qdd1..qddn, tau1..taun, tool_x, tool_y, tool_z.
std::vector<std::string> serialChainRecordColumns(int joints);


}  // namespace flexplan
