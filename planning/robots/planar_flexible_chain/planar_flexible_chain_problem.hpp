#pragma once
// The planning problem of Yue et al. 2002 for a planar flexible chain:
//   x = [φ_goal (redundancy, when the goal is Cartesian and free) | elbow (when free)
//        | via_k.q_j, via_k.qd_j (k = 1..m_p, j = 1..n) | T_k (when durations are free)]
//   → quartic/quintic joint trajectory from start (rest) through the via points to the goal (rest)
// or, with trajectory.form: bspline (degree p, N control points per joint),
//   x = [φ_goal | elbow | cp_i.q_j (the interior control points i = 3..N-4) | T1 (when free)]
//   → clamped uniform B-spline, rest to rest built in (planar_flexible_chain_trajectory.hpp);
//     its start point has every control point on the straight joint line, at the rest-to-rest
//     quintic's value at the point's Greville abscissa (a smooth, monotone motion)
//   → prescribed-motion response of the FE model (CVODES BDF2)
//   → objective: peak_tip_deflection | residual_vibration | rms_tip_deflection | energy | duration,
//     or (objective.terms) f = Σ_i w_i f_i of several of them, each on its own window
//     (residual_vibration: [T, T + settle_time] after arrival T; the others: objective.window or
//     the motion), ∇f = Σ_i w_i ∇f_i with each ∇f_i exact as below
//   → constraints g(x), each with bounds:
//        q_max_j ≤ q_hi, q_min_j ≥ q_lo (and for q̇, q̈): exact polynomial extrema
//          (bspline: q_lo ≤ q<j>_hull<i> ≤ q_hi per hull point, sufficient conditions)
//        tau_peak_j = max_k |τ_j(t_k)| ≤ τ_max,j on the constraint grid (computed torque)
//        reach_margin ≥ 0 (Cartesian goal: the wrist inside the sub-arm's annulus)
//        residual_peak = max ||d_k|| on [T, T + settle_time] ≤ limits.residual (when given)
//
// Objective form (objective.form): "direct" poses a peak objective as max_k d_k over the output
// samples (the GA's form). "epigraph" (smooth, for gradient solvers) appends a variable s
// ("peak_bound", m), minimizes s and adds, at every output sample t_k of the window,
//        tip_bound@t_k = (d_k² − s²) / (2 s_0) ≤ 0       (≈ d_k − s in m near the optimum;
//                                                          s_0 = s's start, fixed)
// and poses the torque limits per constraint-grid sample, −τ_max ≤ τ_j(t_k) ≤ τ_max, instead of
// their max. At any x the smallest feasible s is the direct objective, so both forms have the
// same optimum on the same grid. "auto" = epigraph when the Formulation asks for smooth peaks
// (the solver registry: SQP-type NLopt algorithms, not Ipopt, whose barrier over thousands of
// rows stalls), the objective is a peak and the durations are fixed (the sample count must not
// depend on x).
//
// Gradients (simulation.gradient = sensitivity): exact, by CVODES forward sensitivities of
// (Φ, Φ̇) with respect to the decision variables that move the trajectory (all but the elbow
// branch and s), chained with the trajectory's analytic derivatives (∂p/∂x: identity on via
// values, control points and durations, the IK's ∂q_goal/∂φ), the torque equation's tangents and the endpoint
// Jacobians. Polynomial extrema use the envelope theorem; a max over samples (direct form) takes
// the gradient at its argmax (exact where the max is unique). finite_difference: no gradients
// here; the solvers wrap the problem in finite differences.
#include <memory>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include "dynamics/flexible_chain/flexible_chain.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_sections.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_simulation.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_trajectory.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/terms/duration.hpp"
#include "planning/terms/energy.hpp"
#include "planning/terms/joint_limits.hpp"
#include "planning/terms/peak.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan {

class PlanarFlexibleChainProblem final : public PlanningProblem {
 public:
  /// Throws std::invalid_argument when the spec is not a flexible chain or has no goal.
  explicit PlanarFlexibleChainProblem(const ProblemSpec& spec, const Formulation& formulation = {});

