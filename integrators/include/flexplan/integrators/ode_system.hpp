#pragma once
// The ODE contract every integrator back-end accepts:  ẏ = f(t, y),  y ∈ R^size().
// Optional abilities (an analytic Jacobian, later forward-sensitivity right-hand sides) are
// advertised by the has*() queries and detected by the integrator, never forced.
#include <Eigen/Core>

namespace flexplan {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;

  /// Dimension of the state y.
  virtual int size() const = 0;

  /// ydot = f(t, y). y and ydot have size() entries. May throw; the integrator catches it,
  /// stops, and reports it as a status (it never crosses the SUNDIALS C callback).
  virtual void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                   Eigen::Ref<Eigen::VectorXd> ydot) = 0;

  /// True when jacobian() is implemented; otherwise the integrator uses difference quotients.
  virtual bool hasJacobian() const { return false; }

  /// J = ∂f/∂y at (t, y), size() x size(). fy = f(t, y) is given for reuse.
  virtual void jacobian(double /*t*/, const Eigen::Ref<const Eigen::VectorXd>& /*y*/,
                        const Eigen::Ref<const Eigen::VectorXd>& /*fy*/,
                        Eigen::Ref<Eigen::MatrixXd> /*J*/) {}
};

}  // namespace flexplan
