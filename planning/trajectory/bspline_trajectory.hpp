#pragma once
// Joint-space rest-to-rest trajectory as a clamped uniform B-spline. n = number of joints,
// p = degree (3..7, default 5), N = control points per joint, M = N - 6 interior (free) points.
//
// Knots (N + p + 1 of them), clamped and uniform on [0, T], interior spacing h = T / (N - p):
//   u_0 = ... = u_p = 0,   u_{p+k} = k h (k = 0..N-p),   u_N = ... = u_{N+p} = T.
// The N - p knot spans [u_{p+k}, u_{p+k+1}), k = 0..N-p-1, are the spans of this class (span k;
// the last one is closed). Motion of joint j: q_j(t) = Σ_i N_{i,p}(t) c_{j,i}, i = 0..N-1, with
// the Cox–de Boor basis N_{i,p} (non-negative, Σ_i N_{i,p} = 1, N_{i,p} = 0 outside
// [u_i, u_{i+p+1}): at time t in span k only c_k .. c_{k+p} act).
//
// Rest to rest is built in. A clamped spline starts at c_0 and leaves it with
// q'(0) = p (c_1 - c_0) / u_{p+1}, and q''(0) is a combination of c_1 - c_0 and c_2 - c_1; so
// q(0) = q_start, q̇(0) = 0, q̈(0) = 0 hold exactly when c_0 = c_1 = c_2 = q_start, and likewise
// c_{N-3} = c_{N-2} = c_{N-1} = q_goal at t = T. The remaining points c_3 .. c_{N-4} are free.
// N >= max(p + 1, 6): p + 1 for a valid clamped knot vector, 6 for the two fixed triples. With
// N = 6 (p <= 5) the only free point is q_goal itself (the goal triple); p = 5, N = 6 is the
// quintic rest-to-rest polynomial q_start + (q_goal - q_start)(10 s³ - 15 s⁴ + 6 s⁵), s = t/T.
//
// Parameter vector x (size parameterCount() = n M + n + 1), joint-fastest blocks:
//   [ interior : c_{3+k} of joints 0..n-1 for k = 0, then k = 1, ...   (n M)
//     q_goal   : joints 0..n-1                                          (n)
//     T        : the duration                                           (1) ]
// q_start is not a parameter (the start is fixed); T is always in x (a caller holding it fixed
// just does not vary it). BSplineParameterLayout gives the indices.
//
// Derivatives. At fixed t, ∂q^{(r)}/∂c_i = N^{(r)}_{i,p}(t): only the p + 1 points acting in
// t's span have one (local support, BSplineSpanSupport), q_goal gets the sum over the goal
// triple, and since the knots scale with T, q^{(r)}(t) = T^{-r} F^{(r)}(t/T) gives
//   ∂q^{(r)}/∂T = -(r q^{(r)} + t q^{(r+1)}) / T    (r = 0, 1, 2; the jerk q⁽³⁾ enters q̈'s).
// q, q̇, q̈ are continuous (C^{p-1}); the jerk jumps at knots for p = 3, and so does ∂q̈/∂T
// (at a knot the derivatives are those of the span spanAt(t) holding it). At t = T, ∂q̈/∂T =
// -jerk(T) is one-sided (T growing): for t > T the motion rests and every T derivative is 0.
//
// Hull points (exact, per span limits). The r-th time derivative is a clamped B-spline of degree
// p - r on the knots without their first and last r, with control points
//   P_0 = c,  P_r,i = (p - r + 1) (P_{r-1},i+1 - P_{r-1},i) / (u_{i+p+1} - u_{i+r}),
//   i = 0 .. N - r - 1.
// In span k the points P_r,k .. P_r,k+p-r act, with non-negative weights summing to one, so
// q^{(r)} stays inside their convex hull (min/max): a conservative bound, exact to evaluate.
// Hence lo <= P_r,i <= hi for every i is a SUFFICIENT (not necessary) condition for
// lo <= q^{(r)}(t) <= hi on all of [0, T]. In normalized time s = t/T the points are
// T^r P_r = H_r c with a constant (N - r) x N matrix H_r (hullMatrix), and c_j is an affine
// function of (interior(:, j), q_goal(j)) with q_start(j) as the constant, so at fixed T the
// hull constraints are linear in x; a velocity limit |P_1| <= v_max with free T, written as
// -v_max T <= H_1 c <= v_max T, is linear in all of x.
//
// Outside the motion: t < 0 is the start at rest, t > T the goal at rest (q = q_goal, every
// time derivative 0; then only ∂q/∂q_goal = I is non-zero). t = 0 and t = T give q_start and
// q_goal with zero velocity and acceleration exactly (bit for bit).
#include <vector>

#include <Eigen/Core>

