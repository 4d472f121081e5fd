#include "dynamics/gough_stewart/gough_stewart.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace flexplan {
namespace {

using Matrix3x10 = Eigen::Matrix<double, 3, 10>;

// Standard-parameter column indices: [Ixx Ixy Ixz Iyy Iyz Izz sx sy sz m].
constexpr int kIxx = 0, kIxy = 1, kIxz = 2, kIyy = 3, kIyz = 4, kIzz = 5, kSx = 6, kSy = 7, kSz = 8,
              kMass = 9;
constexpr int kRing = 0, kStator = 1, kSlider = 2;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Matrix3d rotZ(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

void requireFinite(double value, const std::string& field) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument("gough_stewart: " + field + " must be a finite number, got " +
                                std::to_string(value));
  }
}

void requireNonNegative(double value, const std::string& field) {
  if (!std::isfinite(value) || value < 0.0) {
    std::ostringstream out;
    out << "gough_stewart: " << field << " must be a finite number >= 0, got " << value;
    throw std::invalid_argument(out.str());
  }
}

void validateBody(const GoughStewartBodyParams& body, const std::string& field) {
  requireNonNegative(body.mass, field + ".mass");
  for (int k = 0; k < 3; ++k) requireFinite(body.com(k), field + ".com");
  for (double value : body.inertia) requireFinite(value, field + ".inertia");
  const auto [ixx, iyy, izz, ixy, ixz, iyz] = body.inertia;
  Eigen::Matrix3d inertia;
  inertia << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  const double smallest =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly)
          .eigenvalues()
          .minCoeff();
  if (smallest < -1e-12 * std::max(1.0, inertia.norm())) {
    std::ostringstream out;
    out << "gough_stewart: " << field
        << ".inertia must be positive semidefinite, smallest eigenvalue " << smallest;
    throw std::invalid_argument(out.str());
  }
}

GoughStewartBodyConstants bodyConstants(const GoughStewartBodyParams& body) {
  GoughStewartBodyConstants c;
  c.mass = body.mass;
  c.first_moment = body.mass * body.com;
  const auto [ixx, iyy, izz, ixy, ixz, iyz] = body.inertia;
  Eigen::Matrix3d inertia;
  inertia << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  const Eigen::Matrix3d com_skew = skew(body.com);
  c.inertia_origin = inertia - body.mass * com_skew * com_skew;
  const Eigen::Matrix3d& i = c.inertia_origin;
  c.standard << i(0, 0), i(0, 1), i(0, 2), i(1, 1), i(1, 2), i(2, 2), c.first_moment, c.mass;
  return c;
}

/// Newton–Euler wrench of one body about its frame origin, base frame: force and moment for
/// angular velocity w, angular acceleration wd and origin acceleration a (gravity included).
struct BodyWrench {
  Eigen::Vector3d force, moment;
};
BodyWrench bodyWrench(const GoughStewartBodyConstants& body, const Eigen::Matrix3d& rotation,
                      const Eigen::Vector3d& w, const Eigen::Vector3d& wd,
                      const Eigen::Vector3d& a) {
  const Eigen::Vector3d wb = rotation.transpose() * w;
  const Eigen::Vector3d wdb = rotation.transpose() * wd;
  const Eigen::Vector3d ab = rotation.transpose() * a;
  const Eigen::Vector3d& s = body.first_moment;
  const Eigen::Matrix3d& inertia = body.inertia_origin;
  const Eigen::Vector3d force = body.mass * ab + wdb.cross(s) + wb.cross(wb.cross(s));
  const Eigen::Vector3d moment = inertia * wdb + wb.cross(inertia * wb) + s.cross(ab);
  return {rotation * force, rotation * moment};
}

/// Ω_F, Ω_M (3 x 10 each, body frame): force = Ω_F p, moment = Ω_M p for the standard
/// parameters p of one body, from body-frame w, wd, a.
void bodyRegressor(const Eigen::Vector3d& w, const Eigen::Vector3d& wd, const Eigen::Vector3d& a,
                   Matrix3x10& force, Matrix3x10& moment) {
  force.setZero();
  moment.setZero();
  force.block<3, 3>(0, kSx) = skew(wd) + skew(w) * skew(w);
  force.col(kMass) = a;
  auto bar = [](const Eigen::Vector3d& v) {
    Eigen::Matrix<double, 3, 6> m;
    m << v.x(), v.y(), v.z(), 0.0, 0.0, 0.0, 0.0, v.x(), 0.0, v.y(), v.z(), 0.0, 0.0, 0.0, v.x(),
        0.0, v.y(), v.z();
    return m;
  };
  moment.block<3, 6>(0, kIxx) = bar(wd) + skew(w) * bar(w);
  moment.block<3, 3>(0, kSx) = -skew(a);
}

double projected(const Eigen::Vector3d& axis, const Eigen::Vector3d& v) { return axis.dot(v); }