  const std::vector<DecisionVariable>& variables() const override { return variables_; }
  int numConstraints() const override { return static_cast<int>(constraint_names_.size()); }
  Eigen::VectorXd constraintLower() const override { return g_lower_; }
  Eigen::VectorXd constraintUpper() const override { return g_upper_; }
  std::vector<std::string> constraintNames() const override { return constraint_names_; }
  /// True with simulation.gradient = sensitivity.
  bool providesGradients() const override { return exact_gradients_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;
  RunRecord record(const Eigen::VectorXd& x) const override;

  enum class ObjectiveForm { Direct, Epigraph };
  ObjectiveForm objectiveForm() const { return form_; }

  const FlexibleChainModel& model() const { return model_; }
  /// CVODES settings from simulation.* (what every simulation of this problem uses).
  const IntegratorOptions& integratorOptions() const { return integrator_; }
  /// The joint trajectory that x describes, of the file's form (goal posture from the IK when
  /// Cartesian).
  PlanarFlexibleChainTrajectory trajectory(const Eigen::VectorXd& x) const;
  /// Its parameters, form quartic_quintic only (throws std::logic_error for bspline).
  TrajectoryParameters trajectoryParameters(const Eigen::VectorXd& x) const;
  /// Simulates x on the given sample times (τ at every sample unless outputs says otherwise).
  PlanarFlexibleChainResponse simulate(const Eigen::VectorXd& x, const std::vector<double>& times,
                       const PlanarFlexibleChainOutputOptions& outputs = {}) const;
  /// End of the simulated interval: max(motion + settle_time, objective window end).
  double simulatedDuration(const Eigen::VectorXd& x) const;
  /// What evaluate() reads of τ on `samples` output samples: the constraint grid, unless an
  /// energy term integrates τ over every sample.
  PlanarFlexibleChainOutputOptions evaluationOutputs(std::size_t samples) const;

 private:
  struct GoalPosture {
    Eigen::VectorXd q;
    double margin = 0.0;  ///< reachability margin (m); +inf for joint goals
    Eigen::VectorXd dq_dphi;   ///< n, ∂q_goal/∂φ (zero for joint goals)
    double dmargin_dphi = 0.0;
  };
  struct Evaluation;  // one evaluate() call's working state
  GoalPosture goalPosture(const Eigen::VectorXd& x) const;
  void buildVariables();
  void addGoalVariables();
  void addViaVariables(const Eigen::VectorXd& q_goal);
  void addControlPointVariables(const Eigen::VectorXd& q_goal);
  void addDurationVariables();
  /// The spline's shape with form bspline, else nullopt.
  std::optional<BSplineTrajectoryOptions> bsplineOptions() const;
  void chooseObjectiveForm(const Formulation& formulation);
  void buildObjective();
  void buildEpigraph();
  /// Appends s and returns the epigraph rows' scale 1 / (2 s_0).
  double addPeakBoundVariable();
  void buildConstraints();
  /// The direct objective's value at x, whose response is `response`.
  double objectiveValue(const Eigen::VectorXd& x, const PlanarFlexibleChainResponse& response,
                        double motion_end) const;
  using ObjectiveTerm = std::variant<EnergyTerm, NormPeakTerm, NormRmsTerm, DurationTerm>;
  /// One summand of the objective: weight × term (type = its objective type).
  struct WeightedObjective {
    std::string type;
    double weight = 1.0;
    ObjectiveTerm term;
  };
  ObjectiveTerm makeObjectiveTerm(const std::string& type) const;
  /// A response objective (energy, the tip deflection's peak or RMS) into out; its Jacobian is
  /// over the sensitivity columns (from `sensitivities`, read only with out.withJacobian()).
  void responseObjective(const WeightedObjective& objective, const PlanarFlexibleChainResponse& response,
                         const PlanarFlexibleChainSensitivities& sensitivities, double motion_end,
                         TermOutput out) const;
  /// ∂p/∂x for the sensitivity columns: parameterCount() x sensitivity_variables_.size(), p in
  /// the layout of the file's form.
  Eigen::MatrixXd trajectoryJacobian(const GoalPosture& goal) const;
  /// The form's parameter index that variable i (a via / control-point value or a duration) sets.
  int trajectoryParameterOf(int i) const;
  /// Throws std::invalid_argument unless x has numVariables() entries.
  void checkSize(const Eigen::VectorXd& x) const;
  /// trajectoryParameters(x) with the goal posture already solved for x.
  TrajectoryParameters trajectoryParameters(const Eigen::VectorXd& x, const GoalPosture& goal) const;
  /// trajectory(x) with the goal posture already solved for x.
  PlanarFlexibleChainTrajectory trajectory(const Eigen::VectorXd& x, const GoalPosture& goal) const;
  /// The simulation of `trajectory` into `out` (its storage reused), without / with sensitivities.
  void simulateInto(const PlanarFlexibleChainTrajectory& trajectory, const std::vector<double>& times,
                    const PlanarFlexibleChainOutputOptions& outputs, PlanarFlexibleChainResponse& out) const;
  void simulateWithSensitivities(const PlanarFlexibleChainTrajectory& trajectory, const Eigen::MatrixXd& P,
                                 const std::vector<double>& times, const PlanarFlexibleChainOutputOptions& outputs,
                                 PlanarFlexibleChainResponse& out, PlanarFlexibleChainSensitivities& sensitivities) const;
  /// The torque constraints' samples among `samples` output samples (constraintGrid() on the
  /// file's constraint_dt and output_dt).
  std::vector<Eigen::Index> torqueGrid(Eigen::Index samples) const;
  /// The samples whose tip and torque sensitivities the constraints and the objective read at
  /// response r (PlanarFlexibleChainOutputOptions::chained_samples): the epigraph's rows, the peaks' argmax
  /// samples, every sample of an RMS window or of an energy integral.
  void chainedSamples(const PlanarFlexibleChainResponse& r, double motion_end, std::vector<Eigen::Index>& tip,
                      std::vector<Eigen::Index>& torque) const;
  double simulatedEnd(double motion_end) const;
  /// The arm's own objective and simulation keys of the spec.
  const PlanarFlexibleChainSections& sections() const;
  /// [t0, t1] an objective of `type` looks at, for a motion ending at motion_end.
  std::pair<double, double> objectiveWindow(const std::string& type, double motion_end) const;
  void evaluateConstraints(Evaluation& e, NlpEvaluation& out) const;
  void evaluateObjective(Evaluation& e, NlpEvaluation& out) const;

  FlexibleChainModel model_;
  IntegratorOptions integrator_;
  std::vector<DecisionVariable> variables_;
  int redundancy_index_ = -1;  ///< index of φ_goal in x, or −1
  int elbow_index_ = -1;
  int via_index_ = -1;         ///< first via variable (bspline: first control-point variable)
  int duration_index_ = -1;    ///< first free duration, or −1
  int bound_index_ = -1;       ///< s of the epigraph form, or −1
  bool exact_gradients_ = false;
  ObjectiveForm form_ = ObjectiveForm::Direct;
  SensitivityOptions sensitivity_;
  std::vector<int> sensitivity_variables_;  ///< x indices that move the trajectory (columns of S)
  std::vector<int> epigraph_columns_;       ///< sensitivity_variables_ and s (tip-bound rows)
  std::vector<double> epigraph_times_;      ///< the fixed output grid (epigraph form)
  PlanarFlexibleChainJointLimits joint_limits_;  ///< extrema (quartic_quintic) or hull rows
  PeakAbsTerm torque_peaks_;                        ///< direct form
  std::optional<SampleBoundsTerm> torque_samples_;  ///< epigraph form
  std::optional<NormEpigraphTerm> tip_bound_;       ///< epigraph form
  /// limits.residual: the peak tip deflection on the settling window, one row.
  std::optional<NormPeakTerm> residual_limit_;
  /// The direct objective's summands (objective.type alone with weight 1, or objective.terms);
  /// residual_vibration is a peak on its window.
  std::vector<WeightedObjective> objectives_;
  int scratch_rows_ = 1;  ///< rows of the widest term with a Jacobian over the sensitivity columns
  std::vector<std::string> constraint_names_;
  Eigen::VectorXd g_lower_, g_upper_;
};


}  // namespace flexplan
