#include "planning/trajectory/bspline_trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flexplan {
// Own names: the layer is compiled as one unity batch with the other trajectory sources.
namespace bspline_checks {

constexpr int kFixedPoints = 6;  // the start triple and the goal triple

std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

void requireShape(const char* field, const char* meaning, Eigen::Index rows, Eigen::Index cols,
                  Eigen::Index want_rows, Eigen::Index want_cols) {
  if (rows == want_rows && cols == want_cols) return;
  throw std::invalid_argument(std::string("BSplineTrajectoryParameters.") + field + ": expected " +
                              shape(want_rows, want_cols) + " (" + meaning + "), got " +
                              shape(rows, cols));
}

void requireFinite(const char* field, const Eigen::MatrixXd& m) {
  if (!m.allFinite())
    throw std::invalid_argument(std::string("BSplineTrajectoryParameters.") + field +
                                ": all entries must be finite");
}

void requireSize(const char* function, const char* what, Eigen::Index size, Eigen::Index want) {
  if (size == want) return;
  throw std::invalid_argument(std::string("BSplineTrajectory::") + function + ": " + what +
                              " expected size " + std::to_string(want) + ", got " +
                              std::to_string(size));
}

void requireMatrix(const char* function, const char* what, const char* meaning, Eigen::Index rows,
                   Eigen::Index cols, Eigen::Index want_rows, Eigen::Index want_cols) {
  if (rows == want_rows && cols == want_cols) return;
  throw std::invalid_argument(std::string("BSplineTrajectory::") + function + ": " + what +
                              " expected " + shape(want_rows, want_cols) + " (" + meaning +
                              "), got " + shape(rows, cols));
}

}  // namespace bspline_checks

// ------------------------------------------------------------------ options and parameters

void BSplineTrajectoryOptions::validate() const {
  if (degree < BSplineTrajectory::kMinDegree || degree > BSplineTrajectory::kMaxDegree)
    throw std::invalid_argument("BSplineTrajectoryOptions.degree: expected " +
                                std::to_string(BSplineTrajectory::kMinDegree) + ".." +
                                std::to_string(BSplineTrajectory::kMaxDegree) + ", got " +
                                std::to_string(degree));
  const int minimum = std::max(degree + 1, bspline_checks::kFixedPoints);
  if (control_points < minimum)
    throw std::invalid_argument(
        "BSplineTrajectoryOptions.control_points: expected >= " + std::to_string(minimum) +
        " (max(degree + 1, 6): a clamped knot vector and the fixed start and goal triples) for "
        "degree " +
        std::to_string(degree) + ", got " + std::to_string(control_points));
}

void BSplineTrajectoryParameters::validate(const BSplineTrajectoryOptions& options) const {
  options.validate();
  const Eigen::Index n = q_start.size();
  if (n < 1)
    throw std::invalid_argument(
        "BSplineTrajectoryParameters.q_start: expected n >= 1 joints, got 0");
  const Eigen::Index m = options.interiorPoints();
  // A default (0x0) matrix is accepted for M = 0, so callers need not shape empty interiors.
  if (!(m == 0 && interior.rows() == 0 && interior.cols() == 0))
    bspline_checks::requireShape("interior", "n x (control_points - 6)", interior.rows(),
                                 interior.cols(), n, m);
  bspline_checks::requireShape("q_goal", "n", q_goal.size(), 1, n, 1);
  bspline_checks::requireFinite("q_start", q_start);
  bspline_checks::requireFinite("interior", interior);
  bspline_checks::requireFinite("q_goal", q_goal);
  if (!(std::isfinite(duration) && duration > 0.0))
    throw std::invalid_argument("BSplineTrajectoryParameters.duration: expected finite > 0, got " +
                                std::to_string(duration));
}

Eigen::VectorXd BSplineParameterLayout::pack(const BSplineTrajectoryParameters& params) const {
  if (params.joints() != joints || params.q_goal.size() != joints ||
      !(params.interior.cols() == interior_points &&
        (params.interior.rows() == joints || interior_points == 0)))
    throw std::invalid_argument(
        "BSplineParameterLayout::pack: expected n = " + std::to_string(joints) + ", M = " +
        std::to_string(interior_points) + " (q_start, q_goal n; interior n x M), got q_start " +
        std::to_string(params.q_start.size()) + ", q_goal " + std::to_string(params.q_goal.size()) +
        ", interior " + bspline_checks::shape(params.interior.rows(), params.interior.cols()));
  Eigen::VectorXd x(size());
  for (int k = 0; k < interior_points; ++k)
    for (int j = 0; j < joints; ++j) x(interior(k, j)) = params.interior(j, k);
  for (int j = 0; j < joints; ++j) x(goal(j)) = params.q_goal(j);
  x(duration()) = params.duration;
  return x;
}