Eigen::Matrix3d zyxRateMatrix(double alpha, double beta) {
  const double ca = std::cos(alpha), sa = std::sin(alpha), cb = std::cos(beta), sb = std::sin(beta);
  Eigen::Matrix3d e;
  e << 0.0, -sa, ca * cb, 0.0, ca, sa * cb, 1.0, 0.0, -sb;
  return e;
}

/// Motion of the three leg bodies (base frame) from the strut state; kinematic terms scaled by
/// `moving` (0 for the gravity-only part).
struct LegMotion {
  Eigen::Vector3d z1, z2, w1, wd1, w2, wd2, slider_acceleration, base_acceleration;
  Eigen::Matrix3d stator_rotation, slider_rotation;
};
LegMotion legMotion(const GoughStewartLegState& s, bool moving, const Eigen::Vector3d& base_acc) {
  LegMotion m;
  m.z1 = s.axis1;
  m.z2 = -s.e_alpha;
  const double ad = moving ? s.qd(0) : 0.0, bd = moving ? s.qd(1) : 0.0;
  const double add = moving ? s.qdd(0) : 0.0, bdd = moving ? s.qdd(1) : 0.0;
  m.w1 = ad * m.z1;
  m.wd1 = add * m.z1;
  m.w2 = m.w1 + bd * m.z2;
  m.wd2 = m.wd1 + bdd * m.z2 + ad * bd * m.z1.cross(m.z2);
  m.base_acceleration = base_acc;
  m.slider_acceleration = (moving ? s.point_acceleration : Eigen::Vector3d::Zero()) + base_acc;
  m.stator_rotation.col(0) = -s.e_beta;
  m.stator_rotation.col(1) = s.u;
  m.stator_rotation.col(2) = -s.e_alpha;
  m.slider_rotation.col(0) = -s.e_beta;
  m.slider_rotation.col(1) = s.e_alpha;
  m.slider_rotation.col(2) = s.u;
  return m;
}

/// Partial velocities of body b of a leg w.r.t. (α̇, β̇, l̇), base frame: translational P_T of
/// the frame origin and rotational P_R (3 x 3, one column per joint rate).
void partialVelocities(const GoughStewartLegState& s, const LegMotion& m, int body,
                       Eigen::Matrix3d& translational, Eigen::Matrix3d& rotational) {
  translational.setZero();
  rotational.setZero();
  rotational.col(0) = m.z1;
  if (body == kRing) return;
  rotational.col(1) = m.z2;
  if (body == kStator) return;
  const Eigen::Vector3d arm = s.q(2) * s.u;
  translational.col(0) = m.z1.cross(arm);
  translational.col(1) = m.z2.cross(arm);
  translational.col(2) = s.u;
}

Eigen::Vector3d frictionForce(const GoughStewartStrutFriction& f, const Eigen::Vector3d& qd,
                              double epsilon) {
  return {f.alpha_dry * smoothSign(qd(0), epsilon), f.beta_dry * smoothSign(qd(1), epsilon),
          f.length_dry * smoothSign(qd(2), epsilon) + f.length_viscous * qd(2)};
}

/// Body-frame kinematics of body b of a leg for the regressor.
const Eigen::Matrix3d& bodyRotation(const GoughStewartLegState& s, const LegMotion& m, int body) {
  if (body == kRing) return s.ring_rotation;
  return body == kStator ? m.stator_rotation : m.slider_rotation;
}

/// The leg body's 3 x 10 joint-space regressor Q_j = Y p (standard parameters p of the body).
Matrix3x10 legBodyRegressor(const GoughStewartLegState& s, const LegMotion& m, int body) {
  const Eigen::Matrix3d& r = bodyRotation(s, m, body);
  const Eigen::Vector3d w = body == kRing ? m.w1 : m.w2;
  const Eigen::Vector3d wd = body == kRing ? m.wd1 : m.wd2;
  const Eigen::Vector3d a = body == kSlider ? m.slider_acceleration : m.base_acceleration;
  Matrix3x10 force, moment;
  bodyRegressor(r.transpose() * w, r.transpose() * wd, r.transpose() * a, force, moment);
  Eigen::Matrix3d pt, pr;
  partialVelocities(s, m, body, pt, pr);
  return (r.transpose() * pt).transpose() * force + (r.transpose() * pr).transpose() * moment;
}

}  // namespace

double smoothSign(double v, double epsilon) {
  if (epsilon > 0.0) return std::tanh(v / epsilon);
  return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
}

