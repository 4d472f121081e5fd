#pragma once
// Simulated response of a flexible chain (flexible_chain.hpp) to a prescribed joint motion (the
// equations of motion of Yue et al. 2002 split into their elastic and joint rows): the elastic
// state y = (Φ, Φ̇) ∈ R^(2 nf) is integrated by CVODES BDF, the joint torques τ(t) follow
// algebraically at every sample. Also a torque-driven forward simulation (state (z, ż) ∈ R^(2 nz))
// for cross-checks.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "dynamics/flexible_chain/flexible_chain.hpp"
#include "dynamics/flexible_chain/flexible_chain_derivatives.hpp"
#include "integrators/cvodes_integrator.hpp"
#include "planning/trajectory/sampling.hpp"

namespace flexplan {

/// q, q̇, q̈ (n each) at time t. Must be safe to call with any t >= 0.
using JointMotionFn =
    std::function<void(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                       Eigen::Ref<Eigen::VectorXd> qdd)>;
/// τ (n) at time t.
using JointTorqueFn = std::function<void(double t, Eigen::Ref<Eigen::VectorXd> tau)>;

/// Absolute-tolerance factors for y = (Φ, Φ̇) (2 nf): link i's entries (in Φ and in Φ̇) get
///   w_i = min(1, (f_band / f_i)²),   f_band = kResolvedBandHz,
/// f_i = link i's first natural frequency clamped at its joint (its own K and mass blocks at
/// z = 0). A link's quasi-static deflection shrinks like 1/f_i², so atol, chosen for links whose
/// vibration lies in the resolved band, shrinks with it: a near-rigid link is integrated to the
/// same relative accuracy instead of being accepted at any error below atol. Links with f_i at or
/// below the band keep atol (the Yue et al. arm's do).
constexpr double kResolvedBandHz = 100.0;
Eigen::VectorXd elasticToleranceScales(const FlexibleChainModel& model);

/// y = (Φ, Φ̇) ∈ R^(2 nf): ẏ = (Φ̇, Φ̈(t, Φ, Φ̇)) with the joints following the prescribed motion
/// (prescribedMotion() of flexible_chain.hpp). What simulatePrescribedMotion() integrates; public
/// so that other integrators (the RK4 baseline of the benchmarks) can integrate the same system.
/// The model and the motion must outlive it; one instance per thread.
class PrescribedMotionOde final : public OdeSystem {
 public:
  /// `terms` chooses the right-hand side's path (MotionTerms::Full, the full mass matrix, is kept
  /// for comparisons; both give the same ẏ to round-off).
  PrescribedMotionOde(const FlexibleChainModel& model, const JointMotionFn& motion,
                      MotionTerms terms = MotionTerms::LinkMoments);
  int size() const override { return 2 * model_.nf(); }
  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override;
  /// Exact ∂ẏ/∂y = [0 I; ∂Φ̈/∂Φ ∂Φ̈/∂Φ̇] (prescribedMotionStateJacobian()), 2 nf x 2 nf.
  bool hasJacobian() const override { return true; }
  void jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                const Eigen::Ref<const Eigen::VectorXd>& fy,
                Eigen::Ref<Eigen::MatrixXd> J) override;
  /// elasticToleranceScales(model).
  bool hasToleranceScales() const override { return true; }
  void toleranceScales(Eigen::Ref<Eigen::VectorXd> w) const override { w = tolerance_scales_; }

 private:
  const FlexibleChainModel& model_;
  const JointMotionFn& motion_;
  FlexibleChainData data_;
  PrescribedMotionJacobianData jacobian_;
  MotionTerms terms_;
  Eigen::VectorXd tolerance_scales_;
  Eigen::VectorXd q_, qd_, qdd_, no_tau_;
};

/// Time histories at the sample times; K = times.size() columns. On an integration failure
/// they hold the prefix reached (integration.status says why).
struct PlanarFlexibleChainResponse {
  /// Status, SUNDIALS flag, statistics. The functions that return a response clear its raw
  /// states (they are in phi, phid); the overloads that fill a given response keep them (and the
  /// raw sensitivities) as storage for the next simulation into it.
  IntegrationResult integration;
  std::vector<double> times;            ///< K
  Eigen::MatrixXd q, qd, qdd, tau;      ///< n x K
  Eigen::MatrixXd phi, phid;            ///< nf x K
  Eigen::Matrix2Xd tip_deflection;      ///< 2 x K, deformed minus rigid endpoint, m
  Eigen::VectorXd tip_deflection_norm;  ///< K
  bool ok() const { return integration.ok(); }
};

/// What is recorded besides q, q̇, q̈, Φ, Φ̇ and the tip deflection (always at every sample).
struct PlanarFlexibleChainOutputOptions {
  /// The samples (indices into the sample times, ascending) where τ (and, with sensitivities,
  /// ∂τ/∂σ) is computed; empty = every sample. The other columns hold NaN, so a reader of a
  /// sample that was not asked for gets a visible non-finite value, never a silent zero. The
  /// torque costs one right-hand side (with sensitivities: one tangent pass) per sample, as much
  /// as the integration itself on a fine output grid.
  std::vector<Eigen::Index> torque_samples;
  /// With sensitivities: given the simulated response (every value recorded), appends the
  /// samples where ∂q and ∂tip (`tip`) and ∂q and ∂τ (`torque`, torque samples only) are chained
  /// from S; the others hold NaN. Empty function: every sample (∂τ: every torque sample). A
  /// caller whose terms read a few samples' Jacobians (peaks) skips the chaining of the rest, a
  /// tangent pass and two endpoint Jacobians per sample. S itself is kept at every sample in
  /// response.integration.sensitivities by the overloads that fill a given response.
  std::function<void(const PlanarFlexibleChainResponse& response, std::vector<Eigen::Index>& tip,
                     std::vector<Eigen::Index>& torque)>
      chained_samples;
};

