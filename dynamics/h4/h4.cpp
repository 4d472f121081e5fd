#include "dynamics/h4/h4.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace flexplan {
namespace {

const Eigen::Vector3d kEz = Eigen::Vector3d::UnitZ();

void requirePositive(double v, const std::string& name) {
  if (!std::isfinite(v) || v <= 0.0) {
    std::ostringstream os;
    os << "h4: " << name << " must be a finite number > 0, got " << v;
    throw std::invalid_argument(os.str());
  }
}

void requireNonNegative(double v, const std::string& name) {
  if (!std::isfinite(v) || v < 0.0) {
    std::ostringstream os;
    os << "h4: " << name << " must be a finite number >= 0, got " << v;
    throw std::invalid_argument(os.str());
  }
}

std::string indexed(const char* name, int i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

// Root of the half-angle quadratic on branch s (see the header), NaN when singular or outside.
double halfAngleRoot(double M, double N, double G, int s, H4Status& status) {
  const double disc = M * M + N * N - G * G;
  if (disc < 0.0) {
    status = H4Status::OutsideWorkspace;
    return 0.0;
  }
  if (std::abs(G + M) < 1e-12) {
    status = H4Status::HalfAngleSingular;
    return 0.0;
  }
  for (double sign : {1.0, -1.0}) {
    const double q = 2.0 * std::atan((N + sign * std::sqrt(disc)) / (G + M));
    if (s * (M * std::sin(q) - N * std::cos(q)) >= -1e-12) return q;
  }
  status = H4Status::OutsideWorkspace;
  return 0.0;
}

}  // namespace

const char* toString(H4Status status) {
  switch (status) {
    case H4Status::Ok:
      return "ok";
    case H4Status::OutsideWorkspace:
      return "outside the workspace (|G| > sqrt(M^2 + N^2))";
    case H4Status::HalfAngleSingular:
      return "half-angle form singular (G + M = 0)";
    case H4Status::NotConverged:
      return "Newton did not converge";
    case H4Status::Singular:
      return "J_x singular";
  }
  return "unknown";
}

Eigen::Vector3d H4Params::barOffset(int i) const {
  switch (i) {
    case 0:
      return {-bar_offset, 0.0, 0.0};
    case 1:
      return {bar_offset, 0.0, 0.0};
    default:
      return {0.0, bar_offset, 0.0};
  }
}

void H4Params::validate() const {
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!motor_position[k].allFinite())
      throw std::invalid_argument("h4: " + indexed("motor_position", i) + " must be finite");
    if (!std::isfinite(motor_angle[k]))
      throw std::invalid_argument("h4: " + indexed("motor_angle", i) + " must be finite");
    requirePositive(arm_length[k], indexed("arm_length", i));
    requirePositive(forearm_length[k], indexed("forearm_length", i));
    if (branch[k] != 1 && branch[k] != -1) {
      throw std::invalid_argument("h4: " + indexed("branch", i) + " must be +1 or -1, got " +
                                  std::to_string(branch[k]));
    }
  }
  requirePositive(half_spacing, "half_spacing");
  requirePositive(bar_offset, "bar_offset");
  requireNonNegative(arm_inertia, "arm_inertia");
  requireNonNegative(arm_mass, "arm_mass");
  requireNonNegative(forearm_mass, "forearm_mass");
  requireNonNegative(nacelle_mass, "nacelle_mass");
  requirePositive(nacelle_inertia, "nacelle_inertia");
  if (!(arm_com >= 0.0 && arm_com <= 1.0)) {
    throw std::invalid_argument("h4: arm_com must be in [0, 1], got " + std::to_string(arm_com));
  }
  if (!gravity.allFinite()) throw std::invalid_argument("h4: gravity must be finite");
  if (armInertiaZero())
    throw std::invalid_argument(
        "h4: arm_inertia + forearm_mass l^2 / 2 must be > 0 (the arms need inertia)");
}

bool H4Params::armInertiaZero() const { return arm_inertia <= 0.0 && forearm_mass <= 0.0; }

H4Params H4Params::reconstructed() {
  H4Params p;
  p.motor_position = {Eigen::Vector3d(-0.15, 0, 0), Eigen::Vector3d(0.15, 0, 0),
                      Eigen::Vector3d(0.05, 0.15, 0), Eigen::Vector3d(-0.05, 0.15, 0)};
  p.motor_angle = {0.0, M_PI, 1.5 * M_PI, 1.5 * M_PI};
  p.arm_length = {0.30, 0.30, 0.30, 0.30};
  p.forearm_length = {0.35, 0.35, 0.35, 0.35};
  p.half_spacing = 0.05;
  p.bar_offset = 0.12;
  p.branch = {1, 1, 1, 1};
  return p;
}