BSplineTrajectoryParameters BSplineParameterLayout::unpack(const Eigen::VectorXd& x,
                                                           const Eigen::VectorXd& q_start) const {
  if (x.size() != size())
    throw std::invalid_argument("BSplineParameterLayout::unpack: x expected size " +
                                std::to_string(size()) + ", got " + std::to_string(x.size()));
  if (q_start.size() != joints)
    throw std::invalid_argument("BSplineParameterLayout::unpack: q_start expected size " +
                                std::to_string(joints) + ", got " + std::to_string(q_start.size()));
  BSplineTrajectoryParameters params;
  params.q_start = q_start;
  params.interior.resize(joints, interior_points);
  for (int k = 0; k < interior_points; ++k)
    for (int j = 0; j < joints; ++j) params.interior(j, k) = x(interior(k, j));
  params.q_goal.resize(joints);
  for (int j = 0; j < joints; ++j) params.q_goal(j) = x(goal(j));
  params.duration = x(duration());
  return params;
}

// ------------------------------------------------------------------ BSplineTrajectory

// The basis at one time, on the stack (no heap on the hot path).
struct BSplineTrajectory::Basis {
  static constexpr int kSize = kMaxDegree + 1;
  int span = 0;  // k; the knot-vector span index is p + k
  // tri[d][b] = N_{p+k-d+b, d}(s), d = 0..p: every non-zero basis function of every degree.
  std::array<std::array<double, kSize>, kSize> tri{};
  // ders[r][a] = d^r N_{k+a, p} / dt^r (time units), r = 0..3, a = 0..p.
  std::array<std::array<double, kSize>, kMaxOrder + 1> ders{};
};

BSplineTrajectory::BSplineTrajectory(const BSplineTrajectoryOptions& options,
                                     const BSplineTrajectoryParameters& params)
    : options_(options), params_(params) {
  params_.validate(options_);
  const int n = params_.joints();
  const int p = options_.degree;
  const int N = options_.control_points;
  const int M = options_.interiorPoints();
  layout_ = BSplineParameterLayout{n, M};
  if (M == 0) params_.interior.resize(n, 0);  // normalise the accepted 0x0 shape

  // Normalized clamped uniform knots; u_{p+k} = k / (N - p) exactly at both ends.
  knots_.assign(static_cast<std::size_t>(N + p + 1), 0.0);
  for (int i = 0; i <= N + p; ++i) {
    const int k = std::clamp(i - p, 0, N - p);
    knots_[static_cast<std::size_t>(i)] = k == N - p ? 1.0 : static_cast<double>(k) / (N - p);
  }

  // Control points: the start triple, the interior, the goal triple.
  Eigen::MatrixXd c(n, N);
  for (int i = 0; i < 3; ++i) {
    c.col(i) = params_.q_start;
    c.col(N - 1 - i) = params_.q_goal;
  }
  for (int k = 0; k < M; ++k) c.col(3 + k) = params_.interior.col(k);

  // Hull points by repeated differences (so the zero end velocities and accelerations are exact
  // zeros), and the same linear maps as matrices on normalized time.
  const double T = params_.duration;
  hull_.assign(kMaxOrder + 1, Eigen::MatrixXd());
  hull_matrix_.assign(kMaxOrder + 1, Eigen::MatrixXd());
  hull_[0] = c;
  hull_matrix_[0] = Eigen::MatrixXd::Identity(N, N);
  for (int r = 1; r <= kMaxOrder; ++r) {
    const int count = N - r;
    Eigen::MatrixXd& P = hull_[static_cast<std::size_t>(r)];
    const Eigen::MatrixXd& prev = hull_[static_cast<std::size_t>(r - 1)];
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(count, count + 1);
    P.resize(n, count);
    for (int i = 0; i < count; ++i) {
      const double w = (p - r + 1) / (knots_[static_cast<std::size_t>(i + p + 1)] -
                                      knots_[static_cast<std::size_t>(i + r)]);  // normalized
      D(i, i) = -w;
      D(i, i + 1) = w;
      P.col(i) = (w / T) * (prev.col(i + 1) - prev.col(i));
    }
    hull_matrix_[static_cast<std::size_t>(r)] = D * hull_matrix_[static_cast<std::size_t>(r - 1)];
  }
}