namespace flexplan {

/// Shape of the spline: degree and number of control points per joint.
struct BSplineTrajectoryOptions {
  int degree = 5;          ///< p, 3..7
  int control_points = 8;  ///< N per joint, >= max(p + 1, 6)

  int interiorPoints() const { return control_points - 6; }
  /// Throws std::invalid_argument naming the field, the expected range and the actual value.
  void validate() const;
};

/// Plain values of one B-spline trajectory. Units: rad, s.
struct BSplineTrajectoryParameters {
  Eigen::VectorXd q_start;   ///< n, start (at rest; fixes c_0 = c_1 = c_2)
  Eigen::MatrixXd interior;  ///< n x M, the free points c_3 .. c_{N-4} (0x0 is taken as M = 0)
  Eigen::VectorXd q_goal;    ///< n, goal (at rest; c_{N-3} = c_{N-2} = c_{N-1})
  double duration = 1.0;     ///< T > 0

  int joints() const { return static_cast<int>(q_start.size()); }
  /// Validates options first, then throws std::invalid_argument naming the field, the expected
  /// and the actual dimensions (or the offending value): n >= 1, interior n x (N - 6), q_goal n,
  /// entries finite, T finite and > 0.
  void validate(const BSplineTrajectoryOptions& options) const;
};

/// Where each quantity sits in the parameter vector x (see the file comment for the order).
struct BSplineParameterLayout {
  int joints = 0;           ///< n
  int interior_points = 0;  ///< M = N - 6

  int size() const { return joints * interior_points + joints + 1; }
  int interior(int point, int joint) const { return point * joints + joint; }
  int goal(int joint) const { return joints * interior_points + joint; }
  int duration() const { return joints * interior_points + joints; }

  /// x from the parameters (q_start is dropped). Throws on a shape mismatch.
  Eigen::VectorXd pack(const BSplineTrajectoryParameters& params) const;
  /// The parameters from x (size()) and the fixed start (joints). Throws on a size mismatch.
  BSplineTrajectoryParameters unpack(const Eigen::VectorXd& x,
                                     const Eigen::VectorXd& q_start) const;
};

/// The parameters joint j's q, q̇, q̈ depend on in one span, in entry order: the interior points
/// first_interior .. first_interior + interior_count - 1 (of joint j), then q_goal(j) if goal,
/// then T. The same pattern for every joint. Any other parameter has derivative exactly 0.
struct BSplineSpanSupport {
  int span = 0;            ///< k, 0 .. spanCount() - 1
  int first_point = 0;     ///< k: the acting control points are c_k .. c_{k+p}
  int first_interior = 0;  ///< first acting interior point (index into interior's columns)
  int interior_count = 0;
  bool goal = false;  ///< a point of the goal triple acts

  int size() const { return interior_count + (goal ? 1 : 0) + 1; }
};

/// Derivatives at one time in local-support form: for joint j and entry e < support.size(),
/// column(j, e) is the parameter index and dq(j, e), dqd(j, e), dqdd(j, e) the derivatives of
/// q_j, q̇_j, q̈_j with respect to it. Capacity p + 3 columns; make it once with
/// BSplineTrajectory::makeLocalJacobian() and reuse it.
struct BSplineLocalJacobian {
  BSplineSpanSupport support;
  Eigen::MatrixXi column;         ///< n x (p + 3)
  Eigen::MatrixXd dq, dqd, dqdd;  ///< n x (p + 3)
};

class BSplineTrajectory {
 public:
  static constexpr int kMinDegree = 3;
  static constexpr int kMaxDegree = 7;
  /// Orders of hullPoints() and basisAt(): 0 (position) .. 3 (jerk).
  static constexpr int kMaxOrder = 3;

  /// Validates (std::invalid_argument) and builds the knots, control points and hull points.
  BSplineTrajectory(const BSplineTrajectoryOptions& options,
                    const BSplineTrajectoryParameters& params);

  int joints() const { return layout_.joints; }
  int degree() const { return options_.degree; }
  int controlPointCount() const { return options_.control_points; }            ///< N
  int spanCount() const { return options_.control_points - options_.degree; }  ///< N - p
  double duration() const { return params_.duration; }
  const BSplineTrajectoryOptions& options() const { return options_; }
  const BSplineTrajectoryParameters& parameters() const { return params_; }
  const BSplineParameterLayout& layout() const { return layout_; }
  int parameterCount() const { return layout_.size(); }
  /// u_i in seconds, i = 0 .. N + p.
  double knot(int i) const;
  /// c, n x N (column i is c_i of every joint).
  const Eigen::MatrixXd& controlPoints() const { return hull_[0]; }

