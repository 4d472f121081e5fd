#pragma once
// Joint-space point-to-point trajectory of Yue et al. (2002), §4: quartic segments through via
// points, then a quintic into the goal at rest. n = number of joints, m_p = number of via points.
//
// Motion, per joint (all joints share the segment durations):
//   start at rest:  θ(0) = q0, θ̇(0) = 0, θ̈(0) = 0
//   segment k = 0..m_p-1 (quartic, local time τ = t - t_k ∈ [0, T_k]):
//       from (θ_k, ω_k, ε_k) to (θ_{k+1}, ω_{k+1}) = (via_q(:,k), via_qd(:,k));
//       a0 = θ_k, a1 = ω_k, a2 = ε_k / 2, a3 = (4 r1 - r2 T) / T³, a4 = (r2 T - 3 r1) / T⁴,
//       r1 = θ_{k+1} - a0 - a1 T - a2 T², r2 = ω_{k+1} - a1 - 2 a2 T, a5 = 0.
//       The acceleration at the via point ε_{k+1} is the arriving segment's θ̈(T_k), so the
//       acceleration is continuous and the next segment starts with it.
//   segment m_p (quintic): from (θ_mp, ω_mp, ε_mp) to (q_goal, 0, 0) in T_mp (6 conditions).
//   m_p = 0: one rest-to-rest quintic. t_k = T_0 + ... + T_{k-1}.
// q, q̇ and q̈ are continuous everywhere; the jerk jumps at via points.
//
// Parameter vector p (size parameterCount() = 2 n m_p + n + m_p + 1), joint-fastest blocks:
//   [ vec(via_q)  : via 0 joints 0..n-1, via 1 joints 0..n-1, ...   (n m_p)
//     vec(via_qd) : same order                                       (n m_p)
//     q_goal      : joints 0..n-1                                    (n)
//     durations   : T_0 .. T_mp                                      (m_p + 1) ]
// q0 is not a parameter (the start is fixed). TrajectoryParameterLayout gives the indices.
#include <vector>

#include <Eigen/Core>

namespace flexplan {

/// Plain values of one trajectory. Units: rad, rad/s, s.
struct TrajectoryParameters {
  Eigen::VectorXd q0;         ///< n, start (at rest)
  Eigen::MatrixXd via_q;      ///< n x m_p, via-point positions (a 0x0 matrix is taken as m_p = 0)
  Eigen::MatrixXd via_qd;     ///< n x m_p, via-point velocities
  Eigen::VectorXd q_goal;     ///< n, goal (at rest)
  Eigen::VectorXd durations;  ///< m_p + 1, segment durations T_k > 0

  int joints() const { return static_cast<int>(q0.size()); }
  int viaPoints() const { return static_cast<int>(via_q.cols()); }
  /// Throws std::invalid_argument naming the field, the expected and the actual dimensions
  /// (or the offending value): n >= 1, shapes as above, all entries finite, durations > 0.
  void validate() const;
};

/// Where each quantity sits in the parameter vector p (see the file comment for the order).
struct TrajectoryParameterLayout {
  int joints = 0;      ///< n
  int via_points = 0;  ///< m_p

  int size() const { return 2 * joints * via_points + joints + via_points + 1; }
  int viaPosition(int via, int joint) const { return via * joints + joint; }
  int viaVelocity(int via, int joint) const { return joints * via_points + via * joints + joint; }
  int goal(int joint) const { return 2 * joints * via_points + joint; }
  int duration(int segment) const { return 2 * joints * via_points + joints + segment; }

  /// p from the parameters (q0 is dropped). Validates first.
  Eigen::VectorXd pack(const TrajectoryParameters& params) const;
  /// The parameters from p (size()) and the fixed start q0 (joints). Throws on a size mismatch.
  TrajectoryParameters unpack(const Eigen::VectorXd& p, const Eigen::VectorXd& q0) const;
};

/// One extremum over the whole motion [0, duration()] of one joint quantity.
struct TrajectoryExtremum {
  double value = 0.0;
  double time = 0.0;        ///< global time where it occurs, s
  int segment = 0;          ///< segment holding it (the first one at a via point tie)
  Eigen::VectorXd gradient;  ///< parameterCount(), d value / d p (see jointExtrema())
};

struct TrajectoryQuantityExtrema {
  TrajectoryExtremum max, min;
};

/// Per joint: the extrema of q, q̇ and q̈.
struct JointExtrema {
  TrajectoryQuantityExtrema position, velocity, acceleration;
};

/// Rest-to-rest quintic timing s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on τ ∈ [0, 1] and its rate ds/dτ: the
/// straight joint-space line the planning problems start from (via points placed on it).
inline double restToRestShape(double tau) { return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau); }
inline double restToRestShapeRate(double tau) { return 30 * tau * tau * (1 - tau) * (1 - tau); }

class QuarticQuinticTrajectory {
 public:
  /// Polynomial coefficients a0..a5 of θ(τ) = Σ a_i τ^i in a segment's local time.
  using Coefficients = Eigen::Matrix<double, 6, 1>;

  /// Validates (std::invalid_argument) and precomputes every coefficient and its derivative.
  explicit QuarticQuinticTrajectory(const TrajectoryParameters& params);

