#pragma once
// SUNDIALS CVODES (variable-order BDF or Adams, Newton with a dense direct linear solver) behind
// the OdeSystem contract. Returns the state at the requested sample times and a status that
// carries SUNDIALS' own flag name and message on failure. Never aborts, never lets an exception
// through: a failed integration is a reported status, never a crash or a throw.
//
// Dimensions: n = system.size() >= 1; y0 ∈ R^n; result.states is n x result.times.size().
// With forward sensitivities (integrateWithSensitivities): Ns = system.numSensitivityParameters()
// >= 1; S0 is n x Ns; result.sensitivities holds result.times.size() matrices of n x Ns.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "integrators/integrator_stats.hpp"
#include "integrators/ode_system.hpp"

namespace flexplan {

/// CVODES' linear multistep family. Bdf: backward differentiation, orders 1..5; Adams:
/// Adams-Moulton, orders 1..12 (order 2 is the trapezoidal rule: A-stable and, unlike BDF2,
/// without numerical damping of undamped oscillations). Both use the Newton iteration below.
enum class MultistepMethod { Bdf, Adams };
/// The Newton systems' solver (IntegratorOptions::linear_solver).
enum class DenseLinearSolver { EigenLu, SundialsDense };
/// CVODES' vector arithmetic (IntegratorOptions::vector_operations).
enum class VectorOperations { Project, Sundials };

struct IntegratorOptions {
  double rtol = 1e-6;          ///< relative tolerance (finite, > 0)
  /// Absolute tolerance (finite, > 0): the same for every component, or times the system's
  /// per-component factors when it has them (OdeSystem::toleranceScales()).
  double atol = 1e-9;
  long max_steps = 200000;     ///< max internal steps between two sample times (> 0)
  double max_step = 0.0;       ///< max internal step size, 0 = unlimited (finite, >= 0)
  /// Highest order of the method (BDF 1..5, Adams 1..12). Undamped structural models have
  /// eigenvalues on the imaginary axis far beyond the resolved band; BDF orders 3–5 and Adams
  /// orders 3 and up are not A-stable there and CVODES then crawls at the stability limit (the
  /// flagship arm's step counts at orders 5 and 2 are in docs/performance.md, "Integrator
  /// choices"). Choose 2 (A-stable) for such models: BDF2 damps the resolved vibration
  /// slightly, Adams 2 (the trapezoidal rule) not.
  int max_order = 5;
  /// CVODES' BDF stability-limit detection (useful when max_order > 2 with oscillatory modes).
  bool stability_limit_detection = false;
  double initial_step = 0.0;   ///< first step size, 0 = CVODES' estimate (finite, >= 0)
  /// Newton matrix from system.jacobian() when the system has one (true), or always from CVODES'
  /// difference quotients, size() extra rhs calls per Jacobian (false: for comparisons).
  bool use_system_jacobian = true;
  MultistepMethod method = MultistepMethod::Bdf;
  /// The Newton systems' solver: ours (dense_lu_solver.hpp, Eigen's LU) or SUNDIALS' dense LU
  /// (SUNLinSol_Dense; for comparisons).
  DenseLinearSolver linear_solver = DenseLinearSolver::EigenLu;
  /// Ours only: solve the Newton systems of a second-order system in first-order form through
  /// the half-size Schur complement when M has that block form (dense_lu_solver.hpp; detected
  /// at every setup, so any other system is unaffected). false: always the full LU.
  bool first_order_elimination = true;
  /// The serial vector operations CVODES runs on: this project's build of them
  /// (serial_vector_ops.hpp) or the SUNDIALS library's own (for comparisons).
  VectorOperations vector_operations = VectorOperations::Project;
  /// Throws std::invalid_argument naming the field, expected and actual value.
  void validate() const;
};

enum class SensitivityMethod { Simultaneous, Staggered };  // CV_SIMULTANEOUS / CV_STAGGERED
enum class SensitivityRhs { Exact, DifferenceQuotient };   // system.sensitivityRhs() or CVODES' DQ

/// How CVODES computes S = ∂y/∂p. Simultaneous: one Newton iteration on (y, S) together;
/// Staggered: S is corrected after y has converged (usually cheaper; the default).
/// DifferenceQuotient: CVODES' centred quotient of f along (S_i, e_i) in (y, p), 2 rhs calls per
/// parameter per sensitivity rhs, with a p_i step of sqrt(state rtol) * pbar_i (smaller when S_i
/// is large); it loses accuracy at very tight tolerances, where Exact does not.
struct SensitivityOptions {
  SensitivityMethod method = SensitivityMethod::Staggered;
  SensitivityRhs rhs = SensitivityRhs::Exact;
  bool error_control = true;  ///< include S in the local error test (CVodeSetSensErrCon)
  double rtol = 0.0;          ///< 0: the state rtol (finite, >= 0)
  double atol = 0.0;          ///< 0: the state atol; same for every component of every S_i
  /// pbar (Ns entries, finite, non-zero), the typical magnitudes of p for the DQ steps; ignored by
  /// Exact. Empty: pbar_i = max(|p_i|, 1), p from system.sensitivityParameters().
  std::vector<double> parameter_scales;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

enum class IntegratorStatus { Success, TooMuchWork, ToleranceTooSmall, ErrorTestFailure,
                              ConvergenceFailure, RhsFailure, SetupFailure, InvalidInput };

/// The enumerator's name, e.g. "TooMuchWork". Never null.
const char* toString(IntegratorStatus status);

struct IntegrationResult {
  IntegratorStatus status = IntegratorStatus::Success;
  int flag = 0;              ///< the SUNDIALS return flag (0 on success; 0 for InvalidInput,
                             ///< which is detected before SUNDIALS runs)
  std::string flag_name;     ///< e.g. "CV_TOO_MUCH_WORK" (CVodeGetReturnFlagName); "CV_SUCCESS"
                             ///< on success; empty when SUNDIALS never ran (InvalidInput, RK4)
  std::string message;       ///< human-readable: what failed, at which t, and why (empty on success)
  std::vector<double> times; ///< sample times reached (a prefix of the requested ones on failure)
  Eigen::MatrixXd states;    ///< size() x times.size(): column k is y(times[k])
  /// Per sample k: S(times[k]), size() x Ns (empty without sensitivities).
  std::vector<Eigen::MatrixXd> sensitivities;
  double t_reached = 0.0;    ///< furthest time the integrator got to (last sample on success,
                             ///< the time of failure otherwise)
  std::vector<std::string> warnings;  ///< SUNDIALS warnings (silenced on stderr, kept here; capped)
  IntegratorStats stats;
  bool ok() const { return status == IntegratorStatus::Success; }
};

/// Checks what every integrator back-end requires of its input: system.size() >= 1,
/// y0.size() == system.size(), t0 and y0 finite, sample_times finite, >= t0 and non-decreasing.
/// Returns an empty string when valid, else a message saying which value broke which rule.
std::string validateIntegrationInput(const OdeSystem& system, double t0, const Eigen::VectorXd& y0,
                                     const std::vector<double>& sample_times);

namespace detail {
/// Empty when every entry of v is finite; otherwise names the first bad entry, e.g.
/// "rhs returned a non-finite value: ydot[1] = nan at t = 1.25". Shared by the back-ends so
/// they report the same text.
std::string nonFiniteMessage(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what,
                             const char* name, double t);
}  // namespace detail

/// Thread safety: integrate() and integrateWithSensitivities() are const and each call creates its
/// own SUNDIALS context, so concurrent calls are safe as long as each uses its own OdeSystem.
class CvodesIntegrator {
 public:
  /// Throws std::invalid_argument if options.validate() does.
  explicit CvodesIntegrator(IntegratorOptions options = {});
  const IntegratorOptions& options() const { return options_; }

