#include "dynamics/gough_stewart/gough_stewart_geometry_errors.hpp"

#include <Eigen/LU>
#include <cmath>

namespace flexplan {
namespace {

/// The LU of (J⁻¹)ᵀ is usable: J⁻¹ finite and not numerically singular.
bool invertible(const GoughStewartData& data) {
  const double rcond = data.transpose_lu.rcond();
  return std::isfinite(rcond) && rcond > 1e-14;
}

}  // namespace

void jointPositionJacobian(const GoughStewartData& data, GoughStewartJointJacobian& jacobian) {
  jacobian.setZero();
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const Eigen::Vector3d& u = data.legs[static_cast<std::size_t>(j)].u;
    jacobian.block<1, 3>(j, 6 * j) = -u.transpose();
    jacobian.block<1, 3>(j, 6 * j + 3) = u.transpose() * data.rotation;
  }
}

bool forwardJacobian(const GoughStewartData& data, Matrix6d& jacobian) {
  if (!invertible(data)) return false;
  // transpose_lu factors (J⁻¹)ᵀ, so its inverse transposed is J.
  jacobian = data.transpose_lu.inverse().transpose();
  return true;
}

bool geometryPoseError(const GoughStewartData& data, const Vector6d& leg_errors,
                       const Vector36d& joint_errors, Vector6d& pose_error) {
  if (!invertible(data)) return false;
  Vector6d rhs = leg_errors;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const Eigen::Vector3d& u = data.legs[static_cast<std::size_t>(j)].u;
    rhs(j) -= -u.dot(joint_errors.segment<3>(6 * j)) +
              u.dot(data.rotation * joint_errors.segment<3>(6 * j + 3));
  }
  pose_error = data.transpose_lu.transpose().solve(rhs);
  return true;
}

GoughStewartParams withJointErrors(const GoughStewartParams& nominal,
                                   const Vector36d& joint_errors) {
  GoughStewartParams real = nominal;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    GoughStewartLegParams& leg = real.legs[static_cast<std::size_t>(j)];
    leg.base_point += joint_errors.segment<3>(6 * j);
    leg.platform_point += joint_errors.segment<3>(6 * j + 3);
  }
  return real;
}

Vector6d goughStewartPoseCoordinates(const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation) {
  // First column (cα cβ, sα cβ, −sβ); at cβ = 0 only α + γ (or α − γ) is defined: take γ = 0,
  // then the second column is (−sα, cα, 0).
  const double cb = std::hypot(rotation(0, 0), rotation(1, 0));
  const double beta = std::atan2(-rotation(2, 0), cb);
  Vector6d s;
  if (cb < 1e-12) {
    s << position, std::atan2(-rotation(0, 1), rotation(1, 1)), beta, 0.0;
  } else {
    s << position, std::atan2(rotation(1, 0), rotation(0, 0)), beta,
        std::atan2(rotation(2, 1), rotation(2, 2));
  }
  return s;
}

}  // namespace flexplan
