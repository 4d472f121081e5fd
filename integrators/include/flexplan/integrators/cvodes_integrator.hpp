#pragma once
// SUNDIALS CVODES (variable-order BDF, Newton with dense direct linear solver) behind the
// OdeSystem contract. Returns the state at the requested sample times and a status that carries
// SUNDIALS' own flag name and message on failure. Never aborts, never lets an exception through.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flexplan/integrators/ode_system.hpp"

namespace flexplan {

struct IntegratorOptions {
  double rtol = 1e-6;          ///< relative tolerance (> 0)
  double atol = 1e-9;          ///< absolute tolerance (> 0), same for every component
  long max_steps = 200000;     ///< max internal steps between two sample times (> 0)
  double max_step = 0.0;       ///< max internal step size, 0 = unlimited (>= 0)
  double initial_step = 0.0;   ///< first step size, 0 = CVODES' estimate (>= 0)
  /// Throws std::invalid_argument naming the field, expected and actual value.
  void validate() const;
};

enum class IntegratorStatus { Success, TooMuchWork, ToleranceTooSmall, ErrorTestFailure,
                              ConvergenceFailure, RhsFailure, SetupFailure, InvalidInput };

const char* toString(IntegratorStatus status);

struct IntegratorStats {
  long steps = 0;             ///< internal steps taken
  long rhs_evaluations = 0;   ///< calls of f (including difference-quotient Jacobian calls)
  long jacobian_evaluations = 0;
  long linear_setups = 0;
  long error_test_failures = 0;
  long nonlinear_iterations = 0;
  long nonlinear_failures = 0;
  double wall_time_s = 0.0;
};

struct IntegrationResult {
  IntegratorStatus status = IntegratorStatus::Success;
  int flag = 0;              ///< the SUNDIALS return flag (0 on success)
  std::string flag_name;     ///< e.g. "CV_TOO_MUCH_WORK" (CVodeGetReturnFlagName)
  std::string message;       ///< human-readable: what failed, at which t, and why
  std::vector<double> times; ///< sample times reached (a prefix of the requested ones on failure)
  Eigen::MatrixXd states;    ///< size() x times.size(): column k is y(times[k])
  IntegratorStats stats;
  bool ok() const { return status == IntegratorStatus::Success; }
};

class CvodesIntegrator {
 public:
  explicit CvodesIntegrator(IntegratorOptions options = {});
  const IntegratorOptions& options() const { return options_; }

  /// Integrates from (t0, y0) and records y at each of sample_times (non-decreasing, >= t0;
  /// a sample equal to t0 records y0). y0 has system.size() entries.
  IntegrationResult integrate(OdeSystem& system, double t0, const Eigen::VectorXd& y0,
                              const std::vector<double>& sample_times) const;

 private:
  IntegratorOptions options_;
};

}  // namespace flexplan
