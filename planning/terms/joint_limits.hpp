#pragma once
// Joint limits on a quartic/quintic trajectory, from its exact polynomial extrema:
//   per quantity (q, then q̇, then q̈) that has limits, per joint j = 1..n, two rows
//     <quantity>_max<j> = max_t quantity_j(t) <= hi_j      (bounds -inf .. hi_j)
//     <quantity>_min<j> = min_t quantity_j(t) >= lo_j      (bounds lo_j .. +inf)
//   named q_max1, q_min1, q_max2, ..., qd_max1, ..., qdd_min<n>; a quantity without limits has
//   no rows.
// Values: QuarticQuinticTrajectory::jointExtrema(). Jacobian: the extremum's gradient over the
// trajectory parameters p (envelope theorem, see trajectory.hpp) chained with ∂p/∂x:
//   ∂row/∂x = gradientᵀ ∂p/∂x   (1 x n; ∂p/∂x is parameterCount() x n).
// Non-smooth where two candidates of an extremum tie (the gradient is the first candidate's).
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "planning/terms/term.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan {

class JointLimitsTerm {
 public:
  /// (lo, hi) per joint, or empty for no limit on that quantity (as ProblemSpec::limits).
  using Limits = std::vector<std::pair<double, double>>;

  /// joints >= 1; each non-empty Limits has `joints` entries with lo <= hi (no NaN). Throws
  /// std::invalid_argument otherwise ("joint_limits: qd has 2 entries, expected 3").
  JointLimitsTerm(int joints, Limits q, Limits qd, Limits qdd);

  const TermRows& rows() const { return rows_; }
  int size() const { return rows_.size(); }
  int joints() const { return joints_; }

  /// Values only. extrema: joints() entries (jointExtrema()).
  void evaluate(const std::vector<JointExtrema>& extrema, TermOutput out) const;
  /// With out.withJacobian(), also the Jacobian; dp_dx is parameterCount() x n with n =
  /// out.columns() (ignored without a Jacobian).
  void evaluate(const std::vector<JointExtrema>& extrema,
                const Eigen::Ref<const Eigen::MatrixXd>& dp_dx, TermOutput out) const;

 private:
  int joints_ = 0;
  bool limited_[3] = {false, false, false};  ///< position, velocity, acceleration
  TermRows rows_;
};

}  // namespace flexplan
