#pragma once
// Robot kind planar_flexible_chain: the planar flexible redundant arm (finite-element links,
// dynamics/flexible_chain/), planned by PlanarFlexibleChainProblem. Its robot section:
//   {type, gravity: [gx, gy], damping: {alpha, beta}, joints: [{hub_inertia}],
//    links: [{length, elements, youngs_modulus, shear_modulus, density,
//             section: {in_plane, out_of_plane} | {area, second_moment}, tip_mass, tip_inertia}],
//    payload: {mass, inertia}}
#include "dynamics/flexible_chain/flexible_chain_params.hpp"
#include "planning/kinds/robot_kind.hpp"

namespace flexplan {

struct FlexibleChainRobotSpec final : RobotSpec {
  FlexibleChainParams params;
  int joints() const override { return params.joints(); }
};

/// The kind's descriptor (registered in registered_kinds.cpp).
RobotKind planarFlexibleChainKind();

/// The chain parameters of a planar_flexible_chain problem (std::invalid_argument otherwise).
const FlexibleChainParams& flexibleChainParams(const ProblemSpec& spec);

}  // namespace flexplan
