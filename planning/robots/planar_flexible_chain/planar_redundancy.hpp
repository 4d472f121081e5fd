#pragma once
// Inverse kinematics of a rigid planar serial arm with the redundancy resolved by the absolute
// angle of the last link. Joint angles q are relative (q_i is link i against link i-1, link 0
// being the x axis); link i's absolute angle is q_1 + ... + q_i.
//
//   n = 2: q = (q1, q2) reaches the endpoint (x, y); φ is ignored (no redundancy).
//   n = 3: φ = q1 + q2 + q3 is given; the wrist w = (x, y) - L3 (cos φ, sin φ) is reached by the
//          two-link sub-arm (L1, L2), then q3 = φ - q1 - q2.
//   n > 3 would take the absolute angles of links 3..n as the redundancy; it is not implemented
//   (the constructor throws).
//
// Elbow branch: Up means q2 >= 0 (q2 = +acos c2 ∈ [0, π]), Down means q2 <= 0 (q2 = -acos c2).
// Angle ranges: q1 ∈ (-2π, 2π) as atan2(w) - atan2(L2 sin q2, L1 + L2 cos q2) (not wrapped);
// q3 = φ - q1 - q2 unwrapped so that q1 + q2 + q3 = φ exactly. Units: m, rad.
//
// Reachability: the wrist distance r = |w| must lie in the annulus |L1 - L2| <= r <= L1 + L2.
// margin = min(L1 + L2 - r, r - |L1 - L2|) (m): >= 0 reachable, < 0 the distance outside the
// annulus; continuous in (x, y, φ), so usable directly as an NLP constraint margin >= 0.
#include <Eigen/Core>

namespace flexplan {

enum class ElbowBranch {
  Up,    ///< q2 >= 0
  Down,  ///< q2 <= 0
};

struct PlanarIkResult {
  bool reachable = false;   ///< margin >= 0
  double margin = 0.0;      ///< signed annulus margin of the wrist (see the file comment), m
  double dmargin_dphi = 0.0;  ///< d margin / d φ (0 for n = 2; the active side of the min)
  /// n. Reachable: the exact solution. Unreachable: the nearest sub-arm pose (c2 clamped to ±1,
  /// the sub-arm stretched or folded towards w) so callers get a finite, continuous guess.
  Eigen::VectorXd q;
  /// n, dq/dφ at fixed (x, y) (zero for n = 2 and when unreachable). Grows without bound as
  /// margin -> 0 (the sub-arm Jacobian det L1 L2 sin q2 -> 0); at margin = 0 it is not finite.
  Eigen::VectorXd dq_dphi;
};

class PlanarRedundantArm {
 public:
  /// link_lengths: n = 2 or 3 entries, each finite and > 0 (std::invalid_argument otherwise,
  /// naming the expected and the actual size or the bad value).
  explicit PlanarRedundantArm(Eigen::VectorXd link_lengths);

  int links() const { return static_cast<int>(lengths_.size()); }
  const Eigen::VectorXd& linkLengths() const { return lengths_; }

  /// Endpoint (x, y) of the rigid arm at q (n entries).
  Eigen::Vector2d endpoint(const Eigen::VectorXd& q) const;
  /// Absolute angle of the last link, q_1 + ... + q_n.
  double lastLinkAngle(const Eigen::VectorXd& q) const;

  /// Signed margin (m) of the wrist for endpoint (x, y) and last-link angle φ (see above).
  double reachabilityMargin(double x, double y, double phi) const;

  /// q with endpoint(q) = (x, y) and, for n = 3, lastLinkAngle(q) = φ, on the requested branch.
  PlanarIkResult inverse(double x, double y, double phi, ElbowBranch elbow) const;

 private:
  Eigen::Vector2d wrist(double x, double y, double phi) const;

  Eigen::VectorXd lengths_;
};

}  // namespace flexplan