double BSplineTrajectory::knot(int i) const {
  const int last = options_.control_points + options_.degree;
  if (i < 0 || i > last)
    throw std::out_of_range("BSplineTrajectory::knot: index " + std::to_string(i) + " not in [0, " +
                            std::to_string(last) + "]");
  return knots_[static_cast<std::size_t>(i)] * params_.duration;
}

int BSplineTrajectory::spanAt(double t) const {
  const int spans = spanCount();
  if (!(t > 0.0)) return 0;
  if (t >= duration()) return spans - 1;
  const int k = static_cast<int>(std::floor(t / duration() * spans));
  return std::clamp(k, 0, spans - 1);
}

BSplineSpanSupport BSplineTrajectory::support(int span) const {
  if (span < 0 || span >= spanCount())
    throw std::out_of_range("BSplineTrajectory::support: span " + std::to_string(span) +
                            " not in [0, " + std::to_string(spanCount() - 1) + "]");
  const int p = degree();
  const int N = controlPointCount();
  BSplineSpanSupport s;
  s.span = span;
  s.first_point = span;
  const int lo = std::max(span, 3);
  const int hi = std::min(span + p, N - 4);
  s.first_interior = lo - 3;
  s.interior_count = std::max(0, hi - lo + 1);
  if (s.interior_count == 0) s.first_interior = 0;
  s.goal = span + p >= N - 3;
  return s;
}

std::vector<int> BSplineTrajectory::supportColumns(int span, int joint) const {
  const BSplineSpanSupport s = support(span);
  if (joint < 0 || joint >= joints())
    throw std::out_of_range("BSplineTrajectory::supportColumns: joint " + std::to_string(joint) +
                            " not in [0, " + std::to_string(joints() - 1) + "]");
  std::vector<int> columns;
  columns.reserve(static_cast<std::size_t>(s.size()));
  for (int e = 0; e < s.interior_count; ++e)
    columns.push_back(layout_.interior(s.first_interior + e, joint));
  if (s.goal) columns.push_back(layout_.goal(joint));
  columns.push_back(layout_.duration());
  return columns;
}

// Cox–de Boor: the triangle of non-zero basis functions of degrees 0..p on the span, then the
// derivatives of the degree-p ones as combinations of lower-degree ones,
//   d^r N_{i,p} / ds^r = p! / (p - r)! Σ_{j=0..r} α_{r,j} N_{i+j, p-r},
//   α_{0,0} = 1,  α_{r,j} = (α_{r-1,j} - α_{r-1,j-1}) / (u_{i+j+p-r+1} - u_{i+j})
// (out-of-range α are 0; a zero knot difference belongs to a basis function that vanishes
// identically, whose α is set to 0).
void BSplineTrajectory::computeBasis(double t, Basis& b) const {
  const int p = degree();
  const double T = duration();
  const double s = std::clamp(t / T, 0.0, 1.0);
  const int k = spanAt(t);
  const int I = p + k;
  const auto U = [this](int i) { return knots_[static_cast<std::size_t>(i)]; };
  b.span = k;
  b.tri[0][0] = 1.0;
  for (int d = 1; d <= p; ++d) {
    for (int a = 0; a <= d; ++a) {
      const int i = I - d + a;
      double v = 0.0;
      if (a >= 1)
        v += (s - U(i)) / (U(i + d) - U(i)) *
             b.tri[static_cast<std::size_t>(d - 1)][static_cast<std::size_t>(a - 1)];
      if (a <= d - 1)
        v += (U(i + d + 1) - s) / (U(i + d + 1) - U(i + 1)) *
             b.tri[static_cast<std::size_t>(d - 1)][static_cast<std::size_t>(a)];
      b.tri[static_cast<std::size_t>(d)][static_cast<std::size_t>(a)] = v;
    }
  }
  const auto tri = [&b](int d, int a) {
    return (a < 0 || a > d) ? 0.0 : b.tri[static_cast<std::size_t>(d)][static_cast<std::size_t>(a)];
  };
  for (int a = 0; a <= p; ++a) {
    const int i = k + a;
    b.ders[0][static_cast<std::size_t>(a)] = tri(p, a);
    std::array<double, kMaxOrder + 1> prev{1.0, 0.0, 0.0, 0.0};
    std::array<double, kMaxOrder + 1> cur{};
    double factor = 1.0;
    double time_scale = 1.0;
    for (int r = 1; r <= kMaxOrder; ++r) {
      factor *= p - r + 1;
      time_scale /= T;
      double sum = 0.0;
      for (int j = 0; j <= r; ++j) {
        const double num = (j <= r - 1 ? prev[static_cast<std::size_t>(j)] : 0.0) -
                           (j >= 1 ? prev[static_cast<std::size_t>(j - 1)] : 0.0);
        const double den = U(i + j + p - r + 1) - U(i + j);
        cur[static_cast<std::size_t>(j)] = den != 0.0 ? num / den : 0.0;
        sum += cur[static_cast<std::size_t>(j)] * tri(p - r, a + j - r);
      }
      b.ders[static_cast<std::size_t>(r)][static_cast<std::size_t>(a)] = factor * sum * time_scale;
      prev = cur;
    }
  }
}

