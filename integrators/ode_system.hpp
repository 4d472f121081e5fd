#pragma once
// The ODE contract every integrator back-end accepts:  ẏ = f(t, y),  y ∈ R^size().
// Optional abilities (an analytic Jacobian, forward-sensitivity right-hand sides, exposed
// parameters) are advertised by the has*() queries and detected by the integrator, never forced.
//
// Forward sensitivities w.r.t. Ns parameters p: S = ∂y/∂p (size() x Ns) obeys
//   Ṡ = ∂f/∂y(t, y) · S + ∂f/∂p(t, y),   S(t0) = ∂y0/∂p
// (a "parameter" may also be an initial condition only: its column of ∂f/∂p is then zero and
// its column of S(t0) is non-zero).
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

  /// True when toleranceScales() is implemented; otherwise every component has the options' atol.
  virtual bool hasToleranceScales() const { return false; }

  /// w (size() entries, finite, > 0): component i is held to rtol |y_i| + w_i atol, and every
  /// sensitivity column to the same factors. For states whose natural sizes differ by orders of
  /// magnitude from what atol was chosen for (e.g. the elastic coordinates of near-rigid links).
  virtual void toleranceScales(Eigen::Ref<Eigen::VectorXd> /*w*/) const {}

  /// Ns, the number of parameters p the forward sensitivities S = ∂y/∂p are taken with respect to.
  virtual int numSensitivityParameters() const { return 0; }

  /// True when sensitivityRhs() is implemented (exact directional derivatives).
  virtual bool hasSensitivityRhs() const { return false; }

  /// Sdot = ∂f/∂y(t,y) · S + ∂f/∂p(t,y) for all Ns columns at once. y, ydot = f(t,y): size();
  /// S, Sdot: size() x Ns (Sdot is zero on entry, so only non-zero entries need writing).
  /// May throw (reported as RhsFailure, never crosses the C callback).
  virtual void sensitivityRhs(double /*t*/, const Eigen::Ref<const Eigen::VectorXd>& /*y*/,
                              const Eigen::Ref<const Eigen::VectorXd>& /*ydot*/,
                              const Eigen::Ref<const Eigen::MatrixXd>& /*S*/,
                              Eigen::Ref<Eigen::MatrixXd> /*Sdot*/) {}

  /// For CVODES' difference-quotient sensitivity rhs: the Ns parameter values rhs() reads, which
  /// CVODES perturbs in place; nullptr when the system cannot expose them (then DQ is unavailable).
  /// The integrator restores the values it found on entry before it returns, also on failure.
  virtual double* sensitivityParameters() { return nullptr; }
};

}  // namespace flexplan
