#pragma once
// Task-space planning for a Gough–Stewart hexapod (robot.type gough_stewart). Two forms:
//   trajectory.form task_space (point to point): the platform pose s = (x, y, z, α, β, γ) moves
//     from start.pose (rest) through via poses to goal.pose (rest) with the quartic/quintic
//     timing of TaskSpaceTrajectory; x = [via_k.{x..gamma}, via_k.{xd..gammad} | T_k].
//   trajectory.form path (the benchmark circle, robot.path): the platform origin runs once round
//     the circle at constant orientation; the time law θ(t) ∈ [0, 2π] is a quartic/quintic
//     (one coordinate) from rest through via points to rest; x = [via_k.theta, via_k.thetad | T_k].
// At every output sample: inverse kinematics (l_j, α_j, β_j, J⁻¹), the actuator forces by the
// 19-body inverse dynamics with friction (Q = inertial + gravity + friction), |v_E| and cond(J⁻¹).
// Objectives (objective.type): peak_torque = max_{k,j} |Q_j(t_k)| (N) | duration (s) |
// energy = ∫ Σ_j Q_j² dt (N² s, the direct drives' copper losses up to a resistance factor).
// Constraints on the constraint grid: l_min ≤ l_j ≤ l_max (limits.q per leg: rows l<j>_min,
// l<j>_max), |Q_j| ≤ limits.tau (Q_peak<j>), max |α_j|, |β_j| ≤ robot.cardan_limit
// (cardan_peak), max |v_E| ≤ robot.max_platform_speed (speed_peak), max cond(J⁻¹) ≤
// robot.max_condition (condition_peak). Rows whose bound is absent are left out.
// Gradients: finite differences by the solvers. record(x) also replays the computed forces
// through the forward dynamics under CVODES and reports the largest platform-position deviation
// as the metric replay_error (m).
#include <string>
#include <vector>

#include "dynamics/gough_stewart/gough_stewart.hpp"
#include "integrators/cvodes_integrator.hpp"
#include "planning/robots/gough_stewart/gough_stewart_kind.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/terms/peak.hpp"
#include "planning/trajectory/task_space_trajectory.hpp"

namespace flexplan {

/// The sampled motion of one decision vector (K samples).
struct GoughStewartMotion {
  std::vector<double> times;                    ///< K
  Eigen::MatrixXd pose, twist, twist_rate;      ///< 6 x K: s; (v, ω); (a, ω̇) (base frame)
  Eigen::MatrixXd lengths, rates, alpha, beta;  ///< 6 x K: l_j, l̇_j, α_j, β_j
  Eigen::MatrixXd forces, inertial, gravity, friction;  ///< 6 x K, N
  Eigen::RowVectorXd speed, condition;                  ///< K: |v_E|, cond(J⁻¹)
};

class GoughStewartProblem final : public PlanningProblem {
 public:
  /// Throws std::invalid_argument when the spec is not a hexapod problem or a pose is out of
  /// reach (naming the section).
  GoughStewartProblem(const ProblemSpec& spec, const Formulation& formulation);

  const std::vector<DecisionVariable>& variables() const override { return variables_; }
  int numConstraints() const override { return static_cast<int>(constraint_names_.size()); }
  Eigen::VectorXd constraintLower() const override { return g_lower_; }
  Eigen::VectorXd constraintUpper() const override { return g_upper_; }
  std::vector<std::string> constraintNames() const override { return constraint_names_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;
  RunRecord record(const Eigen::VectorXd& x) const override;

  const GoughStewartModel& model() const { return model_; }
  /// The motion of x (n) on the output grid.
  GoughStewartMotion sample(const Eigen::VectorXd& x) const;
  /// The platform state of x at time t: pose s (6), twist and twist rate (6 each).
  void platformState(const Eigen::VectorXd& x, double t, Vector6d& pose, Vector6d& twist,
                     Vector6d& twist_rate) const;

 private:
  TrajectoryParameters trajectoryParameters(const Eigen::VectorXd& x) const;
  void circleState(double theta, double theta_rate, double theta_acc, Vector6d& pose,
                   Vector6d& twist, Vector6d& twist_rate) const;
  void buildVariables();
  void buildConstraints();
  double objectiveValue(const GoughStewartMotion& m) const;
  void evaluateConstraints(const GoughStewartMotion& m, Eigen::Ref<Eigen::VectorXd> g) const;
  double replayError(const Eigen::VectorXd& x, const GoughStewartMotion& m, IntegratorStats& stats,
                     std::string& message) const;

  const GoughStewartRobotSpec& robot_;
  GoughStewartModel model_;
  bool path_ = false;  ///< trajectory.form path
  Pose6 start_pose_ = Pose6::Zero(), goal_pose_ = Pose6::Zero();
  IntegratorOptions integrator_;
  std::vector<DecisionVariable> variables_;
  int duration_index_ = -1;
  PeakAbsTerm force_peaks_;
  std::vector<std::string> constraint_names_;
  Eigen::VectorXd g_lower_, g_upper_;
};

}  // namespace flexplan
