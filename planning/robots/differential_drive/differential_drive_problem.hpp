#pragma once
// Kardoš 2014's differential-drive robot planned pose to pose through the same PlanningProblem
// interface as the flexible arm:
//   x = [via_k.q_j, via_k.qd_j (k = 1..m_p, j = 1 right, 2 left) | goal.q_j (final wheel angles,
//        free: the goal is a pose) | T_k (when durations are free)]
//   → quartic/quintic wheel-angle trajectory from start (rest) through the vias to goal.q (rest)
//   → pose p = (x, y, θ) integrated by CVODES, ṗ = poseRate(p, q̇(t)), on the output grid
//   → wheel torques τ = J q̈ + τ_L(q̇) (inverse dynamics, load torques included)
//   → objective: energy ∫ τᵀτ dt | duration | path_length ∫ |v_C| dt | peak_torque max |τ_j|
//   → constraints g(x), each with bounds:
//        q/qd/qdd_max_j ≤ hi, q/qd/qdd_min_j ≥ lo      exact polynomial extrema (limits.q/qd/qdd)
//        tau_peak_j = max_k |τ_j(t_k)| ≤ τ_max,j      constraint grid (limits.tau)
//        goal_distance = ‖(x, y)(T) − goal‖ ≤ tolerance.position
//        goal_heading = wrap(θ(T) − θ_goal) ∈ [−tolerance.heading, tolerance.heading]
//        clearance_i = min_k ‖(x, y)_k − c_i‖ − (ρ_i + R + margin) ≥ 0, one per obstacle
//        workspace_{xmin,xmax,ymin,ymax} = min_k distance of the footprint to that wall − margin ≥ 0
//   on the constraint grid (every round(constraint_dt / output_dt)-th output sample and the last).
//   R = environment.robot_radius, default max(body_radius, wheel_separation / 2) (the wheels
//   stick out of the body).
//
// Bounds are finite (the GA needs them) and follow from the wheel-speed bound W_j (limits.qd, or
// kDefaultWheelSpeed when there is none): any motion with |q̇_j| ≤ W_j has
//   |via_k.q_j − q0_j| ≤ W_j t_k,  |goal.q_j − q0_j| ≤ W_j T,  via_k.qd_j ∈ limits.qd (or ±W_j),
// with t_k, T the latest via and arrival times the durations allow.
//
// Default start: a cubic Hermite curve from the start pose to the goal pose (tangents along both
// headings, length = the distance), timed with a smooth ramp-cruise-ramp law, sampled at the via
// times into wheel angles and rates; then a few minimum-norm Gauss–Newton steps on the final pose
// error, so that the start arrives at the goal (it does not know the obstacles).
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dynamics/differential_drive/differential_drive.hpp"
#include "integrators/cvodes_integrator.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/terms/clearance.hpp"
#include "planning/terms/energy.hpp"
#include "planning/terms/goal_pose.hpp"
#include "planning/terms/joint_limits.hpp"
#include "planning/terms/peak.hpp"
#include "planning/trajectory/trajectory.hpp"

namespace flexplan {

/// Wheel-speed bound used for the variable bounds when limits.qd is not given, rad/s.
inline constexpr double kDefaultWheelSpeed = 10.0;

/// One simulated motion: 2 x K wheel histories, 3 x K poses on `times` (K samples).
struct DifferentialDriveMotion {
  bool ok = true;
  std::string message;
  std::vector<double> times;
  Eigen::MatrixXd q, qd, qdd, tau;  ///< 2 x K (rad, rad/s, rad/s², N m)
  Eigen::MatrixXd pose;             ///< 3 x K (x, y, θ)
  IntegratorStats stats;
};

/// Wheel rates at time t (right, left), rad/s.
using WheelRateFn = std::function<Eigen::Vector2d(double t)>;

/// Integrates ṗ = poseRate(p, q̇(t)) from p(0) = pose0 with CVODES (analytic ∂ṗ/∂p) and records
/// the pose at `times` (>= 0, non-decreasing). Never throws (a failure is a status).
IntegrationResult integrateDifferentialDrivePose(const DifferentialDriveModel& model, const Eigen::Vector3d& pose0,
                                         const WheelRateFn& wheel_rates,
                                         const std::vector<double>& times,
                                         const IntegratorOptions& options);

class DifferentialDriveProblem final : public PlanningProblem {
 public:
  /// Throws std::invalid_argument when the spec is not a differential drive, has no pose goal,
  /// or asks for an objective this problem does not have.
  explicit DifferentialDriveProblem(const ProblemSpec& spec, const Formulation& formulation = {});

  const std::vector<DecisionVariable>& variables() const override { return variables_; }
  int numConstraints() const override { return static_cast<int>(constraint_names_.size()); }
  Eigen::VectorXd constraintLower() const override { return g_lower_; }
  Eigen::VectorXd constraintUpper() const override { return g_upper_; }
  std::vector<std::string> constraintNames() const override { return constraint_names_; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;
  RunRecord record(const Eigen::VectorXd& x) const override;

  const DifferentialDriveModel& model() const { return model_; }
  /// Radius of the circle enclosing the robot used for clearance, m.
  double footprintRadius() const { return footprint_radius_; }
  /// The wheel-angle trajectory that x describes.
  TrajectoryParameters trajectoryParameters(const Eigen::VectorXd& x) const;
  /// Simulates x on the given sample times (clamped to the motion: at rest after arrival).
  DifferentialDriveMotion simulate(const Eigen::VectorXd& x, const std::vector<double>& times) const;
  /// The output grid of x: uniformTimes(motion duration, simulation.output_dt).
  std::vector<double> outputTimes(const Eigen::VectorXd& x) const;

 private:
  struct Values {
    double objective = 0.0;
    double energy = 0.0, path_length = 0.0, peak_torque = 0.0, duration = 0.0;
    Eigen::Vector2d goal = Eigen::Vector2d::Zero();  ///< goal_distance, goal_heading
    Eigen::VectorXd clearance;  ///< per obstacle, then the walls xmin, xmax, ymin, ymax
    Eigen::Vector2d tau_peak = Eigen::Vector2d::Zero();
  };
  void buildVariables();
  void buildConstraints();
  void refineStart();
  Values values(const DifferentialDriveMotion& m, double motion_end) const;

  DifferentialDriveModel model_;
  Eigen::Vector3d start_pose_, goal_pose_;  ///< planar (x, y, heading) of the start and the goal
  IntegratorOptions integrator_;
  double footprint_radius_ = 0.0;
  std::vector<DecisionVariable> variables_;
  int via_index_ = 0;        ///< first via variable
  int goal_index_ = 0;       ///< goal.q1, goal.q2
  int duration_index_ = -1;  ///< first free duration, or −1
  std::vector<std::string> constraint_names_;
  Eigen::VectorXd g_lower_, g_upper_;
  JointLimitsTerm joint_limits_;
  PeakAbsTerm torque_peaks_;  ///< rows only with limits.tau; the peak_torque objective always
  PlanarGoalTerm goal_;
  ClearanceTerm clearance_;  ///< obstacles, then the workspace walls
  EnergyTerm energy_;
  AbsIntegralTerm path_length_{"path_length"};
};

}  // namespace flexplan
