#include "planning/terms/goal_pose.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace flexplan {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

void checkTolerance(const char* who, const char* what, double tolerance) {
  if (!(tolerance >= 0.0)) {
    throw std::invalid_argument(std::string(who) + ": " + what + " must be >= 0, got " +
                                std::to_string(tolerance));
  }
}

void checkJacobian(const char* who, const Eigen::Ref<const Eigen::MatrixXd>& J, Eigen::Index rows,
                   Eigen::Index n) {
  if (J.rows() != rows || J.cols() != n) {
    throw std::invalid_argument(std::string(who) + ": pose Jacobian is " +
                                std::to_string(J.rows()) + "x" + std::to_string(J.cols()) +
                                ", expected " + std::to_string(rows) + "x" + std::to_string(n));
  }
}

// Rows of a position error e (dimension dim) starting at row r: components or the distance.
template <int Dim>
int positionRows(bool distance, const Eigen::Matrix<double, Dim, 1>& e,
                 const Eigen::Ref<const Eigen::MatrixXd>* dp_dx, TermOutput& out, int r) {
  if (!distance) {
    out.value().segment<Dim>(r) = e;
    if (dp_dx != nullptr) out.jacobian().middleRows(r, Dim) = *dp_dx;
    return r + Dim;
  }
  const double d = e.norm();
  out.value()[r] = d;
  if (dp_dx != nullptr) {
    if (d > 0.0) {
      const Eigen::Matrix<double, 1, Dim> direction = e.transpose() / d;
      out.jacobian().row(r).noalias() = direction * *dp_dx;
    } else {
      out.jacobian().row(r).setZero();
    }
  }
  return r + 1;
}

}  // namespace

Eigen::Vector3d rotationLog(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  double w = q.w();
  Eigen::Vector3d v = q.vec();
  if (w < 0.0) {  // the same rotation, with the angle in [0, π]
    w = -w;
    v = -v;
  }
  const double n = v.norm();
  // φ = θ v / |v|, θ = 2 atan2(|v|, w); atan2 stays accurate for tiny |v|, and θ/|v| -> 2/w.
  const double factor = n > 0.0 ? 2.0 * std::atan2(n, w) / n : 2.0 / w;
  return factor * v;
}

Eigen::Matrix3d rotationExp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  if (theta < 1e-8) return Eigen::Matrix3d::Identity() + K + 0.5 * K * K;
  return Eigen::Matrix3d::Identity() + (std::sin(theta) / theta) * K +
         ((1.0 - std::cos(theta)) / (theta * theta)) * K * K;
}

Eigen::Matrix3d rotationLogJacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const double t2 = theta * theta;
  const double c = theta < 1e-3
                       ? 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
                       : 1.0 / t2 - std::cos(0.5 * theta) / (2.0 * theta * std::sin(0.5 * theta));
  const Eigen::Matrix3d K = skew(phi);
  return Eigen::Matrix3d::Identity() - 0.5 * K + c * K * K;
}

// ---- GoalPoseTerm -------------------------------------------------------------------------------

