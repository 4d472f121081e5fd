#pragma once
// Point-to-point planning for a rigid serial chain (robot.type serial_chain):
//   x = [via_k.q_j, via_k.qd_j (k = 1..m_p, j = 1..n) | T_k (when durations are free)]
//   (trajectory.form task_space, 6 joints: via_k.{x, y, z, alpha, beta, gamma} and their rates
//    via_k.{xd, ..., gammad}: the same timing on the tool pose, joints by inverse kinematics at
//    every sample, q̇ = J⁻¹(v, ω), q̈ = J⁻¹((a, ω̇) − J̇q̇); limits then on the samples. The tool
//    reaches the goal's pose; the joints end where the inverse kinematics continued along the path
//    leads, possibly another branch than goal.q, e.g. a wrist flip)
//   → quartic/quintic joint trajectory from start (rest) through the via points to the joint
//     goal (rest): goal.q, or the posture that reaches goal.pose (inverse kinematics from start.q)
//   → computed torques τ(t_k) = M q̈ + c + g + f by recursive Newton–Euler on the output grid
//     (a rigid chain needs no integration to plan: its inverse dynamics is algebraic)
//   → objective (terms/): energy ∫ τᵀτ dt | duration | peak_torque
//   → constraints: q, q̇, q̈ limits from the exact polynomial extrema (JointLimitsTerm),
//     tau_peak_j = max_k |τ_j(t_k)| ≤ τ_max,j on the constraint grid (PeakAbsTerm), and per
//     obstacle the tool point's clearance min_k (signed distance − environment.clearance −
//     robot_radius) ≥ 0 on the constraint grid (ClearanceTerm).
// Gradients: finite differences by the solvers (simulation.gradient: finite_difference).
// record(x) also replays the computed torques through the forward dynamics (CVODES) and reports
// the largest joint deviation as the metric `replay_error` (rad or m): inverse and forward
// dynamics must agree.
#include <vector>

#include "dynamics/serial_chain/serial_chain.hpp"
#include "integrators/cvodes_integrator.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/terms/clearance.hpp"
#include "planning/terms/joint_limits.hpp"
#include "planning/terms/peak.hpp"
#include "planning/trajectory/task_space_trajectory.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan {

/// The sampled motion of one decision vector (K samples).
struct SerialChainMotion {
  std::vector<double> times;   ///< K
  Eigen::MatrixXd q, qd, qdd;  ///< n x K
  Eigen::MatrixXd tau;         ///< n x K, computed torques
  Eigen::MatrixXd tool;        ///< 3 x K, tool point in the base frame
  /// Per joint: max and min of q, q̇, q̈ — exact polynomial extrema in joint space, the sampled
  /// ones in task space (no gradients: the problem's gradients are finite differences).
  std::vector<JointExtrema> extrema;
};

class SerialChainProblem final : public PlanningProblem {
 public:
  /// Throws std::invalid_argument when the spec is not a serial chain, has no goal, or its pose
  /// goal cannot be reached.
  SerialChainProblem(const ProblemSpec& spec, const Formulation& formulation);

  const std::vector<DecisionVariable>& variables() const override { return variables_; }
  int numConstraints() const override { return static_cast<int>(constraint_names_.size()); }
  Eigen::VectorXd constraintLower() const override { return g_lower_; }
  Eigen::VectorXd constraintUpper() const override { return g_upper_; }
  std::vector<std::string> constraintNames() const override { return constraint_names_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;
  RunRecord record(const Eigen::VectorXd& x) const override;

  const SerialChainModel& model() const { return model_; }
  TrajectoryParameters trajectoryParameters(const Eigen::VectorXd& x) const;
  /// q, q̇, q̈, τ and the tool point on the output grid of x's motion.
  SerialChainMotion sample(const Eigen::VectorXd& x) const;

 private:
  SerialChainMotion emptyMotion(double duration) const;
  SerialChainMotion sampleJointSpace(const QuarticQuinticTrajectory& trajectory) const;
  SerialChainMotion sampleTaskSpace(const TaskSpaceTrajectory& trajectory) const;
  /// q̇, q̈ (6) and q (in: the guess, out: the inverse kinematics) of the pose trajectory at t.
  void taskSpaceJoints(const TaskSpaceTrajectory& trajectory, double t, SerialChainData& data,
                       Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                       Eigen::Ref<Eigen::VectorXd> qdd) const;
  std::vector<JointExtrema> sampledExtrema(const SerialChainMotion& m) const;
  void choosePoseCoordinates();
  void buildVariables();
  void buildJointVariables();
  void buildPoseVariables();
  void addDurationVariables();
  void buildConstraints();
  double objectiveValue(const SerialChainMotion& m) const;

  SerialChainModel model_;
  Eigen::VectorXd q_goal_;  ///< n: goal.q, or the inverse kinematics of goal.pose
  bool task_space_ = false;  ///< trajectory.form task_space
  PoseCoordinates start_pose_ = PoseCoordinates::Zero(), goal_pose_ = PoseCoordinates::Zero();  ///< tool, task space
  IntegratorOptions integrator_;
  std::vector<DecisionVariable> variables_;
  int duration_index_ = -1;  ///< first free duration, or −1
  JointLimitsTerm limits_;
  PeakAbsTerm torque_peaks_;
  ClearanceTerm clearance_;
  std::vector<std::string> constraint_names_;
  Eigen::VectorXd g_lower_, g_upper_;
};

}  // namespace flexplan