  /// Integrates from (t0, y0) and records y at each of sample_times (non-decreasing, >= t0;
  /// a sample equal to t0 records y0). y0 has system.size() entries.
  /// Uses system.jacobian() when system.hasJacobian() and options.use_system_jacobian, else
  /// CVODES' difference quotients.
  /// Bad input -> status InvalidInput. A throwing or non-finite rhs/jacobian -> RhsFailure with
  /// the exception text (or the bad component) in message. Never throws.
  IntegrationResult integrate(OdeSystem& system, double t0, const Eigen::VectorXd& y0,
                              const std::vector<double>& sample_times) const;

  /// As integrate(), plus S(t_k) = ∂y(t_k)/∂p at every sample, from S(t0) = S0 (size() x Ns,
  /// Ns = system.numSensitivityParameters() >= 1). Exact: system.hasSensitivityRhs() required
  /// (else InvalidInput with a message); DifferenceQuotient: system.sensitivityParameters() !=
  /// nullptr required. Also InvalidInput: S0 of the wrong shape or not finite,
  /// sensitivity.validate() failing, parameter_scales of the wrong length, non-finite parameter
  /// values (DQ). A throwing or non-finite sensitivityRhs -> RhsFailure like the rhs. Never
  /// throws. On failure result.sensitivities keeps the prefix matching result.times.
  IntegrationResult integrateWithSensitivities(OdeSystem& system, double t0,
                                               const Eigen::VectorXd& y0, const Eigen::MatrixXd& S0,
                                               const std::vector<double>& sample_times,
                                               const SensitivityOptions& sensitivity) const;

  /// The same two into an existing result, which is reset first: its states and sensitivity
  /// matrices keep their storage, so repeated runs of one shape (an optimizer's evaluations) do
  /// not allocate them again.
  void integrate(OdeSystem& system, double t0, const Eigen::VectorXd& y0,
                 const std::vector<double>& sample_times, IntegrationResult& result) const;
  void integrateWithSensitivities(OdeSystem& system, double t0, const Eigen::VectorXd& y0,
                                  const Eigen::MatrixXd& S0, const std::vector<double>& sample_times,
                                  const SensitivityOptions& sensitivity,
                                  IntegrationResult& result) const;

 private:
  IntegratorOptions options_;
};

}  // namespace flexplan
