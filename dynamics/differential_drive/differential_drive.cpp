#include "dynamics/differential_drive/differential_drive.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

[[noreturn]] void reject(const char* what, const std::string& field, const std::string& expected,
                         double actual) {
  std::ostringstream msg;
  msg << what << ": " << field << " must be " << expected << ", got " << actual;
  throw std::invalid_argument(msg.str());
}

void requirePositive(const char* what, const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) reject(what, field, "a finite number > 0", value);
}

void requireNonNegative(const char* what, const char* field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) reject(what, field, "a finite number >= 0", value);
}

constexpr const char* kParams = "diff drive";
constexpr const char* kLimits = "diff drive limits";

// s(q̇) of the rolling resistance: tanh(q̇/ε) is the C^∞ stand-in for sgn that gradient
// solvers need; ε = 0 keeps the exact (discontinuous) sign.
double rollingSign(double qd, double eps) {
  if (eps > 0.0) return std::tanh(qd / eps);
  return static_cast<double>((qd > 0.0) - (qd < 0.0));
}

// d s/d q̇; the exact sign's jump is ignored (zero derivative almost everywhere).
double rollingSignDerivative(double qd, double eps) {
  if (!(eps > 0.0)) return 0.0;
  const double t = std::tanh(qd / eps);
  return (1.0 - t * t) / eps;  // sech² = 1 − tanh²; underflows to 0 far from q̇ = 0, as it should
}

}  // namespace

void DifferentialDriveParams::validate() const {
  requirePositive(kParams, "body_mass", body_mass);
  requireNonNegative(kParams, "body_radius", body_radius);
  requireNonNegative(kParams, "wheel_mass", wheel_mass);
  requirePositive(kParams, "wheel_radius", wheel_radius);
  requirePositive(kParams, "wheel_separation", wheel_separation);
  requireNonNegative(kParams, "viscous_friction", viscous_friction);
  requireNonNegative(kParams, "rolling_resistance", rolling_resistance);
  requireNonNegative(kParams, "rolling_smoothing", rolling_smoothing);
  // J11 − J12 = m r² + 2 J_C r²/L² + J is the spin-in-place inertia; it vanishes (J singular)
  // only when the wheels are massless and the body is a point.
  if (wheel_mass == 0.0 && body_radius == 0.0) {
    throw std::invalid_argument(
        "diff drive: wheel_mass or body_radius must be > 0 (both 0 make the spin-in-place "
        "inertia J11 - J12 zero), got wheel_mass = 0 and body_radius = 0");
  }
}

DifferentialDriveParams DifferentialDriveParams::turtlebot3Burger() {
  DifferentialDriveParams p;
  p.wheel_mass = 0.0285;  // URDF wheel link 2.8498940e-02 kg
  p.body_mass = 1.0 - 2.0 * p.wheel_mass;  // published total ≈ 1 kg
  p.body_radius = 0.070;
  p.wheel_radius = 0.033;
  p.wheel_separation = 0.160;
  p.viscous_friction = 5e-4;
  p.rolling_resistance = 3e-3;
  p.rolling_smoothing = 0.05;
  return p;
}

void DifferentialDriveLimits::validate() const {
  requirePositive(kLimits, "stall_torque", stall_torque);
  requirePositive(kLimits, "continuous_torque", continuous_torque);
  requirePositive(kLimits, "traction_torque", traction_torque);
  requirePositive(kLimits, "max_wheel_speed", max_wheel_speed);
  requirePositive(kLimits, "max_linear_speed", max_linear_speed);
  requirePositive(kLimits, "max_angular_speed", max_angular_speed);
  if (continuous_torque > stall_torque) {
    std::ostringstream expected;
    expected << "<= stall_torque (" << stall_torque << ")";
    reject(kLimits, "continuous_torque", expected.str(), continuous_torque);
  }
}

DifferentialDriveLimits DifferentialDriveLimits::turtlebot3Burger() {
  DifferentialDriveLimits l;
  l.stall_torque = 1.4;
  l.continuous_torque = 0.4;
  l.traction_torque = 0.06;
  l.max_linear_speed = 0.22;
  l.max_wheel_speed = l.max_linear_speed / 0.033;  // 6.67 rad/s
  l.max_angular_speed = 2.84;
  return l;
}

DifferentialDriveModel::DifferentialDriveModel(const DifferentialDriveParams& params) : params_(params) {
  params_.validate();
  const double r = params_.wheel_radius;
  const double L = params_.wheel_separation;
  const double body_translation = params_.body_mass * r * r / 4.0;  // from ½ m_C v_C²
  const double body_rotation = bodyYawInertia() * r * r / (L * L);  // from ½ J_C ω_C²
  const double diagonal = body_translation + params_.wheel_mass * r * r + body_rotation +
                          wheelSpinInertia();
  const double coupling = params_.decoupled ? 0.0 : body_translation - body_rotation;
  inertia_ << diagonal, coupling, coupling, diagonal;
  // [a c; c a]⁻¹ = [a −c; −c a] / (a² − c²); a² − c² = (J11+J12)(J11−J12) > 0 after validate().
  const double det = diagonal * diagonal - coupling * coupling;
  inverse_inertia_ << diagonal / det, -coupling / det, -coupling / det, diagonal / det;
}

