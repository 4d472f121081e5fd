#pragma once
// Fixed-step classic Runge–Kutta 4 over the OdeSystem contract, with the same IntegrationResult
// as CvodesIntegrator: the baseline that benchmarks compare BDF against. No error control.
//
// Stepping: from each sample time (t0 first) steps of h are taken towards the next sample; the
// last step of each interval is shortened to land exactly on the sample (or stretched by at most
// 1e-9 h, so round-off never leaves a sliver step). Samples equal to the current time record the
// current state. ydot = f(t, y) is evaluated 4 times per step, never at the Jacobian.
//
// Dimensions: n = system.size() >= 1; y0 ∈ R^n; result.states is n x result.times.size().
#include <vector>

#include <Eigen/Core>

#include "integrators/cvodes_integrator.hpp"  // IntegrationResult, IntegratorStatus
#include "integrators/ode_system.hpp"

namespace flexplan {

struct Rk4Options {
  double step = 1e-3;              ///< step size h (finite, > 0)
  long max_steps = 100'000'000;    ///< max steps between two sample times (> 0): guards a tiny h
  /// Throws std::invalid_argument naming the field, expected and actual value.
  void validate() const;
};

/// Thread safety: integrate() is const and keeps its workspace local; concurrent calls are safe
/// as long as each uses its own OdeSystem instance.
class Rk4Integrator {
 public:
  /// Throws std::invalid_argument if options.validate() does.
  explicit Rk4Integrator(Rk4Options options = {});
  const Rk4Options& options() const { return options_; }

  /// Same contract as CvodesIntegrator::integrate: bad input -> InvalidInput; a throwing or
  /// non-finite rhs -> RhsFailure (prefix of samples kept); more than max_steps steps needed for
  /// one interval -> TooMuchWork (checked before stepping). flag is 0, flag_name empty. Never throws.
  IntegrationResult integrate(OdeSystem& system, double t0, const Eigen::VectorXd& y0,
                              const std::vector<double>& sample_times) const;

 private:
  Rk4Options options_;
};

}  // namespace flexplan