H4Model::H4Model(H4Params params) : p_(std::move(params)) {
  p_.validate();
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    e1_[k] = Eigen::Vector3d(std::cos(p_.motor_angle[k]), std::sin(p_.motor_angle[k]), 0.0);
    u_[k] = kEz.cross(e1_[k]);
    a_[k] = p_.barOffset(i);
    side_[k] = (i == 0 || i == 3) ? 0 : 1;
  }
}

double H4Model::lumped(int) const { return p_.arm_mass * p_.arm_com + 0.5 * p_.forearm_mass; }

Eigen::Vector3d H4Model::nacellePoint(const H4Vector& X, int i) const {
  const auto k = static_cast<std::size_t>(i);
  const double sign = side_[k] == 0 ? -1.0 : 1.0;
  const Eigen::Vector3d D(X[0], X[1], X[2]);
  return D + sign * p_.half_spacing * Eigen::Vector3d(std::cos(X[3]), std::sin(X[3]), 0.0) + a_[k];
}

Eigen::Vector3d H4Model::elbow(double q_i, int i) const {
  const auto k = static_cast<std::size_t>(i);
  return p_.motor_position[k] + p_.arm_length[k] * (std::cos(q_i) * e1_[k] - std::sin(q_i) * kEz);
}

Eigen::Vector3d H4Model::ikCoefficients(const H4Vector& X, int i) const {
  const auto k = static_cast<std::size_t>(i);
  const Eigen::Vector3d w = nacellePoint(X, i) - p_.motor_position[k];
  const double l = p_.arm_length[k], L = p_.forearm_length[k];
  return {2.0 * l * w.dot(e1_[k]), -2.0 * l * w.dot(kEz), w.squaredNorm() + l * l - L * L};
}

H4Status H4Model::inverseKinematics(const H4Vector& X, H4Vector& q) const {
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = ikCoefficients(X, i);
    const double R = std::hypot(c[0], c[1]);
    if (!(std::abs(c[2]) <= R)) return H4Status::OutsideWorkspace;
    q[i] = std::atan2(c[1], c[0]) + p_.branch[static_cast<std::size_t>(i)] * std::acos(c[2] / R);
  }
  return H4Status::Ok;
}

H4Status H4Model::inverseKinematicsHalfAngle(const H4Vector& X, H4Vector& q) const {
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = ikCoefficients(X, i);
    H4Status status = H4Status::Ok;
    q[i] = halfAngleRoot(c[0], c[1], c[2], p_.branch[static_cast<std::size_t>(i)], status);
    if (status != H4Status::Ok) return status;
  }
  return H4Status::Ok;
}

H4Vector H4Model::rodResiduals(const H4Vector& q, const H4Vector& X) const {
  H4Vector r;
  for (int i = 0; i < 4; ++i) {
    r[i] = (elbow(q[i], i) - nacellePoint(X, i)).norm() -
           p_.forearm_length[static_cast<std::size_t>(i)];
  }
  return r;
}

void H4Model::jacobians(const H4Vector& q, const H4Vector& X, H4Data& data) const {
  data.q = q;
  data.X = X;
  const Eigen::Vector3d D(X[0], X[1], X[2]);
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    data.A[k] = nacellePoint(X, i);
    data.B[k] = elbow(q[i], i);
    data.v[k] = data.B[k] - data.A[k];
    data.p[k] = data.B[k] - p_.motor_position[k];
    data.u[k] = u_[k];
    data.n[k] = data.A[k] - a_[k] - D;
    data.Jx.row(i) << data.v[k].transpose(), data.n[k].cross(data.v[k]).dot(kEz);
    data.Jq(i, i) = data.p[k].cross(data.v[k]).dot(u_[k]);
  }
  data.J = data.Jx.partialPivLu().solve(data.Jq);
}

H4Vector H4Model::convective(const H4Data& data, const H4Vector& qd, const H4Vector& Xd) const {
  H4Vector c;
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector3d Bd = u_[k].cross(data.p[k]) * qd[i];
    const Eigen::Vector3d Ad = Xd.head<3>() + kEz.cross(data.n[k]) * Xd[3];
    c[i] = data.v[k].dot(data.p[k]) * qd[i] * qd[i] - data.v[k].dot(data.n[k]) * Xd[3] * Xd[3] -
           (Bd - Ad).squaredNorm();
  }
  return c;
}

