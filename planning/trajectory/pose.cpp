#include "planning/trajectory/pose.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

// Sines and cosines of α and β: everything in E and its derivatives is built from these.
struct AlphaBeta {
  double sa, ca, sb, cb;
  explicit AlphaBeta(const Eigen::Vector3d& abg)
      : sa(std::sin(abg(0))), ca(std::cos(abg(0))), sb(std::sin(abg(1))), cb(std::cos(abg(1))) {}
};

Eigen::Matrix3d rateMap(const AlphaBeta& t) {
  Eigen::Matrix3d e;
  e << 0.0, -t.sa, t.ca * t.cb,  //
      0.0, t.ca, t.sa * t.cb,    //
      1.0, 0.0, -t.sb;
  return e;
}

// ∂E/∂α and ∂E/∂β (∂E/∂γ = 0).
Eigen::Matrix3d rateMapDAlpha(const AlphaBeta& t) {
  Eigen::Matrix3d e;
  e << 0.0, -t.ca, -t.sa * t.cb,  //
      0.0, -t.sa, t.ca * t.cb,    //
      0.0, 0.0, 0.0;
  return e;
}

Eigen::Matrix3d rateMapDBeta(const AlphaBeta& t) {
  Eigen::Matrix3d e;
  e << 0.0, 0.0, -t.ca * t.sb,  //
      0.0, 0.0, -t.sa * t.sb,   //
      0.0, 0.0, -t.cb;
  return e;
}

// Second partials ∂²E/∂α², ∂²E/∂α∂β, ∂²E/∂β².
Eigen::Matrix3d rateMapDAlphaAlpha(const AlphaBeta& t) {
  Eigen::Matrix3d e;
  e << 0.0, t.sa, -t.ca * t.cb,  //
      0.0, -t.ca, -t.sa * t.cb,  //
      0.0, 0.0, 0.0;
  return e;
}

Eigen::Matrix3d rateMapDAlphaBeta(const AlphaBeta& t) {
  Eigen::Matrix3d e;
  e << 0.0, 0.0, t.sa * t.sb,  //
      0.0, 0.0, -t.ca * t.sb,  //
      0.0, 0.0, 0.0;
  return e;
}

Eigen::Matrix3d rateMapDBetaBeta(const AlphaBeta& t) {
  Eigen::Matrix3d e;
  e << 0.0, 0.0, -t.ca * t.cb,  //
      0.0, 0.0, -t.sa * t.cb,   //
      0.0, 0.0, t.sb;
  return e;
}

}  // namespace

Eigen::Matrix3d rotationFromZYX(const Eigen::Vector3d& abg) {
  const AlphaBeta t(abg);
  const double sg = std::sin(abg(2));
  const double cg = std::cos(abg(2));
  Eigen::Matrix3d r;
  r << t.ca * t.cb, t.ca * t.sb * sg - t.sa * cg, t.ca * t.sb * cg + t.sa * sg,  //
      t.sa * t.cb, t.sa * t.sb * sg + t.ca * cg, t.sa * t.sb * cg - t.ca * sg,   //
      -t.sb, t.cb * sg, t.cb * cg;
  return r;
}

Eigen::Vector3d zyxFromRotation(const Eigen::Matrix3d& r) {
  // First column = (cα cβ, sα cβ, -sβ): its horizontal length is |cos β| with β ∈ [-π/2, π/2].
  const double cb = std::hypot(r(0, 0), r(1, 0));
  const double beta = std::atan2(-r(2, 0), cb);
  if (cb < kGimbalLockTolerance) {
    // With γ = 0 the second column is Rz(α) e_y = (-sin α, cos α, 0) for either sign of β.
    return {std::atan2(-r(0, 1), r(1, 1)), beta, 0.0};
  }
  return {std::atan2(r(1, 0), r(0, 0)), beta, std::atan2(r(2, 1), r(2, 2))};
}

Pose poseFromCoordinates(const PoseCoordinates& s) {
  return {s.head<3>(), rotationFromZYX(s.tail<3>())};
}

PoseCoordinates coordinatesFromPose(const Pose& pose) {
  PoseCoordinates s;
  s << pose.position, zyxFromRotation(pose.rotation);
  return s;
}

Eigen::Matrix3d zyxRateMap(const Eigen::Vector3d& abg) { return rateMap(AlphaBeta(abg)); }

Eigen::Matrix3d zyxRateMapDerivative(const Eigen::Vector3d& abg, const Eigen::Vector3d& abg_rate) {
  const AlphaBeta t(abg);
  return rateMapDAlpha(t) * abg_rate(0) + rateMapDBeta(t) * abg_rate(1);
}

Eigen::Vector3d zyxRateFromAngularVelocity(const Eigen::Vector3d& abg,
                                           const Eigen::Vector3d& omega) {
  const AlphaBeta t(abg);
  if (std::abs(t.cb) < kGimbalLockTolerance)
    throw std::invalid_argument(
        "zyxRateFromAngularVelocity: expected |cos β| >= " + std::to_string(kGimbalLockTolerance) +
        " (away from gimbal lock), got β = " + std::to_string(abg(1)) + " rad");
  // Rows 1-2 of E give cos β · γ̇ and β̇ from the horizontal part of ω; row 3 then gives α̇.
  const double gamma_rate = (t.ca * omega(0) + t.sa * omega(1)) / t.cb;
  const double beta_rate = -t.sa * omega(0) + t.ca * omega(1);
  return {omega(2) + t.sb * gamma_rate, beta_rate, gamma_rate};
}

ZyxAngularMotion zyxAngularMotion(const Eigen::Vector3d& abg, const Eigen::Vector3d& abg_rate,
                                  const Eigen::Vector3d& abg_acceleration) {
  const AlphaBeta t(abg);
  const double ad = abg_rate(0);
  const double bd = abg_rate(1);
  const Eigen::Matrix3d ea = rateMapDAlpha(t);
  const Eigen::Matrix3d eb = rateMapDBeta(t);
  const Eigen::Matrix3d eab = rateMapDAlphaBeta(t);
  // Time derivatives of ∂E/∂α and ∂E/∂β along the path.
  const Eigen::Matrix3d ea_dot = rateMapDAlphaAlpha(t) * ad + eab * bd;
  const Eigen::Matrix3d eb_dot = eab * ad + rateMapDBetaBeta(t) * bd;

  ZyxAngularMotion m;
  m.rate_map = rateMap(t);
  m.rate_map_derivative = ea * ad + eb * bd;
  m.omega = m.rate_map * abg_rate;
  m.omega_dot = m.rate_map * abg_acceleration + m.rate_map_derivative * abg_rate;
  // N(u) = [∂E/∂α u | ∂E/∂β u | 0]: the change of E u when the angles move.
  m.domega_dangles << ea * abg_rate, eb * abg_rate, Eigen::Vector3d::Zero();
  m.domega_dot_drates = m.rate_map_derivative;
  m.domega_dot_drates.leftCols<2>() += m.domega_dangles.leftCols<2>();
  m.domega_dot_dangles << ea * abg_acceleration + ea_dot * abg_rate,
      eb * abg_acceleration + eb_dot * abg_rate, Eigen::Vector3d::Zero();
  return m;
}

}  // namespace flexplan