  int joints() const { return layout_.joints; }
  int viaPoints() const { return layout_.via_points; }
  int segments() const { return layout_.via_points + 1; }
  double duration() const { return starts_.back(); }
  /// t_k, the global start time of segment k (0 <= k <= segments(); k = segments() gives duration()).
  double segmentStart(int segment) const;
  const TrajectoryParameters& parameters() const { return params_; }
  const TrajectoryParameterLayout& layout() const { return layout_; }
  int parameterCount() const { return layout_.size(); }

  /// a0..a5 of segment k, joint j, in local time τ = t - segmentStart(k); quartics have a5 = 0.
  Coefficients coefficients(int segment, int joint) const;
  /// d(a0..a5) / dp, 6 x parameterCount() (at fixed local time; allocates, for inspection).
  Eigen::MatrixXd coefficientGradient(int segment, int joint) const;

  /// The segment holding global time t: [t_k, t_{k+1}) belongs to k, the last one is closed.
  /// t is clamped to [0, duration()] first.
  int segmentAt(double t) const;

  /// q, qd, qdd (n each) at global time t, clamped to [0, duration()]: before 0 the start at
  /// rest, after the end the goal at rest. No heap allocation.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const;

  /// As evaluate(), plus the exact derivatives at fixed t with respect to p: dq_dp, dqd_dp,
  /// dqdd_dp are n x parameterCount(). For a duration T_i of an earlier segment (i < k) the
  /// segment k shifts right, so d/dT_i includes -(time derivative) of the quantity. At t > end
  /// only dq/dq_goal = I is non-zero; at t < 0 everything is zero. At a via point the segment
  /// convention of segmentAt() applies; q and q̇ derivatives agree from both sides there, the
  /// q̈ derivative w.r.t. durations jumps with the jerk. No heap allocation.
  void evaluateWithDerivatives(double t, Eigen::Ref<Eigen::VectorXd> q,
                               Eigen::Ref<Eigen::VectorXd> qd, Eigen::Ref<Eigen::VectorXd> qdd,
                               Eigen::Ref<Eigen::MatrixXd> dq_dp, Eigen::Ref<Eigen::MatrixXd> dqd_dp,
                               Eigen::Ref<Eigen::MatrixXd> dqdd_dp) const;

  /// As evaluateWithDerivatives(), but along d directions in parameter space: with P
  /// (parameterCount() x d), dq = (∂q/∂p) P, dqd = (∂q̇/∂p) P, dqdd = (∂q̈/∂p) P (n x d each).
  /// Only the few parameters a joint's segment depends on are visited, so this is cheaper than
  /// the dense derivatives times P. No heap allocation.
  void evaluateAlong(double t, const Eigen::Ref<const Eigen::MatrixXd>& P,
                     Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                     Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::MatrixXd> dq,
                     Eigen::Ref<Eigen::MatrixXd> dqd, Eigen::Ref<Eigen::MatrixXd> dqdd) const;

  /// Exact max and min of q, q̇, q̈ per joint (joints() entries) over [0, duration()].
  /// Candidates per segment: both ends, the real roots in (0, T_k) of the time derivative of the
  /// quantity, and the roots of its second derivative (harmless extras). Roots are isolated by
  /// recursion on derivatives (between consecutive critical points a polynomial is monotone) and
  /// refined by bisection to machine precision, so values are exact to round-off.
  ///
  /// gradient (envelope theorem): the extremum is F(p) = f_k(τ*(p); p) in the segment's local
  /// time τ. At an interior critical point f_k'(τ*) = 0, so dF/dp = ∂f_k/∂p at fixed τ* — the
  /// segment's start time t_k does not enter (the extremum moves with its segment). At the
  /// segment end τ* = T_k the argument moves with T_k, so f_k'(T_k) is added to dF/dT_k. At a tie
  /// between candidates (max is non-smooth there) the gradient is the first candidate's, a
  /// one-sided derivative.
  std::vector<JointExtrema> jointExtrema() const;
  /// As above, into out; no heap allocation when out already has the right shape (the NLP
  /// hot path: keep one vector per thread and pass it again).
  void jointExtrema(std::vector<JointExtrema>& out) const;

 private:
  // Per (segment, joint): coefficients and their derivative w.r.t. the joint's local parameters
  // [via_q(j, 0..m_p-1), via_qd(j, 0..m_p-1), q_goal(j), T_0..T_mp] (3 m_p + 2 entries): a joint's
  // motion depends on no other joint's parameters, so storing the dense n x P form is wasteful.
  struct SegmentPolynomial {
    Coefficients a;
    Eigen::Matrix<double, 6, Eigen::Dynamic> da;  // 6 x localCount()
  };

  int localCount() const { return 3 * layout_.via_points + 2; }
  int globalIndex(int joint, int local) const;
  const SegmentPolynomial& poly(int segment, int joint) const {
    return polys_[static_cast<std::size_t>(segment * layout_.joints + joint)];
  }
  void buildJoint(int joint);
  // evaluate(t, q, qd, qdd), then visit(j, col, ∂q_j/∂p_col, ∂q̇_j/∂p_col, ∂q̈_j/∂p_col) for
  // every non-zero derivative (a column may be visited more than once: the terms add up).
  template <class Visit>
  void visitDerivatives(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                        Eigen::Ref<Eigen::VectorXd> qdd, const Visit& visit) const;

  TrajectoryParameters params_;
  TrajectoryParameterLayout layout_;
  std::vector<double> starts_;  // segments() + 1 entries: t_0 = 0 .. t_{m_p+1} = duration()
  std::vector<SegmentPolynomial> polys_;  // segment-major, joint-fastest
};

}  // namespace flexplan
