#include "dynamics/hybrid_serial_parallel/carriage_error_model.hpp"

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

void requireSize(const char* argument, Eigen::Index expected, Eigen::Index actual) {
  if (expected != actual) {
    throw std::invalid_argument(std::string("carriage error model: ") + argument + " must have " +
                                std::to_string(expected) + " entries, got " +
                                std::to_string(actual));
  }
}

/// Column of a rotation error about `axis` through `point`, seen at the end point p.
void rotationColumn(Eigen::Ref<Eigen::MatrixXd> G, int column, const Vector3d& axis,
                    const Vector3d& point, const Vector3d& p) {
  G.block<3, 1>(0, column) = axis.cross(p - point);
  G.block<3, 1>(3, column) = axis;
}

void translationColumn(Eigen::Ref<Eigen::MatrixXd> G, int column, const Vector3d& axis) {
  G.block<3, 1>(0, column) = axis;
  G.block<3, 1>(3, column).setZero();
}

}  // namespace

SerialChainParams perturbedChain(const SerialChainParams& nominal,
                                 const Eigen::Ref<const Eigen::VectorXd>& dh_errors) {
  const int n = nominal.jointCount();
  requireSize("dh_errors", dhErrorCount(n), dh_errors.size());
  SerialChainParams real = nominal;
  for (int i = 0; i < n; ++i) {
    SerialJointParams& row = real.joints[static_cast<std::size_t>(i)];
    row.theta += dh_errors(i);
    row.d += dh_errors(n + i);
    row.a += dh_errors(2 * n + i);
    row.alpha += dh_errors(3 * n + i);
  }
  return real;
}

void identificationJacobian(const SerialChainModel& model, SerialChainData& data,
                            const Eigen::Ref<const Eigen::VectorXd>& q,
                            Eigen::Ref<Eigen::MatrixXd> jacobian) {
  const int n = model.joints();
  if (jacobian.rows() != 6 || jacobian.cols() != dhErrorCount(n)) {
    throw std::invalid_argument(
        "carriage error model: jacobian must be 6 x " + std::to_string(dhErrorCount(n)) + ", got " +
        std::to_string(jacobian.rows()) + " x " + std::to_string(jacobian.cols()));
  }
  forwardKinematics(model, data, q);
  const Vector3d p = data.tool_position;
  const bool standard = model.params().convention == SerialChainParams::Convention::Standard;
  for (int i = 0; i < n; ++i) {
    const SerialLinkState& frame = data.links[static_cast<std::size_t>(i)];
    const Matrix3d R_prev =
        i == 0 ? Matrix3d::Identity() : data.links[static_cast<std::size_t>(i - 1)].rotation;
    const Vector3d o_prev =
        i == 0 ? Vector3d::Zero() : data.links[static_cast<std::size_t>(i - 1)].origin;
    if (standard) {
      rotationColumn(jacobian, i, R_prev.col(2), o_prev, p);
      translationColumn(jacobian, n + i, R_prev.col(2));
      translationColumn(jacobian, 2 * n + i, frame.rotation.col(0));
      rotationColumn(jacobian, 3 * n + i, frame.rotation.col(0), frame.origin, p);
    } else {
      rotationColumn(jacobian, i, frame.rotation.col(2), frame.origin, p);
      translationColumn(jacobian, n + i, frame.rotation.col(2));
      translationColumn(jacobian, 2 * n + i, R_prev.col(0));
      rotationColumn(jacobian, 3 * n + i, R_prev.col(0), o_prev, p);
    }
  }
}

Eigen::Matrix<double, 6, 1> poseDifference(const Vector3d& p, const Matrix3d& R,
                                           const Vector3d& p_real, const Matrix3d& R_real) {
  Eigen::Matrix<double, 6, 1> out;
  out.head<3>() = p_real - p;
  const Eigen::AngleAxisd rotation(Matrix3d(R_real * R.transpose()));
  out.tail<3>() = rotation.angle() * rotation.axis();
  return out;
}

}  // namespace flexplan
