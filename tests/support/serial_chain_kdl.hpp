#pragma once
// The Orocos KDL counterpart of a serial chain, built from the same DH table: the independent
// reference the serial chain's tests check the model (and its derivatives) against.
#include <kdl/chain.hpp>
#include <kdl/jntarray.hpp>

#include <Eigen/Core>

#include "dynamics/serial_chain/serial_chain.hpp"

namespace flexplan {

/// One KDL segment per DH row (joint about or along z, tip frame of the row's convention, the
/// link inertia in that tip frame) and a massless fixed segment ending at the tool point, so that
/// KDL's end frame is the tool.
inline KDL::Chain kdlChain(const SerialChainParams& params) {
  KDL::Chain chain;
  for (const SerialJointParams& row : params.joints) {
    const KDL::Joint moving(row.type == SerialJointParams::Type::Revolute ? KDL::Joint::RotZ
                                                                          : KDL::Joint::TransZ);
    const auto [ixx, iyy, izz, ixy, ixz, iyz] = row.inertia;
    // KDL wants the inertia in the segment's tip frame, which is our link frame.
    const KDL::RigidBodyInertia inertia(row.mass,
                                        KDL::Vector(row.com.x(), row.com.y(), row.com.z()),
                                        KDL::RotationalInertia(ixx, iyy, izz, ixy, ixz, iyz));
    const KDL::Frame along_axis =
        KDL::Frame(KDL::Rotation::RotZ(row.theta)) * KDL::Frame(KDL::Vector(0.0, 0.0, row.d));
    if (params.convention == SerialChainParams::Convention::Standard) {
      const KDL::Frame along_normal =
          KDL::Frame(KDL::Vector(row.a, 0.0, 0.0)) * KDL::Frame(KDL::Rotation::RotX(row.alpha));
      chain.addSegment(KDL::Segment(moving, along_axis * along_normal, inertia));
    } else {
      const KDL::Frame to_axis =
          KDL::Frame(KDL::Rotation::RotX(row.alpha)) * KDL::Frame(KDL::Vector(row.a, 0.0, 0.0));
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), to_axis));
      chain.addSegment(KDL::Segment(moving, along_axis, inertia));
    }
  }
  const Eigen::Vector3d& t = params.tool_position;
  chain.addSegment(
      KDL::Segment(KDL::Joint(KDL::Joint::Fixed), KDL::Frame(KDL::Vector(t.x(), t.y(), t.z()))));
  return chain;
}

inline KDL::JntArray toKdl(const Eigen::VectorXd& v) {
  KDL::JntArray out(static_cast<unsigned>(v.size()));
  out.data = v;
  return out;
}

}  // namespace flexplan
