#pragma once
// Test models shared by the dynamics tests: the seed case's aluminium strip and arm.
#include "dynamics/flexible_chain/flexible_chain_params.hpp"

namespace flexplan::testing {

/// A 4 mm x 12 mm aluminium strip (problems/yue2002-frm3.yaml), bending in the 4 mm direction.
inline FlexibleLinkParams aluminiumStrip(double length, int elements) {
  FlexibleLinkParams link;
  link.length = length;
  link.elements = elements;
  link.youngs_modulus = 7.1e10;
  link.shear_modulus = 2.7e10;
  link.density = 2700;
  link.setRectangle(0.004, 0.012);
  return link;
}

/// The robot of problems/yue2002-frm3.yaml (4 elements per link by default: nf = 24).
inline FlexibleChainParams seedArm(int elements = 4) {
  FlexibleChainParams p;
  p.hub_inertia = {2.0e-3, 1.0e-3, 0.5e-3};
  for (int i = 0; i < 3; ++i) p.links.push_back(aluminiumStrip(0.25, elements));
  p.links[0].tip_mass = 0.14;
  p.links[1].tip_mass = 0.14;
  p.payload_mass = 0.10;
  return p;
}

/// Links that differ in length and elements, tip masses and inertias, a payload, gravity with a
/// horizontal component and Rayleigh damping: every mass and damping term is exercised.
inline FlexibleChainParams unequalArm() {
  FlexibleChainParams p;
  p.hub_inertia = {1.5e-3, 0.0, 0.7e-3};
  p.links = {aluminiumStrip(0.3, 2), aluminiumStrip(0.2, 3), aluminiumStrip(0.15, 1)};
  p.links[0].tip_mass = 0.2;
  p.links[0].tip_inertia = 3e-4;
  p.links[1].tip_inertia = 1e-4;
  p.payload_mass = 0.08;
  p.payload_inertia = 1e-4;
  p.gravity = Eigen::Vector2d(2.0, -9.81);
  p.damping_alpha = 2.0;
  p.damping_beta = 5e-4;
  return p;
}

/// The same arm on its first k modes per link (ElasticModel::Modal).
inline FlexibleChainParams modal(FlexibleChainParams p, int k) {
  p.model = ElasticModel::Modal;
  p.modes_per_link = k;
  return p;
}

}  // namespace flexplan::testing