void GoughStewartParams::validate() const {
  for (int k = 0; k < 3; ++k) requireFinite(gravity(k), "gravity");
  requireNonNegative(coulomb_smoothing, "coulomb_smoothing");
  validateBody(platform, "platform");
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const GoughStewartLegParams& leg = legs[static_cast<std::size_t>(j)];
    const std::string field = "legs[" + std::to_string(j) + "]";
    for (int k = 0; k < 3; ++k) {
      requireFinite(leg.base_point(k), field + ".base_point");
      requireFinite(leg.platform_point(k), field + ".platform_point");
    }
    requireFinite(leg.frame_angle, field + ".frame_angle");
    validateBody(leg.ring, field + ".ring");
    validateBody(leg.stator, field + ".stator");
    validateBody(leg.slider, field + ".slider");
    requireNonNegative(leg.friction.length_dry, field + ".friction.length_dry");
    requireNonNegative(leg.friction.length_viscous, field + ".friction.length_viscous");
    requireNonNegative(leg.friction.alpha_dry, field + ".friction.alpha_dry");
    requireNonNegative(leg.friction.beta_dry, field + ".friction.beta_dry");
  }
}

GoughStewartParams GoughStewartParams::palidaReconstruction() {
  constexpr double kDeg = std::numbers::pi / 180.0;
  constexpr std::array<double, 6> kBaseAngles{-15.0, 15.0, 105.0, 135.0, 225.0, 255.0};
  constexpr std::array<double, 6> kPlatformAngles{-45.0, 45.0, 75.0, 165.0, 195.0, 285.0};
  GoughStewartParams p;
  p.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  p.platform.mass = 4.0;
  p.platform.inertia = {0.04, 0.04, 0.08, 0.0, 0.0, 0.0};
  for (std::size_t j = 0; j < 6; ++j) {
    GoughStewartLegParams& leg = p.legs[j];
    const double phi = kBaseAngles[j] * kDeg, psi = kPlatformAngles[j] * kDeg;
    leg.base_point = 0.40 * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
    leg.platform_point = 0.20 * Eigen::Vector3d(std::cos(psi), std::sin(psi), 0.0);
    leg.frame_angle = phi;
    leg.ring = {0.5, Eigen::Vector3d::Zero(), {0.002, 0.002, 0.002, 0.0, 0.0, 0.0}};
    leg.stator = {6.0, Eigen::Vector3d(0.0, 0.15, 0.0), {0.04, 0.005, 0.04, 0.0, 0.0, 0.0}};
    leg.slider = {1.5, Eigen::Vector3d(0.0, 0.0, -0.20), {0.02, 0.02, 0.001, 0.0, 0.0, 0.0}};
    leg.friction = {20.0, 60.0, 0.5, 0.5};
  }
  return p;
}

GoughStewartModel::GoughStewartModel(GoughStewartParams params) : params_(std::move(params)) {
  params_.validate();
  platform_ = bodyConstants(params_.platform);
  for (std::size_t j = 0; j < legs_.size(); ++j) {
    const GoughStewartLegParams& p = params_.legs[j];
    GoughStewartLegConstants& c = legs_[j];
    c.base_point = p.base_point;
    c.platform_point = p.platform_point;
    c.frame = rotZ(p.frame_angle);
    c.bodies = {bodyConstants(p.ring), bodyConstants(p.stator), bodyConstants(p.slider)};
    c.friction = p.friction;
  }
}

GoughStewartData::GoughStewartData(const GoughStewartModel& /*model*/) {
  transpose_lu.compute(Matrix6d::Identity());
  mass_lu.compute(Matrix6d::Identity());
}

void evaluateKinematics(const GoughStewartModel& model, GoughStewartData& data,
                        const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation) {
  data.position = position;
  data.rotation = rotation;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const GoughStewartLegConstants& c = model.leg(j);
    GoughStewartLegState& s = data.legs[static_cast<std::size_t>(j)];
    s.platform_point = rotation * c.platform_point;
    s.strut = position + s.platform_point - c.base_point;
    s.local = c.frame.transpose() * s.strut;
    const double x = s.local.x(), y = s.local.y(), z = s.local.z();
    const double rho = std::hypot(x, z), length = s.local.norm();
    s.q << std::atan2(x, z), std::atan2(y, rho), length;
    const double sa = std::sin(s.q(0)), ca = std::cos(s.q(0));
    const double sb = std::sin(s.q(1)), cb = std::cos(s.q(1));
    s.u = s.strut / length;
    s.e_alpha = c.frame * Eigen::Vector3d(ca, 0.0, -sa);
    s.e_beta = c.frame * Eigen::Vector3d(-sa * sb, cb, -ca * sb);
    s.axis1 = c.frame.col(1);
    s.ring_rotation.col(0) = c.frame * Eigen::Vector3d(-sa, 0.0, -ca);
    s.ring_rotation.col(1) = -s.e_alpha;
    s.ring_rotation.col(2) = s.axis1;
    const std::array<Eigen::Vector3d, 3> rows{s.e_alpha / (length * cb), s.e_beta / length, s.u};
    for (int k = 0; k < 3; ++k) {
      s.rate_map.block<1, 3>(k, 0) = rows[static_cast<std::size_t>(k)].transpose();
      s.rate_map.block<1, 3>(k, 3) =
          s.platform_point.cross(rows[static_cast<std::size_t>(k)]).transpose();
    }
    data.inverse_jacobian.row(j) = s.rate_map.row(2);
  }
  data.transpose_lu.compute(data.inverse_jacobian.transpose());
}

