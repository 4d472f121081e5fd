#include "dynamics/hybrid_serial_parallel/hexapod_error_model.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

void requireFinitePoints(const std::array<Vector3d, 6>& points, const char* name) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument(std::string(name) + "[" + std::to_string(i) +
                                  "]: must be finite");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if ((points[i] - points[j]).norm() < 1e-9) {
        throw std::invalid_argument(std::string(name) + "[" + std::to_string(i) +
                                    "]: coincides with " + name + "[" + std::to_string(j) + "]");
      }
    }
  }
}

Vector3d legVector(const HexapodLegGeometry& g, const RigidPose& pose, std::size_t i) {
  return pose.position + pose.rotation * g.platform_points[i] - g.base_points[i];
}

Matrix3d rotationExp(const Vector3d& w) {
  const double angle = w.norm();
  if (angle == 0.0) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace

void HexapodLegGeometry::validate() const {
  requireFinitePoints(base_points, "base_points");
  requireFinitePoints(platform_points, "platform_points");
}

HexapodLegGeometry HexapodLegGeometry::circular(double r_base,
                                                const std::array<double, 6>& base_angles,
                                                double r_platform,
                                                const std::array<double, 6>& platform_angles) {
  HexapodLegGeometry g;
  for (std::size_t i = 0; i < 6; ++i) {
    g.base_points[i] = r_base * Vector3d(std::cos(base_angles[i]), std::sin(base_angles[i]), 0.0);
    g.platform_points[i] =
        r_platform * Vector3d(std::cos(platform_angles[i]), std::sin(platform_angles[i]), 0.0);
  }
  return g;
}

HexapodLegGeometry perturbedGeometry(const HexapodLegGeometry& nominal,
                                     const Vector36d& joint_errors) {
  HexapodLegGeometry real = nominal;
  for (std::size_t i = 0; i < 6; ++i) {
    const Eigen::Index at = static_cast<Eigen::Index>(6 * i);
    real.base_points[i] += joint_errors.segment<3>(at);
    real.platform_points[i] += joint_errors.segment<3>(at + 3);
  }
  return real;
}

Vector6d hexapodLegLengths(const HexapodLegGeometry& geometry, const RigidPose& pose) {
  Vector6d l;
  for (std::size_t i = 0; i < 6; ++i)
    l(static_cast<Eigen::Index>(i)) = legVector(geometry, pose, i).norm();
  return l;
}

Matrix6d hexapodInverseJacobian(const HexapodLegGeometry& geometry, const RigidPose& pose) {
  Matrix6d J1;
  for (std::size_t i = 0; i < 6; ++i) {
    const Vector3d u = legVector(geometry, pose, i).normalized();
    const Vector3d s = pose.rotation * geometry.platform_points[i];
    const Eigen::Index row = static_cast<Eigen::Index>(i);
    J1.block<1, 3>(row, 0) = u.transpose();
    J1.block<1, 3>(row, 3) = s.cross(u).transpose();
  }
  return J1;
}

HexapodGeometryJacobian hexapodGeometryJacobian(const HexapodLegGeometry& geometry,
                                                const RigidPose& pose) {
  HexapodGeometryJacobian J2 = HexapodGeometryJacobian::Zero();
  for (std::size_t i = 0; i < 6; ++i) {
    const Vector3d u = legVector(geometry, pose, i).normalized();
    const Eigen::Index row = static_cast<Eigen::Index>(i);
    J2.block<1, 3>(row, 6 * row) = -u.transpose();
    J2.block<1, 3>(row, 6 * row + 3) = u.transpose() * pose.rotation;
  }
  return J2;
}

HexapodForwardResult hexapodForwardKinematics(const HexapodLegGeometry& geometry,
                                              const Vector6d& lengths, const RigidPose& guess,
                                              double tolerance, int max_iterations) {
  HexapodForwardResult out;
  out.pose = guess;
  for (out.iterations = 0;; ++out.iterations) {
    const Vector6d residual = lengths - hexapodLegLengths(geometry, out.pose);
    out.residual = residual.cwiseAbs().maxCoeff();
    if (!std::isfinite(out.residual)) return out;
    if (out.residual < tolerance) {
      out.converged = true;
      return out;
    }
    if (out.iterations >= max_iterations) return out;
    const Eigen::FullPivLU<Matrix6d> lu(hexapodInverseJacobian(geometry, out.pose));
    if (!lu.isInvertible()) return out;
    const Vector6d step = lu.solve(residual);
    out.pose.position += step.head<3>();
    out.pose.rotation = rotationExp(step.tail<3>()) * out.pose.rotation;
  }
}

Vector6d hexapodPoseError(const HexapodLegGeometry& geometry, const RigidPose& pose,
                          const Vector6d& leg_errors, const Vector36d& joint_errors) {
  const Eigen::FullPivLU<Matrix6d> lu(hexapodInverseJacobian(geometry, pose));
  if (!lu.isInvertible()) {
    throw std::runtime_error("hexapod error model: J1 is singular at this pose");
  }
  return lu.solve(leg_errors - hexapodGeometryJacobian(geometry, pose) * joint_errors);
}

}  // namespace flexplan
