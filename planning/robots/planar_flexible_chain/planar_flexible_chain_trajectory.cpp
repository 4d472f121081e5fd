#include "planning/robots/planar_flexible_chain/planar_flexible_chain_trajectory.hpp"

#include <array>
#include <stdexcept>
#include <utility>

namespace flexplan {
namespace {

constexpr const char* kWho = "joint_limits";
constexpr std::array<const char*, 3> kQuantities = {"q", "qd", "qdd"};

// Whether the order-r hull point i (made of c_i .. c_{i+r}) can move with the parameters: not
// when all of them are the fixed start triple c_0..c_2 (q_start, or exactly 0 for r >= 1), nor
// when all are the goal triple c_{N-3}..c_{N-1} (duplicates of q_goal, or exactly 0), except
// q_goal itself once (r = 0, i = N - 3), which the redundancy moves.
bool hullPointMoves(int order, int point, int control_points) {
  if (point + order <= 2) return false;
  if (point >= control_points - 3) return order == 0 && point == control_points - 3;
  return true;
}

std::string hullRowName(int order, int joint, int point) {
  return std::string(kQuantities[static_cast<std::size_t>(order)]) + std::to_string(joint + 1) +
         "_hull" + std::to_string(point);
}

}  // namespace

PlanarFlexibleChainTrajectory::PlanarFlexibleChainTrajectory(QuarticQuinticTrajectory trajectory)
    : form_(std::move(trajectory)) {}

PlanarFlexibleChainTrajectory::PlanarFlexibleChainTrajectory(BSplineTrajectory trajectory)
    : form_(std::move(trajectory)) {}

const QuarticQuinticTrajectory* PlanarFlexibleChainTrajectory::quarticQuintic() const {
  return std::get_if<QuarticQuinticTrajectory>(&form_);
}

const BSplineTrajectory* PlanarFlexibleChainTrajectory::bspline() const {
  return std::get_if<BSplineTrajectory>(&form_);
}

int PlanarFlexibleChainTrajectory::joints() const {
  return std::visit([](const auto& t) { return t.joints(); }, form_);
}

double PlanarFlexibleChainTrajectory::duration() const {
  // Σ T_k as Eigen sums it, not the trajectory's cumulative end: the problem's windows and
  // records have always used this sum, and the quartic/quintic numbers must not move.
  if (const auto* q = quarticQuintic()) return q->parameters().durations.sum();
  return bspline()->duration();
}

const Eigen::VectorXd& PlanarFlexibleChainTrajectory::start() const {
  if (const auto* q = quarticQuintic()) return q->parameters().q0;
  return bspline()->parameters().q_start;
}

const Eigen::VectorXd& PlanarFlexibleChainTrajectory::goal() const {
  return std::visit([](const auto& t) -> const Eigen::VectorXd& { return t.parameters().q_goal; }, form_);
}

int PlanarFlexibleChainTrajectory::parameterCount() const {
  return std::visit([](const auto& t) { return t.parameterCount(); }, form_);
}

Eigen::VectorXd PlanarFlexibleChainTrajectory::parameters() const {
  return std::visit([](const auto& t) { return t.layout().pack(t.parameters()); }, form_);
}

PlanarFlexibleChainTrajectory PlanarFlexibleChainTrajectory::withParameters(const Eigen::VectorXd& p) const {
  if (const auto* q = quarticQuintic()) {
    return PlanarFlexibleChainTrajectory(QuarticQuinticTrajectory(q->layout().unpack(p, q->parameters().q0)));
  }
  const BSplineTrajectory& s = *bspline();
  return PlanarFlexibleChainTrajectory(BSplineTrajectory(s.options(), s.layout().unpack(p, s.parameters().q_start)));
}

std::string PlanarFlexibleChainTrajectory::describe() const {
  if (const auto* q = quarticQuintic()) {
    return "quartic/quintic plan (" + std::to_string(q->viaPoints()) + " via points)";
  }
  const BSplineTrajectory& s = *bspline();
  return "B-spline plan (degree " + std::to_string(s.degree()) + ", " + std::to_string(s.controlPointCount()) +
         " control points)";
}

void PlanarFlexibleChainTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                             Eigen::Ref<Eigen::VectorXd> qdd) const {
  std::visit([&](const auto& form) { form.evaluate(t, q, qd, qdd); }, form_);
}

