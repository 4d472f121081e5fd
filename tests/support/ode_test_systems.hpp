#pragma once
// Small ODE systems and vector builders shared by the integrator tests (with closed-form
// solutions where the tests compare against them).
#include <cmath>
#include <functional>
#include <initializer_list>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "integrators/ode_system.hpp"

namespace flexplan::test {

using Vec = Eigen::VectorXd;
using ConstRef = const Eigen::Ref<const Eigen::VectorXd>&;

/// n equally spaced times from a to b (both included), n >= 2.
inline std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) t[static_cast<std::size_t>(i)] = a + (b - a) * i / (n - 1);
  return t;
}

/// An Eigen vector from a brace list.
inline Vec vec(std::initializer_list<double> v) {
  Vec out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

// An OdeSystem from lambdas, counting its calls; a Jacobian lambda makes hasJacobian() true.
class FunctionSystem : public OdeSystem {
 public:
  using Rhs = std::function<void(double, ConstRef, Eigen::Ref<Vec>)>;
  using Jac = std::function<void(double, ConstRef, Eigen::Ref<Eigen::MatrixXd>)>;
  FunctionSystem(int n, Rhs f, Jac jac = {}) : n_(n), f_(std::move(f)), jac_(std::move(jac)) {}

  int size() const override { return n_; }
  void rhs(double t, ConstRef y, Eigen::Ref<Vec> ydot) override {
    ++rhs_calls;
    f_(t, y, ydot);
  }
  bool hasJacobian() const override { return static_cast<bool>(jac_); }
  void jacobian(double t, ConstRef y, ConstRef /*fy*/, Eigen::Ref<Eigen::MatrixXd> J) override {
    ++jacobian_calls;
    jac_(t, y, J);
  }

  long rhs_calls = 0;
  long jacobian_calls = 0;

 private:
  int n_;
  Rhs f_;
  Jac jac_;
};

// y' = -k y, y(t) = y0 exp(-k t).
inline FunctionSystem decay(double k) {
  return FunctionSystem(1, [k](double, ConstRef y, Eigen::Ref<Vec> yd) { yd = -k * y; });
}

// y' = A y with A = V diag(-1, -1e4) V^-1, V = [1 1; 1 -1]; y0 = (1, 0) gives
// y = ((e1 + e2) / 2, (e1 - e2) / 2) with e1 = exp(-t), e2 = exp(-1e4 t).
inline constexpr double kFast = -1e4;
inline Eigen::Matrix2d stiffMatrix() {
  Eigen::Matrix2d A;
  A << -1.0 + kFast, -1.0 - kFast, -1.0 - kFast, -1.0 + kFast;
  return 0.5 * A;
}
inline FunctionSystem stiffLinear(bool analytic_jacobian) {
  const Eigen::Matrix2d A = stiffMatrix();
  FunctionSystem::Jac jac;
  if (analytic_jacobian) jac = [A](double, ConstRef, Eigen::Ref<Eigen::MatrixXd> J) { J = A; };
  return FunctionSystem(
      2, [A](double, ConstRef y, Eigen::Ref<Vec> yd) { yd = A * y; }, jac);
}
inline Vec stiffExact(double t) {
  const double e1 = std::exp(-t), e2 = std::exp(kFast * t);
  return vec({0.5 * (e1 + e2), 0.5 * (e1 - e2)});
}

}  // namespace flexplan::test