int BSplineTrajectory::basisAt(double t, Eigen::Ref<Eigen::MatrixXd> ders) const {
  bspline_checks::requireMatrix("basisAt", "ders", "4 x (degree + 1)", ders.rows(), ders.cols(),
                                kMaxOrder + 1, degree() + 1);
  Basis b;
  computeBasis(t, b);
  for (int r = 0; r <= kMaxOrder; ++r)
    for (int a = 0; a <= degree(); ++a)
      ders(r, a) = b.ders[static_cast<std::size_t>(r)][static_cast<std::size_t>(a)];
  return b.span;
}

void BSplineTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                                 Eigen::Ref<Eigen::VectorXd> qd,
                                 Eigen::Ref<Eigen::VectorXd> qdd) const {
  visitDerivatives(
      t, q, qd, qdd, [](int, int, int, double, double, double) {}, nullptr);
}

void BSplineTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                                 Eigen::Ref<Eigen::VectorXd> qd, Eigen::Ref<Eigen::VectorXd> qdd,
                                 Eigen::Ref<Eigen::VectorXd> qddd) const {
  bspline_checks::requireSize("evaluate", "qddd", qddd.size(), joints());
  visitDerivatives(
      t, q, qd, qdd, [](int, int, int, double, double, double) {}, qddd.data());
}

template <class Visit>
void BSplineTrajectory::visitDerivatives(double t, Eigen::Ref<Eigen::VectorXd> q,
                                         Eigen::Ref<Eigen::VectorXd> qd,
                                         Eigen::Ref<Eigen::VectorXd> qdd, const Visit& visit,
                                         double* qddd) const {
  const int n = joints();
  if (q.size() != n || qd.size() != n || qdd.size() != n)
    throw std::invalid_argument("BSplineTrajectory::evaluate: q, qd, qdd expected size " +
                                std::to_string(n) + ", got " + std::to_string(q.size()) + ", " +
                                std::to_string(qd.size()) + ", " + std::to_string(qdd.size()));
  const BSplineSpanSupport sup = support(spanAt(t));
  const int goal_entry = sup.interior_count;
  const int duration_entry = sup.interior_count + (sup.goal ? 1 : 0);
  if (t < 0.0 || t > duration()) {  // at rest outside the motion
    const bool after = t > duration();
    q = after ? params_.q_goal : params_.q_start;
    qd.setZero();
    qdd.setZero();
    if (qddd) std::fill(qddd, qddd + n, 0.0);
    for (int j = 0; j < n; ++j) {
      for (int e = 0; e < sup.interior_count; ++e)
        visit(j, e, layout_.interior(sup.first_interior + e, j), 0.0, 0.0, 0.0);
      if (sup.goal) visit(j, goal_entry, layout_.goal(j), after ? 1.0 : 0.0, 0.0, 0.0);
      visit(j, duration_entry, layout_.duration(), 0.0, 0.0, 0.0);
    }
    return;
  }

  Basis b;
  computeBasis(t, b);
  const int p = degree();
  const int N = controlPointCount();
  const int k = b.span;
  const auto& tri = b.tri;
  const auto& ders = b.ders;
  // The goal triple's summed basis derivatives (the same for every joint).
  std::array<double, 3> goal{0.0, 0.0, 0.0};
  for (int a = std::max(0, N - 3 - k); a <= p; ++a)
    for (int r = 0; r < 3; ++r)
      goal[static_cast<std::size_t>(r)] +=
          ders[static_cast<std::size_t>(r)][static_cast<std::size_t>(a)];
  const double T = duration();

  for (int j = 0; j < n; ++j) {
    // Values from the hull points: q^{(r)} = Σ_b N_{k+r+b, p-r}(t) P_r,k+b.
    double v[kMaxOrder + 1];
    for (int r = 0; r <= kMaxOrder; ++r) {
      const Eigen::MatrixXd& P = hull_[static_cast<std::size_t>(r)];
      const auto& row = tri[static_cast<std::size_t>(p - r)];
      double sum = 0.0;
      for (int a = 0; a <= p - r; ++a) sum += row[static_cast<std::size_t>(a)] * P(j, k + a);
      v[r] = sum;
    }
    q(j) = v[0];
    qd(j) = v[1];
    qdd(j) = v[2];
    if (qddd) qddd[j] = v[3];
    for (int e = 0; e < sup.interior_count; ++e) {
      const int m = sup.first_interior + e;
      const auto a = static_cast<std::size_t>(3 + m - k);
      visit(j, e, layout_.interior(m, j), ders[0][a], ders[1][a], ders[2][a]);
    }
    if (sup.goal) visit(j, goal_entry, layout_.goal(j), goal[0], goal[1], goal[2]);
    // Knots scale with T: ∂q^{(r)}/∂T = -(r q^{(r)} + t q^{(r+1)}) / T.
    visit(j, duration_entry, layout_.duration(), -t * v[1] / T, -(v[1] + t * v[2]) / T,
          -(2.0 * v[2] + t * v[3]) / T);
  }
}