double DifferentialDriveModel::bodyYawInertia() const {
  return 0.5 * params_.body_mass * params_.body_radius * params_.body_radius;
}

double DifferentialDriveModel::wheelSpinInertia() const {
  return 0.5 * params_.wheel_mass * params_.wheel_radius * params_.wheel_radius;
}

DifferentialDriveModel::Vector2 DifferentialDriveModel::loadTorque(const Vector2& qd) const {
  const double b = params_.viscous_friction;
  const double c = params_.rolling_resistance;
  const double eps = params_.rolling_smoothing;
  return Vector2(b * qd(0) + c * rollingSign(qd(0), eps), b * qd(1) + c * rollingSign(qd(1), eps));
}

DifferentialDriveModel::Matrix2 DifferentialDriveModel::loadTorqueJacobian(const Vector2& qd) const {
  const double b = params_.viscous_friction;
  const double c = params_.rolling_resistance;
  const double eps = params_.rolling_smoothing;
  Matrix2 d = Matrix2::Zero();
  d(0, 0) = b + c * rollingSignDerivative(qd(0), eps);
  d(1, 1) = b + c * rollingSignDerivative(qd(1), eps);
  return d;
}

DifferentialDriveModel::Vector2 DifferentialDriveModel::forwardDynamics(const Vector2& qd,
                                                        const Vector2& tau) const {
  return inverse_inertia_ * (tau - loadTorque(qd));
}

DifferentialDriveModel::Matrix2 DifferentialDriveModel::forwardDynamicsVelocityJacobian(const Vector2& qd) const {
  return -inverse_inertia_ * loadTorqueJacobian(qd);
}

DifferentialDriveModel::Vector2 DifferentialDriveModel::inverseDynamics(const Vector2& qd,
                                                        const Vector2& qdd) const {
  return inertia_ * qdd + loadTorque(qd);
}

double DifferentialDriveModel::kineticEnergy(const Vector2& qd) const {
  return 0.5 * qd.dot(inertia_ * qd);
}

DifferentialDriveModel::Vector2 DifferentialDriveModel::bodyVelocity(const Vector2& qd) const {
  return bodyVelocityJacobian() * qd;
}

DifferentialDriveModel::Matrix2 DifferentialDriveModel::bodyVelocityJacobian() const {
  const double r = params_.wheel_radius;
  const double L = params_.wheel_separation;
  Matrix2 jac;
  jac << r / 2.0, r / 2.0, r / L, -r / L;
  return jac;
}

DifferentialDriveModel::Pose DifferentialDriveModel::poseRate(const Pose& pose, const Vector2& qd) const {
  const Vector2 body = bodyVelocity(qd);
  return Pose(body(0) * std::cos(pose(2)), body(0) * std::sin(pose(2)), body(1));
}

DifferentialDriveModel::Matrix3 DifferentialDriveModel::poseRateJacobianPose(const Pose& pose,
                                                             const Vector2& qd) const {
  const double v = bodyVelocity(qd)(0);
  Matrix3 jac = Matrix3::Zero();  // the rate does not depend on the position (x, y)
  jac(0, 2) = -v * std::sin(pose(2));
  jac(1, 2) = v * std::cos(pose(2));
  return jac;
}

DifferentialDriveModel::Matrix32 DifferentialDriveModel::poseRateJacobianWheelRates(const Pose& pose) const {
  const Matrix2 body = bodyVelocityJacobian();
  Matrix32 jac;
  jac.row(0) = std::cos(pose(2)) * body.row(0);
  jac.row(1) = std::sin(pose(2)) * body.row(0);
  jac.row(2) = body.row(1);
  return jac;
}

DifferentialDriveModel::Vector2 DifferentialDriveModel::wheelPosition(const Pose& pose,
                                                      DifferentialDriveWheel wheel) const {
  // Left normal n = (−sin θ, cos θ); the right wheel sits at −(L/2) n so that a faster right
  // wheel (ω = (v1 − v2)/L > 0) turns the robot counter-clockwise.
  const double side = wheel == DifferentialDriveWheel::Right ? -1.0 : 1.0;
  const double half = 0.5 * params_.wheel_separation * side;
  return Vector2(pose(0) - half * std::sin(pose(2)), pose(1) + half * std::cos(pose(2)));
}

double DifferentialDriveModel::turningRadius(const Vector2& qd) const {
  const double difference = qd(0) - qd(1);
  if (difference == 0.0) return std::numeric_limits<double>::infinity();
  return 0.5 * params_.wheel_separation * (qd(0) + qd(1)) / difference;
}

}  // namespace flexplan