void evaluateRates(const GoughStewartModel& /*model*/, GoughStewartData& data,
                   const Vector6d& twist, const Vector6d& twist_rate) {
  const Eigen::Vector3d v = twist.head<3>(), w = twist.tail<3>();
  const Eigen::Vector3d a = twist_rate.head<3>(), wd = twist_rate.tail<3>();
  data.twist = twist;
  data.twist_rate = twist_rate;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    GoughStewartLegState& s = data.legs[static_cast<std::size_t>(j)];
    const Eigen::Vector3d& p = s.platform_point;
    s.point_velocity = v + w.cross(p);
    s.point_acceleration = a + wd.cross(p) + w.cross(w.cross(p));
    s.qd = s.rate_map.leftCols<3>() * s.point_velocity;
    const double l = s.q(2), sb = std::sin(s.q(1)), cb = std::cos(s.q(1));
    const double ad = s.qd(0), bd = s.qd(1), ld = s.qd(2);
    // Second derivatives of the spherical coordinates of r = l u(α, β).
    s.qdd(0) = (s.e_alpha.dot(s.point_acceleration) - 2.0 * ld * cb * ad + 2.0 * l * sb * ad * bd) /
               (l * cb);
    s.qdd(1) = (s.e_beta.dot(s.point_acceleration) - 2.0 * ld * bd - l * cb * sb * ad * ad) / l;
    s.qdd(2) = s.u.dot(s.point_acceleration) + l * (cb * cb * ad * ad + bd * bd);
    const Eigen::Vector3d ud = (s.point_velocity - ld * s.u) / l;
    data.inverse_jacobian_rate.block<1, 3>(j, 0) = ud.transpose();
    data.inverse_jacobian_rate.block<1, 3>(j, 3) =
        (w.cross(p).cross(s.u) + p.cross(ud)).transpose();
  }
}

double conditionNumber(const GoughStewartData& data) {
  const Eigen::JacobiSVD<Matrix6d> svd(data.inverse_jacobian);
  const double smallest = svd.singularValues()(5);
  if (!(smallest > 0.0)) return std::numeric_limits<double>::infinity();
  return svd.singularValues()(0) / smallest;
}

std::array<Eigen::Isometry3d, 3> strutChainFrames(const GoughStewartModel& model, int leg,
                                                  const Eigen::Vector3d& joints) {
  const GoughStewartLegConstants& c = model.leg(leg);
  const double half_pi = std::numbers::pi / 2.0;
  const std::array<double, 3> theta{joints(0) + half_pi, joints(1) + half_pi, 0.0};
  const std::array<double, 3> d{0.0, 0.0, joints(2)};
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = c.frame;
  t.translation() = c.base_point;
  std::array<Eigen::Isometry3d, 3> frames;
  for (std::size_t i = 0; i < 3; ++i) {
    t = t * Eigen::AngleAxisd(-half_pi, Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(theta[i], Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0.0, 0.0, d[i]);
    frames[i] = t;
  }
  return frames;
}

void platformWrench(const GoughStewartModel& model, GoughStewartData& data,
                    const GoughStewartForceTerms& terms, Eigen::Ref<Vector6d> wrench) {
  const Eigen::Vector3d base_acc =
      terms.gravity ? Eigen::Vector3d(-model.params().gravity) : Eigen::Vector3d::Zero();
  const double epsilon = model.params().coulomb_smoothing;
  const bool moving = terms.inertial;
  const Vector6d twist = moving ? data.twist : Vector6d::Zero();
  const Vector6d rate = moving ? data.twist_rate : Vector6d::Zero();
  const BodyWrench platform = bodyWrench(model.platform(), data.rotation, twist.tail<3>(),
                                         rate.tail<3>(), rate.head<3>() + base_acc);
  wrench.head<3>() = platform.force;
  wrench.tail<3>() = platform.moment;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const GoughStewartLegConstants& c = model.leg(j);
    GoughStewartLegState& s = data.legs[static_cast<std::size_t>(j)];
    const LegMotion m = legMotion(s, moving, base_acc);
    const BodyWrench ring = bodyWrench(c.bodies[kRing], s.ring_rotation, m.w1, m.wd1, base_acc);
    const BodyWrench stator =
        bodyWrench(c.bodies[kStator], m.stator_rotation, m.w2, m.wd2, base_acc);
    const BodyWrench slider =
        bodyWrench(c.bodies[kSlider], m.slider_rotation, m.w2, m.wd2, m.slider_acceleration);
    const Eigen::Vector3d outer =
        stator.moment + slider.moment + (s.q(2) * s.u).cross(slider.force);
    s.joint_force << projected(m.z1, ring.moment + outer), projected(m.z2, outer),
        projected(s.u, slider.force);
    s.friction_force =
        terms.friction ? frictionForce(c.friction, s.qd, epsilon) : Eigen::Vector3d::Zero();
    wrench.noalias() += s.rate_map.transpose() * (s.joint_force + s.friction_force);
  }
  data.wrench = wrench;
}

