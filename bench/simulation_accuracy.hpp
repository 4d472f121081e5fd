#pragma once
// The seed benchmark's accuracy study: the start point's motion simulated by each speed-up lever
// (the lever table (a')), by BDF2 at the seed tolerances and by fixed-step RK4 (part (d)), every
// tip-deflection history measured against one tight BDF2 reference.
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dynamics/flexible_chain/flexible_chain.hpp"
#include "integrators/cvodes_integrator.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_simulation.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_problem.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan::bench {

inline constexpr double kReferenceRtol = 1e-10;  ///< the reference simulation
inline constexpr double kReferenceAtol = 1e-12;

/// The start point's motion on the seed's output grid, with the seed's integrator settings.
struct MotionCase {
  const FlexibleChainModel* model = nullptr;
  std::unique_ptr<QuarticQuinticTrajectory> trajectory;
  JointMotionFn motion;
  std::vector<double> times;
  /// Where the configurations record τ: where the problem's evaluate() does (its torque grid;
  /// every sample when an energy term integrates τ), so that each row does (a)'s work.
  std::vector<char> torque_at;
  IntegratorOptions seed_options;
};

/// The start point of `problem` on its output grid, with its integrator settings.
MotionCase startPointMotion(const PlanarFlexibleChainProblem& problem);

struct TipRun {
  Eigen::Matrix2Xd tip;
  IntegratorStats stats;
  bool ok = false;
};

/// The tip history of simulatePrescribedMotion() with `options`.
TipRun runBdf(const MotionCase& c, const IntegratorOptions& options);
/// The same with fixed-step RK4 of step h (s).
TipRun runRk4(const MotionCase& c, double h);

/// The simulation's configurations, one per speed-up lever, oldest first: the right-hand side
/// through the full nz x nz mass matrix or the elastic rows only; the Newton matrix from CVODES'
/// difference quotients (2 nf extra right-hand sides each) or from the model's exact tangents.
/// modes = 0: the problem's finite-element model; k > 0: robot.model = modal with k modes per link.
struct SimulationConfig {
  const char* name;
  MotionTerms terms;
  bool exact_jacobian;
  int modes = 0;
  int max_order = 2;         ///< order limit of the method
  double rtol_factor = 1.0;  ///< times the seed file's rtol
  double atol_factor = 1.0;  ///< times the seed file's atol
  MultistepMethod method = MultistepMethod::Bdf;
  /// SUNDIALS' dense LU for the Newton systems instead of ours (the configurations before it).
  bool sundials_solver = false;
  /// SUNDIALS' own (unoptimized Debian build of the) vector operations instead of ours.
  bool sundials_vector_ops = false;
  /// Our solver on the full n x n LU, not the half-size Schur complement (the configurations
  /// before it; IntegratorOptions::first_order_elimination).
  bool full_lu = false;
};
inline constexpr SimulationConfig kConfigs[] = {
    {.name = "FE, full M, DQ Jacobian (before)", .terms = MotionTerms::Full,
     .exact_jacobian = false, .sundials_solver = true, .sundials_vector_ops = true},
    {.name = "FE, full M, exact Jacobian", .terms = MotionTerms::Full, .exact_jacobian = true,
     .sundials_solver = true, .sundials_vector_ops = true},
    {.name = "FE, elastic rows, exact Jacobian", .terms = MotionTerms::ElasticRows,
     .exact_jacobian = true, .sundials_solver = true, .sundials_vector_ops = true},
    {.name = "FE, link moments", .terms = MotionTerms::LinkMoments, .exact_jacobian = true,
     .sundials_solver = true, .sundials_vector_ops = true},
    {.name = "FE, link moments, our dense solver", .terms = MotionTerms::LinkMoments,
     .exact_jacobian = true, .sundials_vector_ops = true, .full_lu = true},
    {"modal k = 2, elastic rows, exact J", MotionTerms::ElasticRows, true, 2},
    {"modal k = 1, link moments", MotionTerms::LinkMoments, true, 1},
    {"modal k = 2, link moments", MotionTerms::LinkMoments, true, 2},
    {"modal k = 3, link moments", MotionTerms::LinkMoments, true, 3},
    {"modal k = 2, link moments, atol 4e-8", MotionTerms::LinkMoments, true, 2, 2, 1.0, 0.4},
    {"modal k = 2, link moments, BDF5", MotionTerms::LinkMoments, true, 2, 5},
    {"FE, trapezoid, rtol x10, atol x2", MotionTerms::LinkMoments, true, 0, 2, 10.0, 2.0,
     MultistepMethod::Adams},
    {"modal k = 2, trapezoid", MotionTerms::LinkMoments, true, 2, 2, 1.0, 1.0,
     MultistepMethod::Adams},
    {"modal k = 2, trapezoid, rtol x10, atol x2", MotionTerms::LinkMoments, true, 2, 2, 10.0, 2.0,
     MultistepMethod::Adams},
    {.name = "FE, link moments, our solver + vector ops", .terms = MotionTerms::LinkMoments,
     .exact_jacobian = true, .full_lu = true},
    {.name = "modal fast, SUNDIALS' vector ops", .terms = MotionTerms::LinkMoments,
     .exact_jacobian = true, .modes = 2, .rtol_factor = 10.0, .atol_factor = 2.0,
     .method = MultistepMethod::Adams, .sundials_vector_ops = true},
    {"FE, link moments, + Schur-complement solves", MotionTerms::LinkMoments, true},
    {.name = "modal fast, full-LU Newton solves", .terms = MotionTerms::LinkMoments,
     .exact_jacobian = true, .modes = 2, .rtol_factor = 10.0, .atol_factor = 2.0,
     .method = MultistepMethod::Adams, .full_lu = true},
};
/// The row of the fast configuration (modalOverrides()): its error is (a)'s.
inline constexpr int kModalConfig = 13;
inline constexpr int kConfigCount = int(sizeof(kConfigs) / sizeof(kConfigs[0]));

/// evaluate()'s simulation work (integration, then q and the tip at every sample, τ at
/// MotionCase::torque_at) in one configuration at the seed tolerances.
TipRun runConfig(const MotionCase& c, const SimulationConfig& config);

/// max_k ‖tip(t_k) − reference(t_k)‖ (m); inf for a failed or diverged run.
double maxError(const TipRun& run, const Eigen::Matrix2Xd& reference);

/// What runAccuracyStudy() measured; errors in m, inf for a failed run.
struct AccuracyStudy {
  double reference_peak = 0.0;
  long reference_steps = 0;
  double bdf_error = std::numeric_limits<double>::infinity();  ///< the target
  long bdf_steps = 0;
  double rk4_step = 0.0;  ///< largest step found with error <= bdf_error
  double rk4_error = std::numeric_limits<double>::infinity();
  long rk4_steps = 0;
  double rk4_failing_step = 0.0;  ///< the bracket's other end (error > target)
  double rk4_failing_error = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, double>> trials;  ///< (h, error) in search order
  double config_error[kConfigCount] = {};         ///< per SimulationConfig
  IntegratorStats config_stats[kConfigCount];
  std::string message;  ///< non-empty when the study failed
};

/// The reference, the seed BDF2 run, every configuration and the RK4 step search; a failure
/// leaves AccuracyStudy::message set.
AccuracyStudy runAccuracyStudy(const MotionCase& c);

}  // namespace flexplan::bench
