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
// Gradients (simulation.gradient): finite_difference leaves them to the solvers; sensitivity
// (joint space only) gives ∇f and ∂g/∂x exactly by the chain rule, per sample k
//   ∂q_k/∂x = ∂q/∂p P (+ q̇ s_k ∂T/∂x), the same for q̇ (+ q̈ s_k) and q̈ (+ jerk s_k),
//   ∂τ_k/∂x = ∂τ/∂q ∂q_k/∂x + ∂τ/∂q̇ ∂q̇_k/∂x + M ∂q̈_k/∂x     (serial_chain_derivatives.hpp),
//   ∂tool_k/∂x = J_v(q_k) ∂q_k/∂x,
// with P = ∂p/∂x (constant: the goal is fixed) and the terms' own Jacobians; the joint limits
// chain the extrema's parameter gradients with P. The task-space form has none (its joints come
// from the inverse kinematics at every sample): providesGradients() is false there and the kind
// refuses sensitivity with it.
// Sample grid: fixed durations sample uniformTimes(T, output_dt). Free durations sample the
// normalized grid s_k = t⁰_k / T⁰ of the start's durations (T⁰ = their sum, t⁰ = uniformTimes(T⁰,
// output_dt)) at t_k = s_k T: the sample count does not depend on x, so every value is smooth in
// the durations (a uniform dt grid would add and drop samples as T moves: kinks at every grid
// crossing, one of them at the start point itself) and ∂t_k/∂T_i = s_k is exact. At T = T⁰ the
// grid is the uniform one; elsewhere its spacing is output_dt T / T⁰.
// record(x) also replays the computed torques through the forward dynamics (CVODES) and reports
// the largest joint deviation as the metric `replay_error` (rad or m): inverse and forward
// dynamics must agree.
#include <cstdint>
#include <vector>

#include "dynamics/serial_chain/serial_chain.hpp"
#include "integrators/cvodes_integrator.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/terms/clearance.hpp"
#include "planning/terms/duration.hpp"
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
  /// Per joint: max and min of q, q̇, q̈ — exact polynomial extrema (with their parameter
  /// gradients) in joint space, the sampled ones in task space (no gradients).
  std::vector<JointExtrema> extrema;
  /// With gradients only (else 0 x 0), stacked sample-major (SampleJacobians' layout): rows
  /// k n .. k n + n − 1 of dtau hold ∂τ_k/∂x, rows 3k .. 3k + 2 of dtool hold ∂tool_k/∂x.
  Eigen::MatrixXd dtau;   ///< (K n) x numVariables()
  Eigen::MatrixXd dtool;  ///< (3 K) x numVariables()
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
  /// True with simulation.gradient: sensitivity in joint space (trajectory.form quartic_quintic).
  bool providesGradients() const override { return exact_gradients_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;
  RunRecord record(const Eigen::VectorXd& x) const override;

  const SerialChainModel& model() const { return model_; }
  TrajectoryParameters trajectoryParameters(const Eigen::VectorXd& x) const;
  /// q, q̇, q̈, τ and the tool point on the output grid of x's motion (no Jacobians).
  SerialChainMotion sample(const Eigen::VectorXd& x) const;
  /// The sample times of a motion lasting `duration` (see the file comment), into times.
  void sampleTimes(double duration, std::vector<double>& times) const;

 private:
  struct Workspace;
  static Workspace& threadWorkspace(const SerialChainProblem& owner);

  /// x's motion into m (with its Jacobians when asked: joint space only).
  void fillMotion(const Eigen::VectorXd& x, bool jacobians, Workspace& w, SerialChainMotion& m) const;
  void shapeMotion(double duration, bool jacobians, SerialChainMotion& m) const;
  void sampleJointSpace(const QuarticQuinticTrajectory& trajectory, SerialChainData& data,
                        SerialChainMotion& m) const;
  void sampleWithJacobians(const QuarticQuinticTrajectory& trajectory, Workspace& w, SerialChainMotion& m) const;
  void addTimeShift(const QuarticQuinticTrajectory& trajectory, double t, double slope,
                    const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& qdd,
                    Workspace& w) const;
  static void jerkAt(const QuarticQuinticTrajectory& trajectory, double t, Eigen::Ref<Eigen::VectorXd> jerk);
  void sampleTaskSpace(const TaskSpaceTrajectory& trajectory, SerialChainData& data, SerialChainMotion& m) const;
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
  void buildSampleGrid();
  Eigen::MatrixXd parameterJacobian() const;
  /// The objective (unscaled) and, when gradient is not null, its gradient (numVariables(),
  /// sized; needs m's Jacobians).
  double objectiveValue(const SerialChainMotion& m, const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const;
  SampledSignal torqueSignal(const SerialChainMotion& m, bool jacobians) const;
  SampledSignal toolSignal(const SerialChainMotion& m, bool jacobians) const;
  void evaluateConstraints(const SerialChainMotion& m, bool gradients, NlpEvaluation& out) const;

  SerialChainModel model_;
  Eigen::VectorXd q_goal_;  ///< n: goal.q, or the inverse kinematics of goal.pose
  bool task_space_ = false;  ///< trajectory.form task_space
  PoseCoordinates start_pose_ = PoseCoordinates::Zero(), goal_pose_ = PoseCoordinates::Zero();  ///< tool, task space
  IntegratorOptions integrator_;
  std::vector<DecisionVariable> variables_;
  int duration_index_ = -1;  ///< first free duration, or −1
  bool exact_gradients_ = false;  ///< simulation.gradient: sensitivity, joint space
  std::vector<double> fixed_times_;       ///< fixed durations: the sample times
  std::vector<double> normalized_times_;  ///< free durations: s_k in [0, 1]
  std::vector<Eigen::Index> grid_, every_;  ///< the constraint grid; all K samples
  Eigen::MatrixXd dp_dx_;  ///< ∂p/∂x, parameterCount() x numVariables() (joint space)
  std::uint64_t id_ = 0;  ///< tells the thread workspaces of two problems apart
  JointLimitsTerm limits_;
  PeakAbsTerm torque_peaks_;
  ClearanceTerm clearance_;
  DurationTerm duration_;  ///< the duration objective's term
  std::vector<std::string> constraint_names_;
  Eigen::VectorXd g_lower_, g_upper_;
};

}  // namespace flexplan
