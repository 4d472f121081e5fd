#pragma once
// Pick-and-place planning for the H4 (robot.type h4), in task space:
//   x = [via_k.{x, y, z, theta}, via_k.{xd, yd, zd, thetad} (k = 1..m_p) | T_k (free durations)]
//   → the quartic/quintic timing on the pose coordinates X = (x, y, z, θ) (4) from start.pose
//     (rest) through the via poses to goal.pose (rest)
//   → joints by the closed-form inverse kinematics on the arms' branches at every output sample,
//     q̇ = J_q⁻¹ J_x Ẋ, q̈ = J_q⁻¹ (J_x Ẍ + c) (dynamics/h4/h4.hpp)
//   → motor torques by the rigid inverse dynamic model (algebraic: no integration to plan)
//   → objective: duration (Σ T_k, s) | peak_torque (max_k,i |τ_i(t_k)| / τ_max,i, or N m
//     without limits.tau), times objective.scale
//   → constraints on the constraint grid: tau_peak_i = max_k |τ_i| ≤ τ_max,i (limits.tau),
//     det_jx_min = min_k |det J_x| ≥ robot.bounds.det_jx, det_jq_min ≥ robot.bounds.det_jq,
//     gripper_peak = max_k |gear θ| ≤ robot.bounds.gripper, and workspace_margin =
//     min_k,i (1 − |G_i| / √(M_i² + N_i²)) ≥ 0 (inside the workspace and on the branch: the
//     branch can only change where the margin reaches 0). Outside the workspace the arccos is
//     clamped so that every x evaluates.
// Gradients: finite differences by the solvers (simulation.gradient: finite_difference).
// record(x) also replays the motion under PD joint control (h4_simulation.hpp, CVODES, over the
// motion and robot.control.settle s at rest) for three plants: the nominal robot (ideal), the
// first real robot of robot.accuracy (errors, usual loop) and the same with the redundant θ
// loop (redundant); columns <case>_ex .. <case>_etheta are X_real − X_d, the metrics
// <case>_static_error_* their values at the end.
#include <string>
#include <vector>

#include "dynamics/h4/h4.hpp"
#include "planning/robots/h4/h4_kind.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan {

/// The sampled motion of one decision vector (K samples).
struct H4Motion {
  std::vector<double> times;                  ///< K, s
  Eigen::MatrixXd X, q, qd, qdd, tau;         ///< 4 x K each (pose; joints rad; torques N m)
  Eigen::VectorXd det_jx, det_jq, condition;  ///< K
  Eigen::VectorXd margin;  ///< K, min over the arms of 1 − |G| / √(M² + N²)
};

class H4Problem final : public PlanningProblem {
 public:
  /// Throws std::invalid_argument when the spec is not an h4 problem with a pose goal.
  H4Problem(const ProblemSpec& spec, const Formulation& formulation);

  const std::vector<DecisionVariable>& variables() const override { return variables_; }
  int numConstraints() const override { return static_cast<int>(constraint_names_.size()); }
  Eigen::VectorXd constraintLower() const override { return g_lower_; }
  Eigen::VectorXd constraintUpper() const override { return g_upper_; }
  std::vector<std::string> constraintNames() const override { return constraint_names_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;
  RunRecord record(const Eigen::VectorXd& x) const override;

  const H4Model& model() const { return model_; }
  TrajectoryParameters trajectoryParameters(const Eigen::VectorXd& x) const;
  /// The motion of x on the output grid.
  H4Motion sample(const Eigen::VectorXd& x) const;
  /// The motion of a trajectory at the given times (held at the goal after its end).
  H4Motion sampleAt(const QuarticQuinticTrajectory& trajectory,
                    const std::vector<double>& times) const;
  /// The robot's drawing (arms, forearms, nacelle) at joints q and pose X (3-D polylines).
  std::vector<Eigen::Matrix3Xd> drawing(const H4Vector& q, const H4Vector& X) const;

 private:
  void buildVariables();
  void buildConstraints();
  Eigen::VectorXd constraintValues(const H4Motion& m) const;
  double objectiveValue(const H4Motion& m) const;
  /// Fills the closed-loop columns and metrics of rec (see the file comment).
  void replayClosedLoop(const QuarticQuinticTrajectory& trajectory,
                        const std::vector<double>& times, RunRecord& rec) const;
  /// Joints on the branches with the arccos argument clamped, and the workspace margin.
  double clampedInverseKinematics(const H4Vector& X, H4Vector& q) const;

  H4Model model_;
  H4PlanningBounds bounds_;
  double gear_ = 4.0;
  H4Vector start_ = H4Vector::Zero(), goal_ = H4Vector::Zero();
  H4Model real_;  ///< the first real robot of the accuracy study (closed-loop replay)
  std::vector<DecisionVariable> variables_;
  int duration_index_ = -1;
  std::vector<std::string> constraint_names_;
  Eigen::VectorXd g_lower_, g_upper_;
};

}  // namespace flexplan