BSplineLocalJacobian BSplineTrajectory::makeLocalJacobian() const {
  const int capacity = degree() + 3;
  BSplineLocalJacobian out;
  out.column = Eigen::MatrixXi::Zero(joints(), capacity);
  out.dq = Eigen::MatrixXd::Zero(joints(), capacity);
  out.dqd = Eigen::MatrixXd::Zero(joints(), capacity);
  out.dqdd = Eigen::MatrixXd::Zero(joints(), capacity);
  return out;
}

void BSplineTrajectory::evaluateLocal(double t, Eigen::Ref<Eigen::VectorXd> q,
                                      Eigen::Ref<Eigen::VectorXd> qd,
                                      Eigen::Ref<Eigen::VectorXd> qdd,
                                      BSplineLocalJacobian& out) const {
  const int capacity = degree() + 3;
  if (out.column.rows() != joints() || out.column.cols() != capacity || out.dq.rows() != joints() ||
      out.dq.cols() != capacity || out.dqd.rows() != joints() || out.dqd.cols() != capacity ||
      out.dqdd.rows() != joints() || out.dqdd.cols() != capacity)
    throw std::invalid_argument(
        "BSplineTrajectory::evaluateLocal: out expected n x (degree + 3) = " +
        bspline_checks::shape(joints(), capacity) +
        " matrices (from makeLocalJacobian()), got column " +
        bspline_checks::shape(out.column.rows(), out.column.cols()) + ", dq " +
        bspline_checks::shape(out.dq.rows(), out.dq.cols()) + ", dqd " +
        bspline_checks::shape(out.dqd.rows(), out.dqd.cols()) + ", dqdd " +
        bspline_checks::shape(out.dqdd.rows(), out.dqdd.cols()));
  out.support = support(spanAt(t));
  visitDerivatives(
      t, q, qd, qdd,
      [&](int j, int e, int col, double dq, double dqd, double dqdd) {
        out.column(j, e) = col;
        out.dq(j, e) = dq;
        out.dqd(j, e) = dqd;
        out.dqdd(j, e) = dqdd;
      },
      nullptr);
}

void BSplineTrajectory::evaluateWithDerivatives(double t, Eigen::Ref<Eigen::VectorXd> q,
                                                Eigen::Ref<Eigen::VectorXd> qd,
                                                Eigen::Ref<Eigen::VectorXd> qdd,
                                                Eigen::Ref<Eigen::MatrixXd> dq_dp,
                                                Eigen::Ref<Eigen::MatrixXd> dqd_dp,
                                                Eigen::Ref<Eigen::MatrixXd> dqdd_dp) const {
  const int n = joints();
  const int np = parameterCount();
  for (const auto* d : {&dq_dp, &dqd_dp, &dqdd_dp})
    bspline_checks::requireMatrix("evaluateWithDerivatives", "derivative matrices",
                                  "n x parameterCount()", d->rows(), d->cols(), n, np);
  dq_dp.setZero();
  dqd_dp.setZero();
  dqdd_dp.setZero();
  visitDerivatives(
      t, q, qd, qdd,
      [&](int j, int, int col, double dq, double dqd, double dqdd) {
        dq_dp(j, col) = dq;
        dqd_dp(j, col) = dqd;
        dqdd_dp(j, col) = dqdd;
      },
      nullptr);
}