void inverseDynamics(const GoughStewartModel& model, GoughStewartData& data,
                     const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     const Vector6d& twist, const Vector6d& twist_rate, Eigen::Ref<Vector6d> forces,
                     const GoughStewartForceTerms& terms) {
  evaluateKinematics(model, data, position, rotation);
  evaluateRates(model, data, twist, twist_rate);
  platformWrench(model, data, terms, data.wrench);
  forces = data.transpose_lu.solve(data.wrench);
}

GoughStewartForceSplit inverseDynamicsSplit(const GoughStewartModel& model, GoughStewartData& data,
                                       const Eigen::Vector3d& position,
                                       const Eigen::Matrix3d& rotation, const Vector6d& twist,
                                       const Vector6d& twist_rate) {
  evaluateKinematics(model, data, position, rotation);
  evaluateRates(model, data, twist, twist_rate);
  GoughStewartForceSplit split;
  Vector6d wrench;
  platformWrench(model, data, {true, false, false}, wrench);
  split.inertial = forceTransform(data, wrench);
  platformWrench(model, data, {false, true, false}, wrench);
  split.gravity = forceTransform(data, wrench);
  platformWrench(model, data, {false, false, true}, wrench);
  split.friction = forceTransform(data, wrench);
  split.total = split.inertial + split.gravity + split.friction;
  return split;
}

Vector6d forceTransform(const GoughStewartData& data, const Vector6d& wrench) {
  return data.transpose_lu.solve(wrench);
}

void fullRegressor(const GoughStewartModel& model, GoughStewartData& data,
                   Eigen::Ref<Eigen::Matrix<double, 6, kGoughStewartFullParameters>> regressor) {
  const Eigen::Vector3d base_acc = -model.params().gravity;
  const Eigen::Matrix3d& r = data.rotation;
  Matrix3x10 force, moment;
  bodyRegressor(r.transpose() * data.twist.tail<3>(), r.transpose() * data.twist_rate.tail<3>(),
                r.transpose() * (data.twist_rate.head<3>() + base_acc), force, moment);
  regressor.block<3, 10>(0, 0) = r * force;
  regressor.block<3, 10>(3, 0) = r * moment;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const GoughStewartLegState& s = data.legs[static_cast<std::size_t>(j)];
    const LegMotion m = legMotion(s, true, base_acc);
    for (int b = 0; b < 3; ++b) {
      regressor.block<6, 10>(0, 10 + 30 * j + 10 * b) =
          s.rate_map.transpose() * legBodyRegressor(s, m, b);
    }
  }
}

void baseRegressor(const GoughStewartModel& model, GoughStewartData& data,
                   GoughStewartRegressor& regressor) {
  const Eigen::Vector3d base_acc = -model.params().gravity;
  const double epsilon = model.params().coulomb_smoothing;
  const Eigen::Matrix3d& r = data.rotation;
  Matrix3x10 force, moment;
  bodyRegressor(r.transpose() * data.twist.tail<3>(), r.transpose() * data.twist_rate.tail<3>(),
                r.transpose() * (data.twist_rate.head<3>() + base_acc), force, moment);
  constexpr std::array<int, 5> kPlatformColumns{kIxx, kIyy, kIzz, kSz, kMass};
  for (std::size_t k = 0; k < kPlatformColumns.size(); ++k) {
    regressor.rigid.block<3, 1>(0, 5 + static_cast<int>(k)) = r * force.col(kPlatformColumns[k]);
    regressor.rigid.block<3, 1>(3, 5 + static_cast<int>(k)) = r * moment.col(kPlatformColumns[k]);
  }
  regressor.rigid.leftCols<5>().setZero();
  regressor.friction.setZero();
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const GoughStewartLegState& s = data.legs[static_cast<std::size_t>(j)];
    const LegMotion m = legMotion(s, true, base_acc);
    const Matrix3x10 ring = legBodyRegressor(s, m, kRing);
    const Matrix3x10 stator = legBodyRegressor(s, m, kStator);
    const Matrix3x10 slider = legBodyRegressor(s, m, kSlider);
    Eigen::Matrix<double, 3, 5> joint;
    joint << ring.col(kIzz), stator.col(kIxx), stator.col(kIzz), stator.col(kSy), slider.col(kSz);
    regressor.rigid.leftCols<5>().noalias() += s.rate_map.transpose() * joint;
    regressor.friction.col(j) = s.rate_map.row(2).transpose() * smoothSign(s.qd(2), epsilon);
    regressor.friction.col(6 + j) = s.rate_map.row(2).transpose() * s.qd(2);
    regressor.friction.col(12) += s.rate_map.row(0).transpose() * smoothSign(s.qd(0), epsilon);
    regressor.friction.col(13) += s.rate_map.row(1).transpose() * smoothSign(s.qd(1), epsilon);
  }
  regressor.actuator_rigid = data.transpose_lu.solve(regressor.rigid);
  regressor.actuator_friction = data.transpose_lu.solve(regressor.friction);
}