GoalPoseTerm::GoalPoseTerm(const Pose3& goal, const Options& options)
    : goal_(goal), options_(options) {
  checkTolerance("goal_pose", "position_tolerance", options.position_tolerance);
  checkTolerance("goal_pose", "orientation_tolerance", options.orientation_tolerance);
  const Eigen::Matrix3d& R = goal.rotation;
  if (!goal.position.allFinite() ||
      !((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-9) ||
      !(R.determinant() > 0.0)) {
    throw std::invalid_argument(
        "goal_pose: the goal needs a finite position and a rotation matrix (RᵀR = I, det R = +1)");
  }
  const double tp = options.position_tolerance, tr = options.orientation_tolerance;
  if (options.position == PositionError::Components) {
    for (const char* name : {"goal_x", "goal_y", "goal_z"}) rows_.add(name, -tp, tp);
  } else if (options.position == PositionError::Distance) {
    rows_.add("goal_distance", -kInfinity, tp);
  }
  if (options.orientation == OrientationError::RotationVector) {
    for (const char* name : {"goal_rx", "goal_ry", "goal_rz"}) rows_.add(name, -tr, tr);
  } else if (options.orientation == OrientationError::Angle) {
    rows_.add("goal_angle", -kInfinity, tr);
  }
}

void GoalPoseTerm::evaluate(const Pose3& reached, TermOutput out) const {
  if (out.withJacobian())
    throw std::invalid_argument(
        "goal_pose: a Jacobian needs the pose Jacobian (the other evaluate())");
  evaluate(reached, Eigen::MatrixXd(), out);
}

void GoalPoseTerm::evaluate(const Pose3& reached,
                            const Eigen::Ref<const Eigen::MatrixXd>& pose_jacobian,
                            TermOutput out) const {
  out.check("goal_pose", size());
  if (out.withJacobian()) checkJacobian("goal_pose", pose_jacobian, 6, out.columns());
  int r = 0;
  if (options_.position != PositionError::None) {
    const Eigen::Vector3d e = reached.position - goal_.position;
    const Eigen::Ref<const Eigen::MatrixXd> dp = pose_jacobian.topRows(out.withJacobian() ? 3 : 0);
    r = positionRows<3>(options_.position == PositionError::Distance, e,
                        out.withJacobian() ? &dp : nullptr, out, r);
  }
  if (options_.orientation == OrientationError::None) return;
  const Eigen::Vector3d phi = rotationLog(goal_.rotation.transpose() * reached.rotation);
  if (options_.orientation == OrientationError::RotationVector) {
    out.value().segment<3>(r) = phi;
    if (out.withJacobian()) {
      const Eigen::Matrix3d chain = rotationLogJacobian(phi) * goal_.rotation.transpose();
      out.jacobian().middleRows(r, 3).noalias() = chain * pose_jacobian.bottomRows(3);
    }
    return;
  }
  const double angle = phi.norm();
  out.value()[r] = angle;
  if (!out.withJacobian()) return;
  if (angle > 0.0) {
    // φᵀ J_l⁻¹(φ) = φᵀ ([φ]x φ = 0), so ∂|φ|/∂x = φᵀ R_goalᵀ ω / |φ|.
    const Eigen::RowVector3d chain = (goal_.rotation * phi).transpose() / angle;
    out.jacobian().row(r).noalias() = chain * pose_jacobian.bottomRows(3);
  } else {
    out.jacobian().row(r).setZero();
  }
}

// ---- PlanarGoalTerm -----------------------------------------------------------------------------

PlanarGoalTerm::PlanarGoalTerm(const Eigen::Vector3d& goal, const Options& options)
    : goal_(goal), options_(options) {
  checkTolerance("planar_goal", "position_tolerance", options.position_tolerance);
  checkTolerance("planar_goal", "heading_tolerance", options.heading_tolerance);
  if (!goal.allFinite()) throw std::invalid_argument("planar_goal: the goal pose must be finite");
  const double tp = options.position_tolerance;
  if (options.position == PositionError::Components) {
    rows_.add("goal_x", -tp, tp);
    rows_.add("goal_y", -tp, tp);
  } else {
    rows_.add("goal_distance", -kInfinity, tp);
  }
  rows_.add("goal_heading", -options.heading_tolerance, options.heading_tolerance);
}

void PlanarGoalTerm::evaluate(const Eigen::Vector3d& reached, TermOutput out) const {
  if (out.withJacobian())
    throw std::invalid_argument(
        "planar_goal: a Jacobian needs the pose Jacobian (the other evaluate())");
  evaluate(reached, Eigen::MatrixXd(), out);
}

void PlanarGoalTerm::evaluate(const Eigen::Vector3d& reached,
                              const Eigen::Ref<const Eigen::MatrixXd>& pose_jacobian,
                              TermOutput out) const {
  out.check("planar_goal", size());
  if (out.withJacobian()) checkJacobian("planar_goal", pose_jacobian, 3, out.columns());
  const Eigen::Vector2d e = reached.head<2>() - goal_.head<2>();
  const Eigen::Ref<const Eigen::MatrixXd> dp = pose_jacobian.topRows(out.withJacobian() ? 2 : 0);
  const int r = positionRows<2>(options_.position == PositionError::Distance, e,
                                out.withJacobian() ? &dp : nullptr, out, 0);
  const double a = reached[2] - goal_[2];
  out.value()[r] = std::atan2(std::sin(a), std::cos(a));
  if (out.withJacobian()) out.jacobian().row(r) = pose_jacobian.row(2);
}

}  // namespace flexplan