void BSplineTrajectory::evaluateAlong(double t, const Eigen::Ref<const Eigen::MatrixXd>& P,
                                      Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                      Eigen::Ref<Eigen::VectorXd> qdd,
                                      Eigen::Ref<Eigen::MatrixXd> dq,
                                      Eigen::Ref<Eigen::MatrixXd> dqd,
                                      Eigen::Ref<Eigen::MatrixXd> dqdd) const {
  const int n = joints();
  const Eigen::Index d = P.cols();
  if (P.rows() != parameterCount())
    throw std::invalid_argument("BSplineTrajectory::evaluateAlong: P expected " +
                                std::to_string(parameterCount()) +
                                " rows (parameterCount()), got " + std::to_string(P.rows()));
  for (const auto* m : {&dq, &dqd, &dqdd})
    bspline_checks::requireMatrix("evaluateAlong", "derivative matrices", "n x P.cols()", m->rows(),
                                  m->cols(), n, d);
  dq.setZero();
  dqd.setZero();
  dqdd.setZero();
  visitDerivatives(
      t, q, qd, qdd,
      [&](int j, int, int col, double cq, double cqd, double cqdd) {
        for (Eigen::Index c = 0; c < d; ++c) {
          const double v = P(col, c);
          dq(j, c) += cq * v;
          dqd(j, c) += cqd * v;
          dqdd(j, c) += cqdd * v;
        }
      },
      nullptr);
}

void BSplineTrajectory::checkOrder(int order, const char* function) const {
  if (order < 0 || order > kMaxOrder)
    throw std::out_of_range(std::string("BSplineTrajectory::") + function + ": order " +
                            std::to_string(order) + " not in [0, " + std::to_string(kMaxOrder) +
                            "]");
}

const Eigen::MatrixXd& BSplineTrajectory::hullPoints(int order) const {
  checkOrder(order, "hullPoints");
  return hull_[static_cast<std::size_t>(order)];
}

const Eigen::MatrixXd& BSplineTrajectory::hullMatrix(int order) const {
  checkOrder(order, "hullMatrix");
  return hull_matrix_[static_cast<std::size_t>(order)];
}

Eigen::MatrixXd BSplineTrajectory::hullJacobian(int order) const {
  checkOrder(order, "hullJacobian");
  const int n = joints();
  const int N = controlPointCount();
  const int count = N - order;
  const Eigen::MatrixXd& H = hull_matrix_[static_cast<std::size_t>(order)];
  const Eigen::MatrixXd& P = hull_[static_cast<std::size_t>(order)];
  const double scale = std::pow(duration(), -order);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n) * count, parameterCount());
  for (int i = 0; i < count; ++i) {
    const double goal = H(i, N - 3) + H(i, N - 2) + H(i, N - 1);
    for (int j = 0; j < n; ++j) {
      const Eigen::Index row = static_cast<Eigen::Index>(i) * n + j;
      for (int m = 0; m < layout_.interior_points; ++m)
        J(row, layout_.interior(m, j)) = scale * H(i, 3 + m);
      J(row, layout_.goal(j)) = scale * goal;
      J(row, layout_.duration()) = -order * P(j, i) / duration();
    }
  }
  return J;
}

void BSplineTrajectory::hullBounds(int order, int span, Eigen::Ref<Eigen::VectorXd> lo,
                                   Eigen::Ref<Eigen::VectorXd> hi) const {
  checkOrder(order, "hullBounds");
  support(span);  // range check
  bspline_checks::requireSize("hullBounds", "lo", lo.size(), joints());
  bspline_checks::requireSize("hullBounds", "hi", hi.size(), joints());
  const Eigen::MatrixXd& P = hull_[static_cast<std::size_t>(order)];
  const int acting = degree() - order + 1;  // points span .. span + p - r
  lo = P.middleCols(span, acting).rowwise().minCoeff();
  hi = P.middleCols(span, acting).rowwise().maxCoeff();
}

}  // namespace flexplan
