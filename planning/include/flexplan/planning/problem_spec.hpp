#pragma once
// A problem file, parsed and validated: plain values, no behaviour. The loader
// (problem_file.hpp) fills it from YAML; planning problems are built from it.
// Units: SI, angles in rad. "n" below is the robot's number of joints.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "flexplan/dynamics/diff_drive.hpp"
#include "flexplan/dynamics/flexible_chain_params.hpp"
#include "flexplan/planning/nlp.hpp"

namespace flexplan {

/// robot.type differential_drive: the two wheel angles are the joints (1 = right, 2 = left).
struct DiffDriveRobotSpec {
  DiffDriveParams params;
  int joints() const { return 2; }
};

/// One robot type per alternative; later issues add more (hexapod, ...).
using RobotSpec = std::variant<FlexibleChainParams, DiffDriveRobotSpec>;

/// A circular obstacle in the plane of motion (m).
struct ObstacleSpec {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

/// The task plane around a mobile robot: what it must keep clear of. Robot types that do not
/// move in an environment reject a non-empty one (makePlanningProblem).
struct EnvironmentSpec {
  std::vector<ObstacleSpec> obstacles;
  /// [xmin, xmax, ymin, ymax] the whole robot footprint must stay inside; empty = unbounded.
  std::optional<std::array<double, 4>> workspace;
  double clearance = 0.0;                      ///< extra margin to obstacles and walls, m (>= 0)
  /// Radius of the circle enclosing the robot, m (> 0); empty = the robot type's default
  /// (differential drive: max(body_radius, wheel_separation / 2)).
  std::optional<double> robot_radius;
  bool empty() const { return obstacles.empty() && !workspace; }
};

struct GoalSpec {
  enum class Kind { None, Joint, Cartesian, Pose };
  enum class Elbow { Up, Down, Free };
  Kind kind = Kind::None;
  Eigen::VectorXd q;                           ///< n, Kind::Joint
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< endpoint goal, Kind::Cartesian
  std::optional<double> redundancy;            ///< absolute angle of the last link; empty = free
  Elbow elbow = Elbow::Free;
  /// Kind::Pose (mobile robots): planar pose (x, y, heading) to reach at rest, within
  /// ‖(x, y) − goal‖ <= position_tolerance and |wrap(heading − goal)| <= heading_tolerance.
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  double position_tolerance = 0.02;            ///< m (> 0)
  double heading_tolerance = 0.05;             ///< rad (> 0)
};

struct TrajectorySpec {
  std::string form = "quartic_quintic";
  int via_points = 1;                          ///< m_p >= 0
  std::vector<double> segment_durations;       ///< m_p + 1 entries, s (> 0)
  bool free_durations = false;
  std::pair<double, double> duration_bounds{0.2, 5.0};  ///< per segment when free, s
};

struct JointLimits {
  /// Per joint (n entries after expansion); an empty vector means "no limit".
  std::vector<std::pair<double, double>> q, qd, qdd;
  std::vector<double> tau;                     ///< n, symmetric |tau_i| <= tau[i], N m
};

struct ObjectiveSpec {
  /// peak_tip_deflection | residual_vibration | rms_tip_deflection | energy | duration
  /// | path_length | peak_torque (which ones a robot type supports: makePlanningProblem)
  std::string type = "peak_tip_deflection";
  std::optional<std::pair<double, double>> window;  ///< [t0, t1] s; empty = whole motion
  double settle_time = 0.0;                    ///< extra simulated time after arrival, s (>= 0)
  /// The solvers minimize scale × objective (> 0): brings tiny objectives (a small robot's
  /// energy) to O(1) for solvers without their own objective scaling. Mobile robots only so far.
  double scale = 1.0;
  /// How a peak objective (peak_tip_deflection, residual_vibration) is posed to the solver:
  /// "direct" = max over the samples (what the GA minimizes); "epigraph" = an extra variable s,
  /// minimized, with d_k² ≤ s² at every sample (smooth, for gradient solvers; torque limits are
  /// then posed per sample too); "auto" = epigraph for gradient-based optimizers, else direct.
  std::string form = "auto";
};

/// CVODES forward-sensitivity settings (simulation.gradient = sensitivity).
struct SensitivitySpec {
  std::string method = "staggered";  ///< staggered | simultaneous
  std::string rhs = "exact";         ///< exact (model tangents) | difference_quotient (CVODES')
  bool error_control = true;         ///< sensitivities in the local error test
  double rtol = 0.0;                 ///< 0: simulation.rtol
  double atol = 0.0;                 ///< 0: simulation.atol
};

struct SimulationSpec {
  double rtol = 1e-6;
  double atol = 1e-9;
  long max_steps = 200000;
  double output_dt = 1e-3;                     ///< s, trajectory.csv and objective samples
  double constraint_dt = 0.01;                 ///< s, torque-limit grid
  /// sensitivity | finite_difference; empty = the robot's default (arms: sensitivity, mobile
  /// robots: finite_difference, the only one they have so far).
  std::string gradient;
  SensitivitySpec sensitivity;
  /// Highest BDF order of CVODES for the arm (1..5). 2 is A-stable on the undamped element modes
  /// (see IntegratorOptions::max_order); higher orders pay off only at tight tolerances.
  int max_order = 2;
};

struct ProblemSpec {
  std::string name;
  std::string source;                          ///< file path it was loaded from
  RobotSpec robot;
  Eigen::VectorXd start_q;                     ///< n
  Eigen::Vector3d start_pose = Eigen::Vector3d::Zero();  ///< mobile robots: (x, y, heading)
  GoalSpec goal;
  TrajectorySpec trajectory;
  JointLimits limits;
  EnvironmentSpec environment;
  ObjectiveSpec objective;
  SimulationSpec simulation;
  SolverSpec optimizer;
  std::map<std::string, double> initial_guess; ///< decision-variable name -> value
  std::string resolved_yaml;                   ///< the document after --set overrides
};

}  // namespace flexplan