Eigen::Matrix<double, kGoughStewartBaseParameters, 1> baseParameters(const GoughStewartModel& model) {
  const GoughStewartLegConstants& leg = model.leg(0);
  const Eigen::Matrix3d& i1 = leg.bodies[kRing].inertia_origin;
  const Eigen::Matrix3d& i2 = leg.bodies[kStator].inertia_origin;
  const Eigen::Matrix3d& i3 = leg.bodies[kSlider].inertia_origin;
  const GoughStewartBodyConstants& e = model.platform();
  Eigen::Vector3d squares = Eigen::Vector3d::Zero();  // Σ m3 b², per axis
  double sum_z = 0.0, slider_mass = 0.0;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const double m3 = model.leg(j).bodies[kSlider].mass;
    const Eigen::Vector3d& b = model.leg(j).platform_point;
    squares += m3 * b.cwiseProduct(b);
    sum_z += m3 * b.z();
    slider_mass += m3;
  }
  Eigen::Matrix<double, kGoughStewartBaseParameters, 1> p;
  p << i1(2, 2) + i2(1, 1) + i3(2, 2), i2(0, 0) + i3(0, 0) - i2(1, 1) - i3(2, 2),
      i2(2, 2) + i3(1, 1), leg.bodies[kStator].first_moment.y(),
      leg.bodies[kSlider].first_moment.z(), e.inertia_origin(0, 0) + squares.y() + squares.z(),
      e.inertia_origin(1, 1) + squares.x() + squares.z(),
      e.inertia_origin(2, 2) + squares.x() + squares.y(), e.first_moment.z() + sum_z,
      e.mass + slider_mass;
  return p;
}

Eigen::Matrix<double, kGoughStewartFrictionParameters, 1> frictionParameters(
    const GoughStewartModel& model) {
  Eigen::Matrix<double, kGoughStewartFrictionParameters, 1> p;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    p(j) = model.leg(j).friction.length_dry;
    p(6 + j) = model.leg(j).friction.length_viscous;
  }
  p(12) = model.leg(0).friction.alpha_dry;
  p(13) = model.leg(0).friction.beta_dry;
  return p;
}

Eigen::Matrix<double, kGoughStewartFullParameters, 1> fullParameters(const GoughStewartModel& model) {
  Eigen::Matrix<double, kGoughStewartFullParameters, 1> p;
  p.head<10>() = model.platform().standard;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    for (int b = 0; b < 3; ++b) {
      p.segment<10>(10 + 30 * j + 10 * b) =
          model.leg(j).bodies[static_cast<std::size_t>(b)].standard;
    }
  }
  return p;
}

std::string baseParameterAssumptions(const GoughStewartModel& model, double tol) {
  const double scale = 1.0 + fullParameters(model).cwiseAbs().maxCoeff();
  const double limit = tol * scale;
  auto off = [&](double value) { return std::abs(value) > limit; };
  constexpr std::array<const char*, 3> kNames{"ring", "stator", "slider"};
  const GoughStewartLegConstants& first = model.leg(0);
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const GoughStewartLegConstants& leg = model.leg(j);
    const std::string field = "legs[" + std::to_string(j) + "].";
    for (std::size_t b = 0; b < 3; ++b) {
      const Eigen::Matrix<double, 10, 1>& p = leg.bodies[b].standard;
      if ((p - first.bodies[b].standard).cwiseAbs().maxCoeff() > limit) {
        return field + kNames[b] + " differs from legs[0]." + kNames[b];
      }
      if (b != kRing && (off(p(kIxy)) || off(p(kIxz)) || off(p(kIyz)))) {
        return field + kNames[b] + ": inertia not diagonal in its frame";
      }
    }
    const Eigen::Matrix<double, 10, 1>& ring = leg.bodies[kRing].standard;
    const Eigen::Matrix<double, 10, 1>& stator = leg.bodies[kStator].standard;
    const Eigen::Matrix<double, 10, 1>& slider = leg.bodies[kSlider].standard;
    if (off(ring(kSx)) || off(ring(kSy))) return field + "ring: centre of mass off its axis";
    if (off(stator(kSx)) || off(stator(kSz))) return field + "stator: centre of mass off the strut";
    if (off(slider(kSx)) || off(slider(kSy))) return field + "slider: centre of mass off the strut";
    if (std::abs(leg.friction.alpha_dry - first.friction.alpha_dry) > limit ||
        std::abs(leg.friction.beta_dry - first.friction.beta_dry) > limit) {
      return field + "friction: cardan dry friction differs from legs[0]";
    }
  }
  const Eigen::Matrix<double, 10, 1>& e = model.platform().standard;
  if (off(e(kIxy)) || off(e(kIxz)) || off(e(kIyz))) return "platform: inertia not diagonal";
  if (off(e(kSx)) || off(e(kSy))) return "platform: centre of mass off the z axis";
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), products = Eigen::Vector3d::Zero();
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const Eigen::Vector3d& b = model.leg(j).platform_point;
    sum += b;
    products += Eigen::Vector3d(b.x() * b.y(), b.x() * b.z(), b.y() * b.z());
  }
  if (off(sum.x()) || off(sum.y())) return "platform points: Σ b_x, Σ b_y not zero";
  if (products.cwiseAbs().maxCoeff() > limit) return "platform points: Σ b_x b_y etc. not zero";
  return {};
}

