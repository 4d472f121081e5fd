#pragma once
// The joint trajectory of a planar flexible chain's plan, whatever trajectory.form says, so that
// the problem, its simulations (with and without sensitivities) and the baselines / robustness
// verbs handle both forms through one value type:
//   quartic_quintic  QuarticQuinticTrajectory (trajectory.hpp),
//                    p = [vec(via_q) | vec(via_qd) | q_goal | T_0 .. T_mp]
//   bspline          BSplineTrajectory (bspline_trajectory.hpp), rest to rest built in,
//                    p = [interior control points (point-major, joint fastest) | q_goal | T]
// p is the form's own parameter vector (its layout's order); the problem's ∂p/∂x maps the
// decision variables onto it.
//
// Joint limits (PlanarFlexibleChainJointLimits), per form:
//   quartic_quintic  the exact polynomial extrema, two rows per joint and quantity
//                    (JointLimitsTerm: q_max1, q_min1, ..., qdd_min<n>)
//   bspline          one two-sided row lo_j <= P_r(j, i) <= hi_j per hull point (order r = 0, 1, 2
//                    for q, q̇, q̈), named <quantity><j>_hull<i> (q1_hull3, qd2_hull4, ...).
//                    q^{(r)} lies in the convex hull of the hull points acting in its span, so
//                    these rows are SUFFICIENT (conservative) conditions for the limit on all of
//                    [0, T], not necessary ones; they tighten as control_points grows. At fixed T
//                    a row is linear in the control points; with free T, P_r = T^{-r} H_r c and
//                    the T column -r P_r / T is chained like the others (exact).
//                    Hull points that cannot move are left out: those made of the fixed start
//                    triple only (q_start, or exactly 0 for r >= 1), and of the goal triple only
//                    except the first position one (q_goal, which moves with the redundancy).
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "planning/terms/joint_limits.hpp"
#include "planning/terms/term.hpp"
#include "planning/trajectory/bspline_trajectory.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan {

class PlanarFlexibleChainTrajectory {
 public:
  explicit PlanarFlexibleChainTrajectory(QuarticQuinticTrajectory trajectory);
  explicit PlanarFlexibleChainTrajectory(BSplineTrajectory trajectory);

  /// The form held, or nullptr.
  const QuarticQuinticTrajectory* quarticQuintic() const;
  const BSplineTrajectory* bspline() const;

  int joints() const;
  /// The motion's duration T, s (quartic/quintic: the sum of the segment durations, in the
  /// order the problem has always added them).
  double duration() const;
  const Eigen::VectorXd& start() const;  ///< n, q at t <= 0 (rest)
  const Eigen::VectorXd& goal() const;   ///< n, q at t >= T (rest)
  int parameterCount() const;
  /// p, parameterCount() entries (the form's layout).
  Eigen::VectorXd parameters() const;
  /// The same form and start with parameters p (what CVODES' difference quotients perturb).
  /// Throws std::invalid_argument on a size mismatch or invalid values.
  PlanarFlexibleChainTrajectory withParameters(const Eigen::VectorXd& p) const;
  /// "quartic/quintic plan (1 via points)" | "B-spline plan (degree 5, 8 control points)".
  std::string describe() const;

  /// q, q̇, q̈ (n each) at t; no heap allocation.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const;
  /// As evaluate(), plus (∂q/∂p) P, (∂q̇/∂p) P, (∂q̈/∂p) P (n x d) for P parameterCount() x d;
  /// no heap allocation.
  void evaluateAlong(double t, const Eigen::Ref<const Eigen::MatrixXd>& P,
                     Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                     Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::MatrixXd> dq,
                     Eigen::Ref<Eigen::MatrixXd> dqd, Eigen::Ref<Eigen::MatrixXd> dqdd) const;

 private:
  std::variant<QuarticQuinticTrajectory, BSplineTrajectory> form_;
};

/// The joint-limit rows of either form (see the file comment).
class PlanarFlexibleChainJointLimits {
 public:
  using Limits = JointLimitsTerm::Limits;

  /// bspline: the spline's shape for the hull rows, or nullopt for the quartic/quintic form's
  /// extrema rows. Throws std::invalid_argument as JointLimitsTerm does (limits' sizes, lo <= hi)
  /// and for invalid options.
  PlanarFlexibleChainJointLimits(int joints, const Limits& q, const Limits& qd, const Limits& qdd,
                                 const std::optional<BSplineTrajectoryOptions>& bspline);

  const TermRows& rows() const { return rows_; }
  int size() const { return rows_.size(); }

  /// Values and, with out.withJacobian(), ∂row/∂p · dp_dx (dp_dx parameterCount() x
  /// out.columns(); ignored without a Jacobian). Throws std::invalid_argument when trajectory
  /// is not of the form the rows were built for.
  void evaluate(const PlanarFlexibleChainTrajectory& trajectory,
                const Eigen::Ref<const Eigen::MatrixXd>& dp_dx, TermOutput out) const;

 private:
  struct HullRow {
    int order = 0, joint = 0, point = 0;
  };
  void evaluateHull(const BSplineTrajectory& spline, const Eigen::Ref<const Eigen::MatrixXd>& dp_dx,
                    TermOutput& out) const;

  int joints_ = 0;
  int control_points_ = 0;                  ///< N of the hull rows (bspline)
  std::optional<JointLimitsTerm> extrema_;  ///< quartic_quintic
  std::vector<HullRow> hull_;               ///< bspline, in row order
  TermRows rows_;
};

}  // namespace flexplan
