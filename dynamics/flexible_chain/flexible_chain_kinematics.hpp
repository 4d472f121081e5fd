#pragma once
// Internal to the dynamics layer: the small pieces of the flexible chain's kinematics and mass
// conventions shared by flexible_chain.cpp (values) and flexible_chain_derivatives.cpp (tangents),
// so both walk the same model. Not installed, not part of the public API.
#include <Eigen/Core>
#include <cmath>

#include "dynamics/flexible_chain/flexible_chain_params.hpp"

namespace flexplan::detail {

/// R(angle), the planar rotation.
inline Eigen::Matrix2d rotation(double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

/// S a = R(π/2) a: the derivative of R(ψ) is R(ψ) S = S R(ψ).
inline Eigen::Vector2d perp(const Eigen::Vector2d& a) { return {-a.y(), a.x()}; }

/// Lumped mass at the tip of link i: the next joint's drive, plus the payload on the last link.
inline double tipMass(const FlexibleChainParams& p, int link) {
  double m = p.links[link].tip_mass;
  if (link + 1 == p.joints()) m += p.payload_mass;
  return m;
}

}  // namespace flexplan::detail