void PlanarFlexibleChainTrajectory::evaluateAlong(double t, const Eigen::Ref<const Eigen::MatrixXd>& P,
                                                  Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                                  Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::MatrixXd> dq,
                                                  Eigen::Ref<Eigen::MatrixXd> dqd,
                                                  Eigen::Ref<Eigen::MatrixXd> dqdd) const {
  std::visit([&](const auto& form) { form.evaluateAlong(t, P, q, qd, qdd, dq, dqd, dqdd); }, form_);
}

PlanarFlexibleChainJointLimits::PlanarFlexibleChainJointLimits(int joints, const Limits& q, const Limits& qd,
                                                               const Limits& qdd,
                                                               const std::optional<BSplineTrajectoryOptions>& bspline)
    : joints_(joints) {
  // The extrema term checks the limits' shapes; the hull rows take the same limits.
  JointLimitsTerm extrema(joints, q, qd, qdd);
  if (!bspline) {
    rows_ = extrema.rows();
    extrema_ = std::move(extrema);
    return;
  }
  bspline->validate();
  const std::array<const Limits*, 3> limits = {&q, &qd, &qdd};
  const int N = control_points_ = bspline->control_points;
  for (int r = 0; r < 3; ++r) {
    if (limits[static_cast<std::size_t>(r)]->empty()) continue;
    for (int j = 0; j < joints; ++j) {
      const auto [lo, hi] = (*limits[static_cast<std::size_t>(r)])[static_cast<std::size_t>(j)];
      for (int i = 0; i < N - r; ++i) {
        if (!hullPointMoves(r, i, N)) continue;
        hull_.push_back({r, j, i});
        rows_.add(hullRowName(r, j, i), lo, hi);
      }
    }
  }
}

void PlanarFlexibleChainJointLimits::evaluate(const PlanarFlexibleChainTrajectory& trajectory,
                                              const Eigen::Ref<const Eigen::MatrixXd>& dp_dx, TermOutput out) const {
  if (extrema_) {
    const QuarticQuinticTrajectory* q = trajectory.quarticQuintic();
    if (!q) throw std::invalid_argument(std::string(kWho) + ": expected a quartic/quintic trajectory, got a B-spline");
    extrema_->evaluate(q->jointExtrema(), dp_dx, out);
    return;
  }
  const BSplineTrajectory* s = trajectory.bspline();
  if (!s) throw std::invalid_argument(std::string(kWho) + ": expected a B-spline trajectory, got a quartic/quintic one");
  evaluateHull(*s, dp_dx, out);
}

void PlanarFlexibleChainJointLimits::evaluateHull(const BSplineTrajectory& spline,
                                                  const Eigen::Ref<const Eigen::MatrixXd>& dp_dx,
                                                  TermOutput& out) const {
  out.check(kWho, size());
  if (out.withJacobian() && (dp_dx.rows() != spline.parameterCount() || dp_dx.cols() != out.columns())) {
    throw std::invalid_argument(std::string(kWho) + ": dp_dx is " + std::to_string(dp_dx.rows()) + " x " +
                                std::to_string(dp_dx.cols()) + ", expected " +
                                std::to_string(spline.parameterCount()) + " x " + std::to_string(out.columns()));
  }
  const int n = spline.joints();
  if (n != joints_ || spline.controlPointCount() != control_points_) {
    throw std::invalid_argument(std::string(kWho) + ": expected a spline of " + std::to_string(joints_) + " joints and " +
                                std::to_string(control_points_) + " control points, got " + std::to_string(n) +
                                " and " + std::to_string(spline.controlPointCount()));
  }
  std::array<Eigen::MatrixXd, 3> jacobian;  // d vec(P_r)/dp, made once per order used
  for (std::size_t row = 0; row < hull_.size(); ++row) {
    const HullRow& h = hull_[row];
    const Eigen::MatrixXd& points = spline.hullPoints(h.order);
    const auto r = static_cast<Eigen::Index>(row);
    out.value()[r] = points(h.joint, h.point);
    if (!out.withJacobian()) continue;
    Eigen::MatrixXd& J = jacobian[static_cast<std::size_t>(h.order)];
    if (J.size() == 0) J = spline.hullJacobian(h.order);
    out.jacobian().row(r) = J.row(h.point * n + h.joint) * dp_dx;
  }
}

}  // namespace flexplan