H4Status H4Model::forwardKinematics(const H4Vector& q, H4Vector& X, H4Data& data, double tolerance,
                                    int max_iterations) const {
  H4Vector f;
  for (data.fk_iterations = 0; data.fk_iterations <= max_iterations; ++data.fk_iterations) {
    for (int i = 0; i < 4; ++i) {
      const auto k = static_cast<std::size_t>(i);
      f[i] = (elbow(q[i], i) - nacellePoint(X, i)).squaredNorm() -
             p_.forearm_length[k] * p_.forearm_length[k];
    }
    jacobians(q, X, data);
    if (f.cwiseAbs().maxCoeff() < tolerance) return H4Status::Ok;
    if (data.fk_iterations == max_iterations) break;
    const Eigen::PartialPivLU<H4Matrix> lu(data.Jx);
    if (!(std::abs(lu.determinant()) > 1e-14)) return H4Status::Singular;
    // ∂f/∂X = −2 J_x: the Newton step is X += J_x⁻¹ f / 2.
    X += 0.5 * lu.solve(f);
  }
  return H4Status::NotConverged;
}

H4Vector H4Model::armInertia() const {
  H4Vector Ia;
  for (int i = 0; i < 4; ++i) {
    const double l = p_.arm_length[static_cast<std::size_t>(i)];
    Ia[i] = p_.arm_inertia + 0.5 * p_.forearm_mass * l * l;
  }
  return Ia;
}

H4Vector H4Model::poseInertia() const {
  const double m = p_.nacelle_mass + 2.0 * p_.forearm_mass;
  return {m, m, m, p_.nacelle_inertia};
}

void H4Model::inverseDynamics(const H4Vector& q, const H4Vector& X, const H4Vector& qd,
                              const H4Vector& qdd, H4Data& data, H4Vector& tau) const {
  jacobians(q, X, data);
  const H4Vector Xd = data.J * qd;
  const H4Vector Xdd = data.Jx.partialPivLu().solve(data.Jq * qdd - convective(data, qd, Xd));
  const H4Vector MX = poseInertia();
  H4Vector FX = MX.cwiseProduct(Xdd);
  FX.head<3>() -= MX[0] * p_.gravity;
  tau = armInertia().cwiseProduct(qdd) + data.J.transpose() * FX;
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    tau[i] -= lumped(i) * p_.gravity.dot(u_[k].cross(data.p[k]));
  }
}

void H4Model::forwardDynamics(const H4Vector& q, const H4Vector& X, const H4Vector& qd,
                              const H4Vector& tau, H4Data& data, H4Vector& qdd) const {
  // τ = Mq q̈ + bias: bias = inverse dynamics at q̈ = 0.
  H4Vector bias;
  inverseDynamics(q, X, qd, H4Vector::Zero(), data, bias);
  const H4Matrix Mq = H4Matrix(armInertia().asDiagonal()) +
                      data.J.transpose() * poseInertia().asDiagonal() * data.J;
  qdd = Mq.llt().solve(tau - bias);
}

double H4Model::energy(const H4Vector& q, const H4Vector& X, const H4Vector& qd,
                       H4Data& data) const {
  jacobians(q, X, data);
  const H4Vector Xd = data.J * qd;
  double E =
      0.5 * qd.dot(armInertia().cwiseProduct(qd)) + 0.5 * Xd.dot(poseInertia().cwiseProduct(Xd));
  E -= poseInertia()[0] * p_.gravity.dot(X.head<3>());
  for (int i = 0; i < 4; ++i) E -= lumped(i) * p_.gravity.dot(data.p[static_cast<std::size_t>(i)]);
  return E;
}

H4Singularity singularityMeasures(const H4Data& data) {
  H4Singularity s;
  s.det_jx = std::abs(data.Jx.determinant());
  s.det_jq = std::abs(data.Jq.determinant());
  const Eigen::JacobiSVD<H4Matrix> svd(data.J);
  const double smin = svd.singularValues()[3];
  s.condition =
      smin > 0.0 ? svd.singularValues()[0] / smin : std::numeric_limits<double>::infinity();
  return s;
}

H4Vector redundantCorrection(const Eigen::Matrix<double, 1, 4>& j, const H4Vector& dq,
                             double dtheta) {
  return dq + j.transpose() * ((dtheta - (j * dq)(0)) / (1.0 + j.squaredNorm()));
}

}  // namespace flexplan
