#include "planning/robots/planar_flexible_chain/planar_redundancy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace flexplan {

PlanarRedundantArm::PlanarRedundantArm(Eigen::VectorXd link_lengths)
    : lengths_(std::move(link_lengths)) {
  const auto n = lengths_.size();
  if (n == 2 || n == 3) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!(std::isfinite(lengths_(i)) && lengths_(i) > 0.0))
        throw std::invalid_argument("PlanarRedundantArm: link length " + std::to_string(i) +
                                    " expected finite > 0, got " + std::to_string(lengths_(i)));
    }
    return;
  }
  throw std::invalid_argument(
      "PlanarRedundantArm: expected 2 or 3 link lengths, got " + std::to_string(n) +
      (n > 3 ? " (n > 3, with the absolute angles of links 3..n as redundancy, is not implemented)"
             : ""));
}

Eigen::Vector2d PlanarRedundantArm::endpoint(const Eigen::VectorXd& q) const {
  if (q.size() != links())
    throw std::invalid_argument("PlanarRedundantArm::endpoint: q expected size " +
                                std::to_string(links()) + ", got " + std::to_string(q.size()));
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double angle = 0.0;
  for (int i = 0; i < links(); ++i) {
    angle += q(i);
    p += lengths_(i) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  return p;
}

double PlanarRedundantArm::lastLinkAngle(const Eigen::VectorXd& q) const { return q.sum(); }

// The point the two-link sub-arm (L1, L2) must reach.
Eigen::Vector2d PlanarRedundantArm::wrist(double x, double y, double phi) const {
  if (links() == 2) return {x, y};
  return {x - lengths_(2) * std::cos(phi), y - lengths_(2) * std::sin(phi)};
}

double PlanarRedundantArm::reachabilityMargin(double x, double y, double phi) const {
  const double r = wrist(x, y, phi).norm();
  return std::min(lengths_(0) + lengths_(1) - r, r - std::abs(lengths_(0) - lengths_(1)));
}

PlanarIkResult PlanarRedundantArm::inverse(double x, double y, double phi,
                                           ElbowBranch elbow) const {
  const int n = links();
  const double l1 = lengths_(0);
  const double l2 = lengths_(1);
  const Eigen::Vector2d w = wrist(x, y, phi);
  const double r = w.norm();

  PlanarIkResult out;
  const double outer = l1 + l2 - r;
  const double inner = r - std::abs(l1 - l2);
  out.margin = std::min(outer, inner);
  out.reachable = out.margin >= 0.0;
  // dw/dφ = L3 (sin φ, -cos φ): the wrist swings around the endpoint as φ changes.
  const Eigen::Vector2d dw = n == 3 ? Eigen::Vector2d(lengths_(2) * std::sin(phi),
                                                      -lengths_(2) * std::cos(phi))
                                    : Eigen::Vector2d::Zero();
  if (r > 0.0) {
    const double dr = w.dot(dw) / r;
    out.dmargin_dphi = outer <= inner ? -dr : dr;
  }

  // Law of cosines; clamping gives the nearest (stretched / folded) pose when unreachable.
  const double c2 = std::clamp((r * r - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
  const double q2 = (elbow == ElbowBranch::Up ? 1.0 : -1.0) * std::acos(c2);
  const double s2 = std::sin(q2);
  const double q1 = std::atan2(w.y(), w.x()) - std::atan2(l2 * s2, l1 + l2 * std::cos(q2));

  out.q.resize(n);
  out.dq_dphi.setZero(n);
  out.q(0) = q1;
  out.q(1) = q2;
  if (n == 2) return out;
  out.q(2) = phi - q1 - q2;
  if (!out.reachable) return out;

  // Sub-arm velocity kinematics J dq12 = dw, J = [[-L1 s1 - L2 s12, -L2 s12],
  // [L1 c1 + L2 c12, L2 c12]], det J = L1 L2 sin q2; solved in closed form.
  const double s1 = std::sin(q1), c1 = std::cos(q1);
  const double s12 = std::sin(q1 + q2), c12 = std::cos(q1 + q2);
  const double det = l1 * l2 * s2;
  const double dq1 = (l2 * c12 * dw.x() + l2 * s12 * dw.y()) / det;
  const double dq2 = (-(l1 * c1 + l2 * c12) * dw.x() - (l1 * s1 + l2 * s12) * dw.y()) / det;
  out.dq_dphi << dq1, dq2, 1.0 - dq1 - dq2;
  return out;
}

}  // namespace flexplan
