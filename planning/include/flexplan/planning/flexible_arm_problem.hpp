#pragma once
// Seed 001's planning problem for a planar flexible chain:
//   x = [φ_goal (redundancy, when the goal is Cartesian and free) | elbow (when free)
//        | via_k.q_j, via_k.qd_j (k = 1..m_p, j = 1..n) | T_k (when durations are free)]
//   → quartic/quintic joint trajectory from start (rest) through the via points to the goal (rest)
//   → prescribed-motion response of the FE model (CVODES BDF2)
//   → objective: peak_tip_deflection | residual_vibration | rms_tip_deflection | energy | duration
//   → constraints g(x), each with bounds:
//        q_max_j ≤ q_hi, q_min_j ≥ q_lo (and for q̇, q̈): exact polynomial extrema
//        tau_peak_j = max_k |τ_j(t_k)| ≤ τ_max,j on the constraint grid (computed torque)
//        reach_margin ≥ 0 (Cartesian goal: the wrist inside the sub-arm's annulus)
#include <memory>
#include <vector>

#include "flexplan/dynamics/flexible_chain.hpp"
#include "flexplan/planning/arm_simulation.hpp"
#include "flexplan/planning/planning_problem.hpp"
#include "flexplan/planning/trajectory.hpp"

namespace flexplan {

class FlexibleArmProblem final : public PlanningProblem {
 public:
  /// Throws std::invalid_argument when the spec is not a flexible chain or has no goal.
  explicit FlexibleArmProblem(const ProblemSpec& spec);

  const std::vector<DecisionVariable>& variables() const override { return variables_; }
  int numConstraints() const override { return static_cast<int>(constraint_names_.size()); }
  Eigen::VectorXd constraintLower() const override { return g_lower_; }
  Eigen::VectorXd constraintUpper() const override { return g_upper_; }
  std::vector<std::string> constraintNames() const override { return constraint_names_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;
  RunRecord record(const Eigen::VectorXd& x) const override;

  const FlexibleChainModel& model() const { return model_; }
  /// The joint trajectory that x describes (goal posture from the IK when Cartesian).
  TrajectoryParameters trajectoryParameters(const Eigen::VectorXd& x) const;
  /// Simulates x on the given sample times.
  ArmResponse simulate(const Eigen::VectorXd& x, const std::vector<double>& times) const;
  /// End of the simulated interval: max(motion + settle_time, objective window end).
  double simulatedDuration(const Eigen::VectorXd& x) const;

 private:
  struct GoalPosture {
    Eigen::VectorXd q;
    double margin = 0.0;  ///< reachability margin (m); +inf for joint goals
  };
  GoalPosture goalPosture(const Eigen::VectorXd& x) const;
  void buildVariables();
  void buildConstraints();
  double objectiveValue(const ArmResponse& response, double motion_end) const;

  FlexibleChainModel model_;
  IntegratorOptions integrator_;
  std::vector<DecisionVariable> variables_;
  int redundancy_index_ = -1;  ///< index of φ_goal in x, or −1
  int elbow_index_ = -1;
  int via_index_ = -1;         ///< first via variable
  int duration_index_ = -1;    ///< first free duration, or −1
  std::vector<std::string> constraint_names_;
  Eigen::VectorXd g_lower_, g_upper_;
};

/// Natural frequencies (Hz, ascending) of the problem's flexible chain at q (n).
std::vector<double> flexibleChainModes(const ProblemSpec& spec, const Eigen::VectorXd& q,
                                       JointCondition condition);

}  // namespace flexplan