const std::array<const char*, kGoughStewartBaseParameters>& baseParameterNames() {
  static const std::array<const char*, kGoughStewartBaseParameters> names{"Izz1+Iyy2+Izz3",
                                                                     "Ixx2+Ixx3-Iyy2-Izz3",
                                                                     "Izz2+Iyy3",
                                                                     "sy2",
                                                                     "sz3",
                                                                     "IxxE+m3*sum(by^2+bz^2)",
                                                                     "IyyE+m3*sum(bx^2+bz^2)",
                                                                     "IzzE+m3*sum(bx^2+by^2)",
                                                                     "szE+m3*sum(bz)",
                                                                     "mE+6*m3"};
  return names;
}

const std::array<const char*, kGoughStewartFrictionParameters>& frictionParameterNames() {
  static const std::array<const char*, kGoughStewartFrictionParameters> names{
      "r1_l1", "r1_l2", "r1_l3", "r1_l4", "r1_l5", "r1_l6",    "r2_l1",
      "r2_l2", "r2_l3", "r2_l4", "r2_l5", "r2_l6", "r1_alpha", "r1_beta"};
  return names;
}

namespace {
/// M columns from unit twist rates at rest, at the kinematics already in data.
void massMatrixAtKinematics(const GoughStewartModel& model, GoughStewartData& data) {
  Vector6d column;
  for (int k = 0; k < 6; ++k) {
    evaluateRates(model, data, Vector6d::Zero(), Vector6d::Unit(k));
    platformWrench(model, data, {true, false, false}, column);
    data.mass_matrix.col(k) = column;
  }
  // Symmetric by construction up to rounding: average the triangles.
  data.mass_matrix = 0.5 * (data.mass_matrix + data.mass_matrix.transpose()).eval();
}

bool finiteAndInvertible(const Eigen::PartialPivLU<Matrix6d>& lu) {
  const double rcond = lu.rcond();
  return std::isfinite(rcond) && rcond > 1e-14;
}
}  // namespace

void massMatrix(const GoughStewartModel& model, GoughStewartData& data,
                const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                Eigen::Ref<Matrix6d> mass) {
  evaluateKinematics(model, data, position, rotation);
  massMatrixAtKinematics(model, data);
  mass = data.mass_matrix;
}

bool forwardDynamics(const GoughStewartModel& model, GoughStewartData& data,
                     const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     const Vector6d& twist, const Vector6d& forces,
                     Eigen::Ref<Vector6d> twist_rate) {
  evaluateKinematics(model, data, position, rotation);
  if (!finiteAndInvertible(data.transpose_lu)) return false;
  massMatrixAtKinematics(model, data);
  data.mass_lu.compute(data.mass_matrix);
  if (!finiteAndInvertible(data.mass_lu)) return false;
  evaluateRates(model, data, twist, Vector6d::Zero());
  Vector6d bias;
  platformWrench(model, data, {}, bias);
  const Vector6d applied = data.inverse_jacobian.transpose() * forces;
  const Vector6d result = data.mass_lu.solve(applied - bias);
  if (!result.allFinite()) return false;
  twist_rate = result;
  return true;
}

double kineticEnergy(const GoughStewartModel& model, GoughStewartData& data,
                     const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     const Vector6d& twist) {
  evaluateKinematics(model, data, position, rotation);
  evaluateRates(model, data, twist, Vector6d::Zero());
  auto rotational = [](const GoughStewartBodyConstants& b, const Eigen::Matrix3d& r,
                       const Eigen::Vector3d& w) {
    const Eigen::Vector3d wb = r.transpose() * w;
    return 0.5 * wb.dot(b.inertia_origin * wb);
  };
  auto moving = [&](const GoughStewartBodyConstants& b, const Eigen::Matrix3d& r,
                    const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
    return 0.5 * b.mass * v.squaredNorm() + v.dot(w.cross(r * b.first_moment)) +
           rotational(b, r, w);
  };
  double energy = moving(model.platform(), rotation, twist.head<3>(), twist.tail<3>());
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const GoughStewartLegConstants& c = model.leg(j);
    const GoughStewartLegState& s = data.legs[static_cast<std::size_t>(j)];
    const LegMotion m = legMotion(s, true, Eigen::Vector3d::Zero());
    energy += rotational(c.bodies[kRing], s.ring_rotation, m.w1) +
              rotational(c.bodies[kStator], m.stator_rotation, m.w2) +
              moving(c.bodies[kSlider], m.slider_rotation, s.point_velocity, m.w2);
  }
  return energy;
}

