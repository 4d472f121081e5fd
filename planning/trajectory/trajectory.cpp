#include "planning/trajectory/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <unsupported/Eigen/AutoDiff>

namespace flexplan {
namespace {

std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

void requireShape(const char* field, const char* meaning, Eigen::Index rows, Eigen::Index cols,
                  Eigen::Index want_rows, Eigen::Index want_cols) {
  if (rows == want_rows && cols == want_cols) return;
  throw std::invalid_argument(std::string("TrajectoryParameters.") + field + ": expected " +
                              shape(want_rows, want_cols) + " (" + meaning + "), got " +
                              shape(rows, cols));
}

void requireFinite(const char* field, const Eigen::MatrixXd& m) {
  if (!m.allFinite())
    throw std::invalid_argument(std::string("TrajectoryParameters.") + field +
                                ": all entries must be finite");
}

// --- segment polynomials, templated so that AutoDiff gives the exact parameter derivatives ---

template <typename S>
using Coeffs = std::array<S, 6>;

// Quartic from (th0, om0, ep0) to (th1, om1) in time T (a5 = 0; see the header for the algebra).
template <typename S>
Coeffs<S> quarticCoefficients(const S& th0, const S& om0, const S& ep0, const S& th1,
                              const S& om1, const S& T) {
  const S a2 = ep0 / 2.0;
  const S T2 = T * T;
  const S T3 = T2 * T;
  const S r1 = th1 - th0 - om0 * T - a2 * T2;  // position still to cover with a3, a4
  const S r2 = om1 - om0 - 2.0 * a2 * T;       // velocity still to cover
  const S a3 = (4.0 * r1 - r2 * T) / T3;
  const S a4 = (r2 * T - 3.0 * r1) / (T3 * T);
  return {th0, om0, a2, a3, a4, S(th0 * 0.0)};
}

// Quintic from (th0, om0, ep0) to (th1, om1, ep1) in time T (the standard 6-condition solution).
template <typename S>
Coeffs<S> quinticCoefficients(const S& th0, const S& om0, const S& ep0, const S& th1,
                              const S& om1, const S& ep1, const S& T) {
  const S h = th1 - th0;
  const S T2 = T * T;
  const S T3 = T2 * T;
  const S a3 = (20.0 * h - (8.0 * om1 + 12.0 * om0) * T - (3.0 * ep0 - ep1) * T2) / (2.0 * T3);
  const S a4 = (-30.0 * h + (14.0 * om1 + 16.0 * om0) * T + (3.0 * ep0 - 2.0 * ep1) * T2) /
               (2.0 * T3 * T);
  const S a5 = (12.0 * h - 6.0 * (om1 + om0) * T + (ep1 - ep0) * T2) / (2.0 * T3 * T2);
  return {th0, om0, S(ep0 / 2.0), a3, a4, a5};
}

// Second time derivative at τ = T: the acceleration handed to the next segment.
template <typename S>
S endAcceleration(const Coeffs<S>& a, const S& T) {
  return 2.0 * a[2] + T * (6.0 * a[3] + T * (12.0 * a[4] + T * 20.0 * a[5]));
}

// Column r (0..3) holds d^r/dτ^r of [1, τ, τ², τ³, τ⁴, τ⁵]: value, rate, acceleration, jerk.
Eigen::Matrix<double, 6, 4> monomialBases(double tau) {
  std::array<double, 6> pw{1.0, tau, 0, 0, 0, 0};
  for (int i = 2; i < 6; ++i) pw[i] = pw[i - 1] * tau;
  Eigen::Matrix<double, 6, 4> b = Eigen::Matrix<double, 6, 4>::Zero();
  for (int i = 0; i < 6; ++i) {
    b(i, 0) = pw[i];
    if (i >= 1) b(i, 1) = i * pw[i - 1];
    if (i >= 2) b(i, 2) = i * (i - 1) * pw[i - 2];
    if (i >= 3) b(i, 3) = i * (i - 1) * (i - 2) * pw[i - 3];
  }
  return b;
}

// --- real roots of a small polynomial in an interval ---

struct Poly {
  std::array<double, 6> c{};  // c[i] multiplies x^i
  int degree = 0;
};

struct RootList {
  std::array<double, 16> x{};
  int n = 0;
  void push(double v) {
    if (n < static_cast<int>(x.size())) x[static_cast<std::size_t>(n++)] = v;
  }
};

double evalPoly(const Poly& p, double x) {
  double v = 0.0;
  for (int i = p.degree; i >= 0; --i) v = v * x + p.c[static_cast<std::size_t>(i)];
  return v;
}

Poly derivative(const Poly& p) {
  Poly d;
  d.degree = std::max(0, p.degree - 1);
  for (int i = 1; i <= p.degree; ++i)
    d.c[static_cast<std::size_t>(i - 1)] = i * p.c[static_cast<std::size_t>(i)];
  return d;
}

// d^r/dτ^r of θ(τ) = Σ a_i τ^i as a polynomial.
Poly timeDerivative(const QuarticQuinticTrajectory::Coefficients& a, int r) {
  Poly p;
  p.degree = 5;
  for (int i = 0; i < 6; ++i) p.c[static_cast<std::size_t>(i)] = a(i);
  for (int k = 0; k < r; ++k) p = derivative(p);
  return p;
}

// Bisection on a bracketed sign change down to adjacent doubles: slow-ish but never fails.
double bisect(const Poly& p, double a, double b, double fa) {
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (a + b);
    if (m <= a || m >= b) break;
    const double fm = evalPoly(p, m);
    if (fm == 0.0) return m;
    if ((fm < 0.0) == (fa < 0.0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

// Appends the real roots of p in [lo, hi] (sign changes and exact zeros; a root touched without
// a sign change is an inflection of the antiderivative, no extremum, and may be missed). Between
// consecutive roots of p' the polynomial is monotone, so each piece holds at most one root: the
// recursion on p' isolates them. The split points (roots of p') go to splits when asked.
void rootsIn(Poly p, double lo, double hi, RootList& roots, RootList* splits) {
  while (p.degree > 0 && p.c[static_cast<std::size_t>(p.degree)] == 0.0) --p.degree;
  if (p.degree == 0) return;  // constant: no isolated root
  if (p.degree == 1) {
    const double x = -p.c[0] / p.c[1];
    if (x >= lo && x <= hi) roots.push(x);
    return;
  }
  RootList cps;
  rootsIn(derivative(p), lo, hi, cps, nullptr);
  std::sort(cps.x.begin(), cps.x.begin() + cps.n);
  double a = lo;
  double fa = evalPoly(p, a);
  for (int i = 0; i <= cps.n; ++i) {
    const double b = i < cps.n ? cps.x[static_cast<std::size_t>(i)] : hi;
    if (b <= a) continue;
    const double fb = evalPoly(p, b);
    if (fa == 0.0) {
      roots.push(a);
    } else if (fb != 0.0 && (fa < 0.0) != (fb < 0.0)) {
      roots.push(bisect(p, a, b, fa));
    }
    a = b;
    fa = fb;
  }
  if (fa == 0.0) roots.push(a);
  if (splits)
    for (int i = 0; i < cps.n; ++i) splits->push(cps.x[static_cast<std::size_t>(i)]);
}

// Where the best candidate so far sits.
struct Candidate {
  double value = 0.0;
  int segment = -1;
  double tau = 0.0;
  bool at_end = false;  // τ = T_k: the argument moves with T_k
};

void consider(Candidate& best_max, Candidate& best_min, double value, int segment, double tau,
              bool at_end) {
  // Strict comparisons keep the first candidate of a tie (the arriving segment at a via point).
  if (best_max.segment < 0 || value > best_max.value) best_max = {value, segment, tau, at_end};
  if (best_min.segment < 0 || value < best_min.value) best_min = {value, segment, tau, at_end};
}

}  // namespace

// ------------------------------------------------------------------ TrajectoryParameters

void TrajectoryParameters::validate() const {
  const Eigen::Index n = q0.size();
  if (n < 1) throw std::invalid_argument("TrajectoryParameters.q0: expected n >= 1 joints, got 0");
  const Eigen::Index mp = via_q.cols();
  // A default (0x0) matrix is accepted for m_p = 0, so callers need not shape empty via data.
  if (!(mp == 0 && via_q.rows() == 0)) requireShape("via_q", "n x m_p", via_q.rows(), mp, n, mp);
  if (!(mp == 0 && via_qd.rows() == 0 && via_qd.cols() == 0))
    requireShape("via_qd", "n x m_p", via_qd.rows(), via_qd.cols(), n, mp);
  requireShape("q_goal", "n", q_goal.size(), 1, n, 1);
  requireShape("durations", "m_p + 1", durations.size(), 1, mp + 1, 1);
  requireFinite("q0", q0);
  requireFinite("via_q", via_q);
  requireFinite("via_qd", via_qd);
  requireFinite("q_goal", q_goal);
  for (Eigen::Index k = 0; k < durations.size(); ++k) {
    if (!(std::isfinite(durations(k)) && durations(k) > 0.0))
      throw std::invalid_argument("TrajectoryParameters.durations(" + std::to_string(k) +
                                  "): expected finite > 0, got " + std::to_string(durations(k)));
  }
}

// ------------------------------------------------------------------ TrajectoryParameterLayout

Eigen::VectorXd TrajectoryParameterLayout::pack(const TrajectoryParameters& params) const {
  params.validate();
  if (params.joints() != joints || params.viaPoints() != via_points)
    throw std::invalid_argument("TrajectoryParameterLayout::pack: expected n = " +
                                std::to_string(joints) + ", m_p = " + std::to_string(via_points) +
                                ", got n = " + std::to_string(params.joints()) +
                                ", m_p = " + std::to_string(params.viaPoints()));
  Eigen::VectorXd p(size());
  for (int v = 0; v < via_points; ++v) {
    for (int j = 0; j < joints; ++j) {
      p(viaPosition(v, j)) = params.via_q(j, v);
      p(viaVelocity(v, j)) = params.via_qd(j, v);
    }
  }
  for (int j = 0; j < joints; ++j) p(goal(j)) = params.q_goal(j);
  for (int k = 0; k <= via_points; ++k) p(duration(k)) = params.durations(k);
  return p;
}

TrajectoryParameters TrajectoryParameterLayout::unpack(const Eigen::VectorXd& p,
                                                       const Eigen::VectorXd& q0) const {
  if (p.size() != size())
    throw std::invalid_argument("TrajectoryParameterLayout::unpack: p expected size " +
                                std::to_string(size()) + ", got " + std::to_string(p.size()));
  if (q0.size() != joints)
    throw std::invalid_argument("TrajectoryParameterLayout::unpack: q0 expected size " +
                                std::to_string(joints) + ", got " + std::to_string(q0.size()));
  TrajectoryParameters params;
  params.q0 = q0;
  params.via_q.resize(joints, via_points);
  params.via_qd.resize(joints, via_points);
  for (int v = 0; v < via_points; ++v) {
    for (int j = 0; j < joints; ++j) {
      params.via_q(j, v) = p(viaPosition(v, j));
      params.via_qd(j, v) = p(viaVelocity(v, j));
    }
  }
  params.q_goal.resize(joints);
  for (int j = 0; j < joints; ++j) params.q_goal(j) = p(goal(j));
  params.durations.resize(via_points + 1);
  for (int k = 0; k <= via_points; ++k) params.durations(k) = p(duration(k));
  return params;
}

// ------------------------------------------------------------------ QuarticQuinticTrajectory

QuarticQuinticTrajectory::QuarticQuinticTrajectory(const TrajectoryParameters& params)
    : params_(params) {
  params_.validate();
  layout_.joints = params_.joints();
  layout_.via_points = params_.viaPoints();
  if (layout_.via_points == 0) {  // normalise the accepted 0x0 shapes
    params_.via_q.resize(layout_.joints, 0);
    params_.via_qd.resize(layout_.joints, 0);
  }
  starts_.assign(static_cast<std::size_t>(segments() + 1), 0.0);
  for (int k = 0; k < segments(); ++k)
    starts_[static_cast<std::size_t>(k + 1)] = starts_[static_cast<std::size_t>(k)] + params_.durations(k);
  polys_.resize(static_cast<std::size_t>(segments() * joints()));
  for (int j = 0; j < joints(); ++j) buildJoint(j);
}

int QuarticQuinticTrajectory::globalIndex(int joint, int local) const {
  const int m = layout_.via_points;
  if (local < m) return layout_.viaPosition(local, joint);
  if (local < 2 * m) return layout_.viaVelocity(local - m, joint);
  if (local == 2 * m) return layout_.goal(joint);
  return layout_.duration(local - 2 * m - 1);
}

// Forward-mode AutoDiff over the joint's local parameters: exact, and only run at construction.
void QuarticQuinticTrajectory::buildJoint(int joint) {
  using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;
  const int m = layout_.via_points;
  const int count = localCount();
  auto active = [count](double v, int index) { return AD(v, count, index); };
  auto fixed = [count](double v) { return AD(v, Eigen::VectorXd::Zero(count)); };

  auto store = [&](int segment, const Coeffs<AD>& a) {
    SegmentPolynomial& sp = polys_[static_cast<std::size_t>(segment * joints() + joint)];
    sp.da.resize(6, count);
    for (int i = 0; i < 6; ++i) {
      sp.a(i) = a[static_cast<std::size_t>(i)].value();
      sp.da.row(i) = a[static_cast<std::size_t>(i)].derivatives().transpose();
    }
  };

  AD th = fixed(params_.q0(joint));
  AD om = fixed(0.0);
  AD ep = fixed(0.0);
  for (int k = 0; k < m; ++k) {
    const AD T = active(params_.durations(k), 2 * m + 1 + k);
    const AD th1 = active(params_.via_q(joint, k), k);
    const AD om1 = active(params_.via_qd(joint, k), m + k);
    const Coeffs<AD> a = quarticCoefficients<AD>(th, om, ep, th1, om1, T);
    store(k, a);
    ep = endAcceleration<AD>(a, T);  // continuity: the next segment starts with it
    th = th1;
    om = om1;
  }
  const AD T = active(params_.durations(m), 3 * m + 1);
  const AD goal = active(params_.q_goal(joint), 2 * m);
  store(m, quinticCoefficients<AD>(th, om, ep, goal, fixed(0.0), fixed(0.0), T));
}

double QuarticQuinticTrajectory::segmentStart(int segment) const {
  if (segment < 0 || segment > segments())
    throw std::out_of_range("QuarticQuinticTrajectory::segmentStart: segment " +
                            std::to_string(segment) + " not in [0, " + std::to_string(segments()) +
                            "]");
  return starts_[static_cast<std::size_t>(segment)];
}

QuarticQuinticTrajectory::Coefficients QuarticQuinticTrajectory::coefficients(int segment,
                                                                              int joint) const {
  if (segment < 0 || segment >= segments() || joint < 0 || joint >= joints())
    throw std::out_of_range("QuarticQuinticTrajectory::coefficients: (segment, joint) = (" +
                            std::to_string(segment) + ", " + std::to_string(joint) +
                            ") outside " + std::to_string(segments()) + " x " +
                            std::to_string(joints()));
  return poly(segment, joint).a;
}

Eigen::MatrixXd QuarticQuinticTrajectory::coefficientGradient(int segment, int joint) const {
  coefficients(segment, joint);  // range check
  const SegmentPolynomial& sp = poly(segment, joint);
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(6, parameterCount());
  for (int l = 0; l < localCount(); ++l) g.col(globalIndex(joint, l)) = sp.da.col(l);
  return g;
}

int QuarticQuinticTrajectory::segmentAt(double t) const {
  // Interior knots t_1..t_mp: the number of them <= t is the segment index.
  const auto first = starts_.begin() + 1;
  const auto last = starts_.end() - 1;
  return static_cast<int>(std::upper_bound(first, last, t) - first);
}

void QuarticQuinticTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                                        Eigen::Ref<Eigen::VectorXd> qd,
                                        Eigen::Ref<Eigen::VectorXd> qdd) const {
  const int n = joints();
  if (q.size() != n || qd.size() != n || qdd.size() != n)
    throw std::invalid_argument("QuarticQuinticTrajectory::evaluate: q, qd, qdd expected size " +
                                std::to_string(n) + ", got " + std::to_string(q.size()) + ", " +
                                std::to_string(qd.size()) + ", " + std::to_string(qdd.size()));
  if (t <= 0.0 || t > duration()) {  // at rest outside the motion (t = 0 is exactly q0 too)
    q = t <= 0.0 ? params_.q0 : params_.q_goal;
    qd.setZero();
    qdd.setZero();
    return;
  }
  const int k = segmentAt(t);
  const Eigen::Matrix<double, 6, 4> b = monomialBases(t - starts_[static_cast<std::size_t>(k)]);
  for (int j = 0; j < n; ++j) {
    const Coefficients& a = poly(k, j).a;
    q(j) = b.col(0).dot(a);
    qd(j) = b.col(1).dot(a);
    qdd(j) = b.col(2).dot(a);
  }
}

template <class Visit>
void QuarticQuinticTrajectory::visitDerivatives(double t, Eigen::Ref<Eigen::VectorXd> q,
                                                Eigen::Ref<Eigen::VectorXd> qd,
                                                Eigen::Ref<Eigen::VectorXd> qdd,
                                                const Visit& visit) const {
  const int n = joints();
  evaluate(t, q, qd, qdd);
  if (t <= 0.0) return;  // the fixed start
  if (t > duration()) {  // resting at the goal
    for (int j = 0; j < n; ++j) visit(j, layout_.goal(j), 1.0, 0.0, 0.0);
    return;
  }
  const int k = segmentAt(t);
  const Eigen::Matrix<double, 6, 4> b = monomialBases(t - starts_[static_cast<std::size_t>(k)]);
  for (int j = 0; j < n; ++j) {
    const SegmentPolynomial& sp = poly(k, j);
    for (int l = 0; l < localCount(); ++l) {
      visit(j, globalIndex(j, l), b.col(0).dot(sp.da.col(l)), b.col(1).dot(sp.da.col(l)),
            b.col(2).dot(sp.da.col(l)));
    }
    // Earlier durations move this segment's start: τ = t - t_k, ∂τ/∂T_i = -1 for i < k.
    const double jerk = b.col(3).dot(sp.a);
    for (int i = 0; i < k; ++i) visit(j, layout_.duration(i), -qd(j), -qdd(j), -jerk);
  }
}

void QuarticQuinticTrajectory::evaluateWithDerivatives(
    double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
    Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::MatrixXd> dq_dp,
    Eigen::Ref<Eigen::MatrixXd> dqd_dp, Eigen::Ref<Eigen::MatrixXd> dqdd_dp) const {
  const int n = joints();
  const int np = parameterCount();
  for (const auto* d : {&dq_dp, &dqd_dp, &dqdd_dp}) {
    if (d->rows() != n || d->cols() != np)
      throw std::invalid_argument(
          "QuarticQuinticTrajectory::evaluateWithDerivatives: derivative matrices expected " +
          shape(n, np) + " (n x parameterCount()), got " + shape(d->rows(), d->cols()));
  }
  dq_dp.setZero();
  dqd_dp.setZero();
  dqdd_dp.setZero();
  visitDerivatives(t, q, qd, qdd, [&](int j, int col, double dq, double dqd, double dqdd) {
    dq_dp(j, col) += dq;
    dqd_dp(j, col) += dqd;
    dqdd_dp(j, col) += dqdd;
  });
}

void QuarticQuinticTrajectory::evaluateAlong(double t, const Eigen::Ref<const Eigen::MatrixXd>& P,
                                             Eigen::Ref<Eigen::VectorXd> q,
                                             Eigen::Ref<Eigen::VectorXd> qd,
                                             Eigen::Ref<Eigen::VectorXd> qdd,
                                             Eigen::Ref<Eigen::MatrixXd> dq,
                                             Eigen::Ref<Eigen::MatrixXd> dqd,
                                             Eigen::Ref<Eigen::MatrixXd> dqdd) const {
  const int n = joints();
  const Eigen::Index d = P.cols();
  if (P.rows() != parameterCount()) {
    throw std::invalid_argument("QuarticQuinticTrajectory::evaluateAlong: P expected " +
                                std::to_string(parameterCount()) +
                                " rows (parameterCount()), got " + std::to_string(P.rows()));
  }
  for (const auto* m : {&dq, &dqd, &dqdd}) {
    if (m->rows() != n || m->cols() != d)
      throw std::invalid_argument(
          "QuarticQuinticTrajectory::evaluateAlong: derivative matrices expected " +
          shape(n, d) + " (n x P.cols()), got " + shape(m->rows(), m->cols()));
  }
  dq.setZero();
  dqd.setZero();
  dqdd.setZero();
  // Scalar loops: rows of a few entries, where Eigen's strided row expressions cost more than
  // the arithmetic.
  visitDerivatives(t, q, qd, qdd, [&](int j, int col, double cq, double cqd, double cqdd) {
    for (Eigen::Index c = 0; c < d; ++c) {
      const double p = P(col, c);
      dq(j, c) += cq * p;
      dqd(j, c) += cqd * p;
      dqdd(j, c) += cqdd * p;
    }
  });
}

std::vector<JointExtrema> QuarticQuinticTrajectory::jointExtrema() const {
  std::vector<JointExtrema> out;
  jointExtrema(out);
  return out;
}

void QuarticQuinticTrajectory::jointExtrema(std::vector<JointExtrema>& out) const {
  out.resize(static_cast<std::size_t>(joints()));
  const int duration_local0 = 2 * layout_.via_points + 1;

  // Fills one extremum from its winning candidate, for the r-th time derivative.
  auto finish = [&](TrajectoryExtremum& e, const Candidate& c, int joint, int r) {
    const SegmentPolynomial& sp = poly(c.segment, joint);
    const Eigen::Matrix<double, 6, 4> b = monomialBases(c.tau);
    e.value = c.value;
    e.segment = c.segment;
    e.time = starts_[static_cast<std::size_t>(c.segment)] + c.tau;
    e.gradient.setZero(parameterCount());
    for (int l = 0; l < localCount(); ++l)
      e.gradient(globalIndex(joint, l)) = b.col(r).dot(sp.da.col(l));
    if (c.at_end)  // τ* = T_k moves with T_k
      e.gradient(globalIndex(joint, duration_local0 + c.segment)) += b.col(r + 1).dot(sp.a);
  };

  for (int j = 0; j < joints(); ++j) {
    TrajectoryQuantityExtrema* quantities[3] = {&out[static_cast<std::size_t>(j)].position,
                                                &out[static_cast<std::size_t>(j)].velocity,
                                                &out[static_cast<std::size_t>(j)].acceleration};
    for (int r = 0; r < 3; ++r) {
      Candidate best_max, best_min;
      for (int k = 0; k < segments(); ++k) {
        const double T = params_.durations(k);
        const Poly f = timeDerivative(poly(k, j).a, r);
        consider(best_max, best_min, evalPoly(f, 0.0), k, 0.0, false);
        RootList cands;
        rootsIn(derivative(f), 0.0, T, cands, &cands);  // critical points, plus extra splits
        for (int i = 0; i < cands.n; ++i) {
          const double tau = std::clamp(cands.x[static_cast<std::size_t>(i)], 0.0, T);
          consider(best_max, best_min, evalPoly(f, tau), k, tau, tau >= T);
        }
        consider(best_max, best_min, evalPoly(f, T), k, T, true);
      }
      finish(quantities[r]->max, best_max, j, r);
      finish(quantities[r]->min, best_min, j, r);
    }
  }
}

}  // namespace flexplan
