#pragma once
// Test inputs for the term contract (tests/planning/terms/terms_test.cpp): smooth nonlinear
// functions of x with exact Jacobians — sampled signals, a moving 3-D pose and a quartic/quintic
// trajectory whose parameters move with x.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "planning/terms/goal_pose.hpp"
#include "planning/terms/term.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan::term_inputs {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;


// c channels at K increasing, uneven times: v_kc(x) = offset_kc + amplitude sin(a_kcᵀ x_u + b_kc),
// x_u = the first `uses` entries of x. The Jacobians have `columns` >= uses columns (the extra
// ones zero).
class SineSignal {
 public:
  SineSignal(int channels, int samples, int uses, int columns, unsigned seed,
             double amplitude = 1.0)
      : c_(channels), K_(samples), columns_(columns), amplitude_(amplitude) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0), step(0.05, 0.15);
    double t = 0.0;
    for (int k = 0; k < K_; ++k, t += step(rng)) times_.push_back(t);
    A_ = MatrixXd::Zero(K_ * c_, columns_);
    for (int r = 0; r < K_ * c_; ++r) {
      for (int i = 0; i < uses; ++i) A_(r, i) = u(rng);
    }
    b_ = VectorXd::NullaryExpr(K_ * c_, [&] { return 3.0 * u(rng); });
    offsets_ = MatrixXd::Zero(c_, K_);
  }
  void setOffsets(const MatrixXd& offsets) { offsets_ = offsets; }
  const std::vector<double>& times() const { return times_; }
  int channels() const { return c_; }

  void evaluate(const VectorXd& x, MatrixXd& values, std::vector<MatrixXd>& jacobians) const {
    values.resize(c_, K_);
    jacobians.assign(static_cast<std::size_t>(K_), MatrixXd(c_, columns_));
    for (int k = 0; k < K_; ++k) {
      for (int ch = 0; ch < c_; ++ch) {
        const int r = k * c_ + ch;
        const double phase = A_.row(r).dot(x.head(columns_)) + b_[r];
        values(ch, k) = offsets_(ch, k) + amplitude_ * std::sin(phase);
        jacobians[static_cast<std::size_t>(k)].row(ch) = amplitude_ * std::cos(phase) * A_.row(r);
      }
    }
  }

 private:
  int c_, K_, columns_;
  double amplitude_;
  std::vector<double> times_;
  MatrixXd A_;
  VectorXd b_;
  MatrixXd offsets_;
};

// A signal's storage at one x, and its view: per-sample Jacobians, or (stacked) one (K c) x n
// matrix.
struct SignalValues {
  MatrixXd values;
  std::vector<MatrixXd> jacobians;
  bool stacked = false;
  MatrixXd stacked_jacobians;
};

inline SampledSignal view(const SineSignal& s, const SignalValues& v) {
  if (v.stacked)
    return SampledSignal(s.times(), viewOf(v.values),
                         SampleJacobians(viewOf(v.stacked_jacobians), s.channels()));
  return SampledSignal(s.times(), viewOf(v.values), v.jacobians);
}

inline void stack(SignalValues& v) {
  if (!v.stacked || v.jacobians.empty()) return;
  const Eigen::Index c = v.jacobians.front().rows();
  v.stacked_jacobians.resize(c * static_cast<Eigen::Index>(v.jacobians.size()),
                             v.jacobians.front().cols());
  for (std::size_t k = 0; k < v.jacobians.size(); ++k) {
    v.stacked_jacobians.middleRows(c * static_cast<Eigen::Index>(k), c) = v.jacobians[k];
  }
}

inline Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }
inline Matrix3d rotY(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
inline Matrix3d rotX(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }

// A pose moving smoothly with x: p = p0 + 0.5 sin(A x + b), R = Rz(α) Ry(β) Rx(γ) with
// (α, β, γ) = e0 + spread sin(C x + d); ω (δR = [ω]x R) from the Euler rates, not from the log map.
class MovingPose {
 public:
  MovingPose(int n, unsigned seed, double spread) : spread_(spread) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    A_ = MatrixXd::NullaryExpr(3, n, [&] { return u(rng); });
    C_ = MatrixXd::NullaryExpr(3, n, [&] { return u(rng); });
    b_ = Vector3d::NullaryExpr([&] { return u(rng); });
    d_ = Vector3d::NullaryExpr([&] { return u(rng); });
    p0_ = Vector3d::NullaryExpr([&] { return u(rng); });
    e0_ = Vector3d::NullaryExpr([&] { return u(rng); });
  }
  void evaluate(const VectorXd& x, Pose3& pose, MatrixXd& jacobian) const {
    const Vector3d phase = A_ * x + b_, angle_phase = C_ * x + d_;
    pose.position = p0_ + 0.5 * phase.array().sin().matrix();
    const Vector3d e = e0_ + spread_ * angle_phase.array().sin().matrix();
    pose.rotation = rotZ(e[0]) * rotY(e[1]) * rotX(e[2]);
    jacobian.resize(6, A_.cols());
    jacobian.topRows(3) = 0.5 * phase.array().cos().matrix().asDiagonal() * A_;
    const MatrixXd de =
        spread_ * angle_phase.array().cos().matrix().asDiagonal() * C_;  // ∂(α, β, γ)/∂x
    const Vector3d axis_a = Vector3d::UnitZ(), axis_b = rotZ(e[0]) * Vector3d::UnitY(),
                   axis_c = rotZ(e[0]) * rotY(e[1]) * Vector3d::UnitX();
    jacobian.bottomRows(3) = axis_a * de.row(0) + axis_b * de.row(1) + axis_c * de.row(2);
  }

 private:
  double spread_;
  MatrixXd A_, C_;
  Vector3d b_, d_, p0_, e0_;
};

// A random quartic/quintic trajectory whose parameters move with x: p = p0 + B x.
struct MovingTrajectory {
  TrajectoryParameterLayout layout;
  Eigen::VectorXd q0, p0;
  MatrixXd B;  // P x n

  MovingTrajectory(int joints, int vias, int n, unsigned seed) : layout{joints, vias} {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0), dur(0.8, 1.6);
    q0 = VectorXd::NullaryExpr(joints, [&] { return 1.5 * u(rng); });
    p0.resize(layout.size());
    for (int i = 0; i < layout.size(); ++i) p0[i] = 1.5 * u(rng);
    for (int k = 0; k <= vias; ++k) p0[layout.duration(k)] = dur(rng);
    B = MatrixXd::NullaryExpr(layout.size(), n, [&] { return 0.2 * u(rng); });
    for (int k = 0; k <= vias; ++k) B.row(layout.duration(k)) *= 0.25;  // durations stay > 0
  }
  TrajectoryParameters at(const VectorXd& x) const { return layout.unpack(p0 + B * x, q0); }
};

}  // namespace flexplan::term_inputs