double potentialEnergy(const GoughStewartModel& model, GoughStewartData& data,
                       const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation) {
  evaluateKinematics(model, data, position, rotation);
  const Eigen::Vector3d& g = model.params().gravity;
  auto weight = [&](const GoughStewartBodyConstants& b, const Eigen::Vector3d& origin,
                    const Eigen::Matrix3d& r) {
    return -g.dot(b.mass * origin + r * b.first_moment);
  };
  double energy = weight(model.platform(), position, rotation);
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const GoughStewartLegConstants& c = model.leg(j);
    const GoughStewartLegState& s = data.legs[static_cast<std::size_t>(j)];
    const LegMotion m = legMotion(s, false, Eigen::Vector3d::Zero());
    energy += weight(c.bodies[kRing], c.base_point, s.ring_rotation) +
              weight(c.bodies[kStator], c.base_point, m.stator_rotation) +
              weight(c.bodies[kSlider], c.base_point + s.strut, m.slider_rotation);
  }
  return energy;
}

double frictionPower(const GoughStewartModel& model, GoughStewartData& data,
                     const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                     const Vector6d& twist) {
  evaluateKinematics(model, data, position, rotation);
  evaluateRates(model, data, twist, Vector6d::Zero());
  double power = 0.0;
  for (int j = 0; j < kGoughStewartLegs; ++j) {
    const GoughStewartLegState& s = data.legs[static_cast<std::size_t>(j)];
    power += frictionForce(model.leg(j).friction, s.qd, model.params().coulomb_smoothing).dot(s.qd);
  }
  return power;
}

const char* toString(GoughStewartFkStatus status) {
  switch (status) {
    case GoughStewartFkStatus::Converged:
      return "Converged";
    case GoughStewartFkStatus::MaxIterations:
      return "MaxIterations";
    case GoughStewartFkStatus::Singular:
      return "Singular";
    case GoughStewartFkStatus::InvalidInput:
      return "InvalidInput";
  }
  return "Unknown";
}

void GoughStewartFkOptions::validate() const {
  if (max_iterations <= 0) {
    throw std::invalid_argument("hexapod forward kinematics: max_iterations must be > 0, got " +
                                std::to_string(max_iterations));
  }
  if (!std::isfinite(tolerance) || tolerance <= 0.0) {
    throw std::invalid_argument("hexapod forward kinematics: tolerance must be > 0, got " +
                                std::to_string(tolerance));
  }
}

Eigen::Matrix3d goughStewartRotation(const Vector6d& pose) {
  return (Eigen::AngleAxisd(pose(3), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pose(4), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pose(5), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

GoughStewartFkResult forwardKinematics(const GoughStewartModel& model, GoughStewartData& data,
                                  const Vector6d& lengths, const Vector6d& start,
                                  const GoughStewartFkOptions& options) {
  options.validate();
  GoughStewartFkResult result;
  result.pose = start;
  if (!lengths.allFinite() || !start.allFinite() || (lengths.array() <= 0.0).any()) return result;
  for (result.iterations = 0;; ++result.iterations) {
    evaluateKinematics(model, data, result.pose.head<3>(), goughStewartRotation(result.pose));
    Vector6d residual;
    for (int j = 0; j < kGoughStewartLegs; ++j)
      residual(j) = data.legs[static_cast<std::size_t>(j)].q(2) - lengths(j);
    result.residual = residual.cwiseAbs().maxCoeff();
    if (!std::isfinite(result.residual)) {
      result.status = GoughStewartFkStatus::Singular;
      return result;
    }
    if (result.residual <= options.tolerance) {
      result.status = GoughStewartFkStatus::Converged;
      return result;
    }
    if (result.iterations == options.max_iterations) {
      result.status = GoughStewartFkStatus::MaxIterations;
      return result;
    }
    // ∂l/∂s = J⁻¹ diag(I, E(ψ)): twist = (ṗ, E ψ̇).
    Matrix6d jacobian = data.inverse_jacobian;
    jacobian.rightCols<3>() =
        data.inverse_jacobian.rightCols<3>() * zyxRateMatrix(result.pose(3), result.pose(4));
    const Eigen::PartialPivLU<Matrix6d> lu(jacobian);
    if (!finiteAndInvertible(lu)) {
      result.status = GoughStewartFkStatus::Singular;
      return result;
    }
    result.pose -= lu.solve(residual);
  }
}

}  // namespace flexplan