  /// The span holding t (clamped to [0, T]): k with u_{p+k} <= t < u_{p+k+1}, the last closed.
  int spanAt(double t) const;
  /// Local support of span k (see BSplineSpanSupport); throws std::out_of_range.
  BSplineSpanSupport support(int span) const;
  /// The parameter indices joint j depends on in span k, in entry order (allocates; for setup).
  std::vector<int> supportColumns(int span, int joint) const;

  /// Time derivatives of the p + 1 basis functions acting at t (clamped to [0, T]):
  /// ders(r, a) = d^r N_{first + a, p} / dt^r, r = 0..3; ders is 4 x (p + 1). Returns first
  /// (= spanAt(t)). No heap allocation.
  int basisAt(double t, Eigen::Ref<Eigen::MatrixXd> ders) const;

  /// q, qd, qdd (n each) at time t (see the file comment outside [0, T]). No heap allocation.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const;
  /// As above, plus the jerk qddd (n; where it jumps at a knot, the value of the span starting
  /// there, and at T the left limit).
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::VectorXd> qddd) const;

  /// A local Jacobian workspace of the right capacity.
  BSplineLocalJacobian makeLocalJacobian() const;
  /// As evaluate(), plus the exact derivatives w.r.t. x in local-support form (the support of
  /// spanAt(t); outside [0, T] the same entries, all zero except ∂q/∂q_goal = 1 after the end).
  /// No heap allocation when out comes from makeLocalJacobian().
  void evaluateLocal(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                     Eigen::Ref<Eigen::VectorXd> qdd, BSplineLocalJacobian& out) const;
  /// Dense form: dq_dp, dqd_dp, dqdd_dp are n x parameterCount(). No heap allocation.
  void evaluateWithDerivatives(double t, Eigen::Ref<Eigen::VectorXd> q,
                               Eigen::Ref<Eigen::VectorXd> qd, Eigen::Ref<Eigen::VectorXd> qdd,
                               Eigen::Ref<Eigen::MatrixXd> dq_dp,
                               Eigen::Ref<Eigen::MatrixXd> dqd_dp,
                               Eigen::Ref<Eigen::MatrixXd> dqdd_dp) const;
  /// Along d directions P (parameterCount() x d): dq = (∂q/∂x) P, dqd, dqdd likewise (n x d),
  /// visiting only the supported parameters (what a sensitivity integration needs). No heap
  /// allocation.
  void evaluateAlong(double t, const Eigen::Ref<const Eigen::MatrixXd>& P,
                     Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                     Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::MatrixXd> dq,
                     Eigen::Ref<Eigen::MatrixXd> dqd, Eigen::Ref<Eigen::MatrixXd> dqdd) const;

  /// The order-r hull points in time units, n x (N - r), r = 0..3: P_r(j, i) (see the file
  /// comment; r = 0 is controlPoints(), 1 velocity, 2 acceleration, 3 jerk).
  const Eigen::MatrixXd& hullPoints(int order) const;
  /// The constant (N - r) x N matrix H_r with T^r P_r(j, :)ᵀ = H_r c_jᵀ.
  const Eigen::MatrixXd& hullMatrix(int order) const;
  /// d vec(P_r) / dx: row i n + j (point-major, joint fastest) holds ∂P_r(j, i)/∂x,
  /// (n (N - r)) x parameterCount(). The interior and goal columns are T^{-r} times constant
  /// entries of H_r; the T column is -r P_r / T. Allocates (for setting up constraints).
  Eigen::MatrixXd hullJacobian(int order) const;
  /// Per joint, min and max (n each) of the order-r hull points acting in span k: bounds on
  /// q^{(r)} over that span (conservative, see the file comment).
  void hullBounds(int order, int span, Eigen::Ref<Eigen::VectorXd> lo,
                  Eigen::Ref<Eigen::VectorXd> hi) const;

 private:
  struct Basis;
  void computeBasis(double t, Basis& b) const;
  // evaluate() at t into q, qd, qdd (and the jerk into qddd[0..n) unless null), then
  // visit(j, entry, column, ∂q_j, ∂q̇_j, ∂q̈_j) for every entry of the support (a column appears
  // once per joint).
  template <class Visit>
  void visitDerivatives(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                        Eigen::Ref<Eigen::VectorXd> qdd, const Visit& visit, double* qddd) const;
  void checkOrder(int order, const char* function) const;

  BSplineTrajectoryOptions options_;
  BSplineTrajectoryParameters params_;
  BSplineParameterLayout layout_;
  std::vector<double> knots_;                 // normalized (s = t/T), N + p + 1
  std::vector<Eigen::MatrixXd> hull_;         // r = 0..3: n x (N - r), time units
  std::vector<Eigen::MatrixXd> hull_matrix_;  // r = 0..3: (N - r) x N
};

}  // namespace flexplan