/// Integrates Φ from rest (Φ = Φ̇ = 0 at t = sample_times.front() or 0) under the prescribed
/// motion, and records q, q̇, q̈, τ, Φ and the tip deflection at sample_times (non-decreasing,
/// >= 0; t0 = 0).
PlanarFlexibleChainResponse simulatePrescribedMotion(const FlexibleChainModel& model, const JointMotionFn& motion,
                                     const std::vector<double>& sample_times,
                                     const IntegratorOptions& options,
                                     const PlanarFlexibleChainOutputOptions& outputs = {});
/// The same into `out`, whose storage is reused: an optimizer's repeated simulations of one
/// shape allocate nothing for the histories after the first (fresh pages cost more than the
/// right-hand sides on a virtual machine).
void simulatePrescribedMotion(const FlexibleChainModel& model, const JointMotionFn& motion,
                              const std::vector<double>& sample_times,
                              const IntegratorOptions& options, const PlanarFlexibleChainOutputOptions& outputs,
                              PlanarFlexibleChainResponse& out);

/// Forward dynamics from (z0, ż0) (nz each) under τ(t); returns the state (2 nz x K) at the
/// samples, as CVODES gives it.
IntegrationResult simulateForwardDynamics(const FlexibleChainModel& model,
                                          const JointTorqueFn& torque, const Eigen::VectorXd& z0,
                                          const Eigen::VectorXd& zd0,
                                          const std::vector<double>& sample_times,
                                          const IntegratorOptions& options);

/// A prescribed joint motion that depends on Ns sensitivity parameters σ, simulated at σ = 0
/// (e.g. σ = displacement of the decision vector along Ns directions).
struct ParametricJointMotion {
  int parameters = 0;    ///< Ns >= 1
  JointMotionFn values;  ///< q, q̇, q̈ (n) at σ = 0
  /// q, q̇, q̈ (n) at σ = 0 and their derivatives with respect to σ (n x Ns each) at time t.
  std::function<void(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                     Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::MatrixXd> dq,
                     Eigen::Ref<Eigen::MatrixXd> dqd, Eigen::Ref<Eigen::MatrixXd> dqdd)>
      with_derivatives;
  /// q, q̇, q̈ at parameters σ (Ns): needed only for CVODES' difference-quotient sensitivities
  /// (SensitivityRhs::DifferenceQuotient); may be empty otherwise.
  std::function<void(const Eigen::VectorXd& sigma, double t, Eigen::Ref<Eigen::VectorXd> q,
                     Eigen::Ref<Eigen::VectorXd> qd, Eigen::Ref<Eigen::VectorXd> qdd)>
      perturbed;
};

/// Derivatives with respect to σ of the recorded histories, one matrix per sample k; NaN at the
/// samples not chained (PlanarFlexibleChainOutputOptions::chained_samples, torque_samples).
struct PlanarFlexibleChainSensitivities {
  std::vector<Eigen::MatrixXd> dq;     ///< n x Ns: joint angles
  std::vector<Eigen::MatrixXd> dtau;   ///< n x Ns: computed joint torques
  std::vector<Eigen::Matrix2Xd> dtip;  ///< 2 x Ns: tip deflection (deformed − rigid endpoint)
};

/// simulatePrescribedMotion() at σ = 0 plus forward sensitivities S = ∂(Φ, Φ̇)/∂σ (CVODES, from
/// S(0) = 0: the arm starts at rest whatever σ), chained at every sample with the motion's
/// derivatives and the model's exact tangents into ∂τ/∂σ and ∂(tip deflection)/∂σ:
///   ∂τ/∂σ = τ_q ∂q/∂σ + τ_q̇ ∂q̇/∂σ + τ_q̈ ∂q̈/∂σ + τ_Φ S_Φ + τ_Φ̇ S_Φ̇  (link-moment tangent)
///   ∂δ/∂σ = (∂r/∂q − ∂r_rigid/∂q) ∂q/∂σ + ∂r/∂Φ S_Φ                 (endpoint Jacobians)
/// The sensitivity right-hand side is exact (model tangents) unless sensitivity.rhs asks for
/// CVODES' difference quotients (then motion.perturbed is required). On failure the response
/// holds the prefix reached and `sensitivities` as many samples.
PlanarFlexibleChainResponse simulatePrescribedMotionWithSensitivities(const FlexibleChainModel& model,
                                                      const ParametricJointMotion& motion,
                                                      const std::vector<double>& sample_times,
                                                      const IntegratorOptions& options,
                                                      const SensitivityOptions& sensitivity,
                                                      PlanarFlexibleChainSensitivities& sensitivities,
                                                      const PlanarFlexibleChainOutputOptions& outputs = {});
/// The same into `out` and `sensitivities`, whose storage is reused (see above).
void simulatePrescribedMotionWithSensitivities(const FlexibleChainModel& model,
                                               const ParametricJointMotion& motion,
                                               const std::vector<double>& sample_times,
                                               const IntegratorOptions& options,
                                               const SensitivityOptions& sensitivity,
                                               const PlanarFlexibleChainOutputOptions& outputs, PlanarFlexibleChainResponse& out,
                                               PlanarFlexibleChainSensitivities& sensitivities);

}  // namespace flexplan
