#include "dynamics/h4/h4_accuracy.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

void checkRange(const std::pair<double, double>& r, const char* name) {
  if (!std::isfinite(r.first) || !std::isfinite(r.second) || r.first > r.second) {
    throw std::invalid_argument(std::string("h4 errors: ") + name +
                                " expected [lo, hi] with lo <= hi, got [" +
                                std::to_string(r.first) + ", " + std::to_string(r.second) + "]");
  }
}

double draw(const std::pair<double, double>& r, std::mt19937_64& rng) {
  return std::uniform_real_distribution<double>(r.first, r.second)(rng);
}

}  // namespace

void H4ErrorRanges::validate() const {
  checkRange(arm, "arm");
  checkRange(forearm, "forearm");
  checkRange(radius, "radius");
  checkRange(spacing, "spacing");
}

void H4Encoders::validate() const {
  if (!std::isfinite(counts_per_rev) || counts_per_rev < 0.0) {
    throw std::invalid_argument("h4 encoders: counts_per_rev expected >= 0, got " +
                                std::to_string(counts_per_rev));
  }
  if (!std::isfinite(gear) || gear <= 0.0)
    throw std::invalid_argument("h4 encoders: gear expected > 0, got " + std::to_string(gear));
}

double H4Encoders::jointStep() const {
  return counts_per_rev > 0.0 ? 2.0 * M_PI / counts_per_rev : 0.0;
}
double H4Encoders::thetaStep() const { return jointStep() / gear; }

double quantise(double x, double step) { return step > 0.0 ? step * std::round(x / step) : x; }

H4Params perturbedParams(const H4Params& nominal, const H4GeometricErrors& e) {
  H4Params p = nominal;
  for (std::size_t i = 0; i < 4; ++i) {
    p.arm_length[i] += e.arm[i];
    p.forearm_length[i] += e.forearm[i];
    Eigen::Vector3d radial(p.motor_position[i].x(), p.motor_position[i].y(), 0.0);
    if (radial.norm() > 0.0) p.motor_position[i] += e.radius[i] * radial.normalized();
  }
  p.half_spacing += e.spacing;
  return p;
}

H4GeometricErrors drawErrors(const H4ErrorRanges& ranges, std::mt19937_64& rng) {
  H4GeometricErrors e;
  for (std::size_t i = 0; i < 4; ++i) {
    e.arm[i] = draw(ranges.arm, rng);
    e.forearm[i] = draw(ranges.forearm, rng);
    e.radius[i] = draw(ranges.radius, rng);
  }
  e.spacing = draw(ranges.spacing, rng);
  return e;
}

H4SteadyState steadyState(const H4Model& nominal, const H4Model& real, const H4Vector& X_d,
                          bool redundant, const H4Encoders& encoders) {
  H4SteadyState s;
  H4Vector q_d;
  s.status = nominal.inverseKinematics(X_d, q_d);
  if (s.status != H4Status::Ok) return s;
  H4Data data;
  nominal.jacobians(q_d, X_d, data);
  const Eigen::Matrix<double, 1, 4> j = data.J.row(3);
  s.j_norm2 = j.squaredNorm();
  const double dq_step = encoders.jointStep();
  for (int i = 0; i < 4; ++i) q_d[i] = quantise(q_d[i], dq_step);  // set-points are in counts
  H4Vector q = q_d, X = X_d;
  if (redundant) {
    // Newton on the continuous F(q) = (q_d − q) + jᵀ(θ_d − θ_real(q)),  ∂F/∂q = −I − jᵀ j_real,
    // then one pass of q = q_d + jᵀ(θ_d − θ_read) with the quantised gripper reading.
    for (int it = 0; it < 30; ++it) {
      s.status = real.forwardKinematics(q, X, data);
      if (s.status != H4Status::Ok) return s;
      const H4Vector F = (q_d - q) + j.transpose() * (X_d[3] - X[3]);
      const H4Matrix dF = -H4Matrix::Identity() - j.transpose() * data.J.row(3);
      const H4Vector step = dF.partialPivLu().solve(-F);
      q += step;
      if (step.cwiseAbs().maxCoeff() < 1e-13) break;
    }
    s.status = real.forwardKinematics(q, X, data);
    if (s.status != H4Status::Ok) return s;
    q = q_d + j.transpose() * (X_d[3] - quantise(X[3], encoders.thetaStep()));
    for (int i = 0; i < 4; ++i) q[i] = quantise(q[i], dq_step);
  }
  s.status = real.forwardKinematics(q, X, data);
  s.q = q;
  s.error = X - X_d;
  return s;
}

}  // namespace flexplan
