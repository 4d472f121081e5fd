#pragma once
// A problem file, parsed and validated: plain values, no behaviour. The loader
// (problem_file.hpp) fills it from YAML; planning problems are built from it.
// Units: SI, angles in rad. "n" below is the robot's number of joints.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <memory>
#include <stdexcept>

#include "planning/nlp/solver_spec.hpp"

namespace flexplan {

/// The robot section of a problem file, parsed by its robot kind (planning/kinds/robot_kind.hpp).
/// Each kind derives its own spec (its model parameters); generic code sees only this.
struct RobotSpec {
  virtual ~RobotSpec() = default;
  /// n, the number of joints (actuated coordinates) the trajectory moves.
  virtual int joints() const = 0;
};

/// A pose (x, y, z, α, β, γ): position in m, orientation R = Rz(α)·Ry(β)·Rx(γ) in rad. Planar
/// robots use z = β = γ = 0 and α as their heading (a file may write them as [x, y, heading]).
using Pose6 = Eigen::Matrix<double, 6, 1>;

/// (x, y, heading) of a planar pose.
inline Eigen::Vector3d planarPose(const Pose6& pose) { return {pose[0], pose[1], pose[3]}; }

/// An obstacle in 3-D (m). A circle in the plane of a planar robot is a vertical cylinder.
struct ObstacleSpec {
  enum class Shape { Sphere, Box, Cylinder };
  Shape shape = Shape::Cylinder;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();   ///< cylinder: the axis passes through (x, y)
  double radius = 0.0;                                 ///< sphere, cylinder (> 0)
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  ///< box: half its size along x, y, z
  /// Cylinder: [zmin, zmax] of its extent; empty = unbounded (a wall for planar robots).
  std::optional<std::pair<double, double>> z_range;
};
const char* toString(ObstacleSpec::Shape shape);

/// What the robot must keep clear of. Robot kinds that do not move in an environment refuse a
/// present section (their ProblemRules).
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
  /// Endpoint goal, Kind::Cartesian (m); planar robots write [x, y] and have z = 0.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<double> redundancy;            ///< absolute angle of the last link; empty = free
  Elbow elbow = Elbow::Free;
  /// Kind::Pose: the pose to reach at rest, within ‖position − goal‖ <= position_tolerance and
  /// an orientation error (the heading's, for planar robots) <= heading_tolerance.
  Pose6 pose = Pose6::Zero();
  double position_tolerance = 0.02;            ///< m (> 0)
  double heading_tolerance = 0.05;             ///< rad (> 0)
};

struct TrajectorySpec {
  std::string form = "quartic_quintic";        ///< quartic_quintic | task_space | path | bspline
  int via_points = 1;                          ///< m_p >= 0 (0 with form bspline: it has none)
  /// m_p + 1 entries, s (> 0); with form bspline one entry, the motion's duration T.
  std::vector<double> segment_durations;
  /// form bspline only: the spline's degree p (3..7) and control points per joint N
  /// (BSplineTrajectoryOptions: N >= max(p + 1, 6)).
  int degree = 5;
  int control_points = 8;
  bool free_durations = false;
  std::pair<double, double> duration_bounds{0.2, 5.0};  ///< per segment when free, s
};

struct JointLimits {
  /// Per joint (n entries after expansion); an empty vector means "no limit".
  std::vector<std::pair<double, double>> q, qd, qdd;
  std::vector<double> tau;                     ///< n, symmetric |tau_i| <= tau[i], N m
};

struct ObjectiveSpec {
  /// One of the kind's objective types (ProblemRules::objectives), e.g. peak_tip_deflection
  /// | residual_vibration | energy | duration | path_length | peak_torque | pose_error; a kind
  /// whose own keys combine several (the flexible arm's objective.terms) sets "weighted_sum".
  std::string type = "peak_tip_deflection";
  /// The solvers minimize scale × objective (> 0): brings tiny objectives (a small robot's
  /// energy) to O(1) for solvers without their own objective scaling.
  double scale = 1.0;
  /// How a peak objective is posed to the solver: "direct" = max over the samples (what the GA
  /// minimizes); "epigraph" = an extra variable s, minimized, with d_k² ≤ s² at every sample
  /// (smooth, for gradient solvers); "auto" = epigraph for gradient-based optimizers, else direct.
  /// Kinds without peak objectives refuse "epigraph".
  std::string form = "auto";
};

struct SimulationSpec {
  double rtol = 1e-6;
  double atol = 1e-9;
  long max_steps = 200000;
  double output_dt = 1e-3;                     ///< s, trajectory.csv and objective samples
  double constraint_dt = 0.01;                 ///< s, torque-limit grid
  /// sensitivity | finite_difference; the robot kind's default when the file does not say.
  std::string gradient;
};

/// A robot kind's own keys of the shared sections (limits, objective, simulation), parsed by the kind
/// (RobotKind::parseSections) into its own derived type; generic code sees only this.
struct KindSectionsSpec {
  virtual ~KindSectionsSpec() = default;
  /// Time simulated after the motion's arrival for the objective, s (>= 0): the loader's sample
  /// budget counts it.
  virtual double timeAfterArrival() const { return 0.0; }
  /// The key that sets it ("objective.settle_time"); empty when the kind has none.
  virtual const char* timeAfterArrivalKey() const { return ""; }
};

/// Where a key of the document was written: a file position, or the --set override that wrote
/// it. Kept for checks made after loading (an optimizer back-end checks its options when the run
/// starts), so that their errors name the place like the loader's own.
struct KeyOrigin {
  std::string file;           ///< source name; for an override the option it came from ("--set")
  int line = 0;               ///< 1-based; 0 without a position
  int column = 0;             ///< 1-based; 0 without a position
  std::string override_text;  ///< the override's argument as typed, when one wrote the key
};

/// One override of the document. A command may write an override for an option of its own
/// (simulate's --to 2.0,0.9 is applied as goal={q: [2, 0.90000000000000002]}): messages about
/// the keys it wrote must name that option as the user typed it, not a --set nobody typed.
struct OverrideText {
  /// A --set override.
  explicit OverrideText(std::string set_text) : text(std::move(set_text)) {}
  /// An override standing for `option`, whose argument was typed as `typed_argument`.
  OverrideText(std::string override_text, std::string option_name, std::string typed_argument)
      : text(std::move(override_text)), option(std::move(option_name)), typed(std::move(typed_argument)) {}

  std::string text;              ///< "key.path=value", as applied
  std::string option = "--set";  ///< the command-line option it stands for
  std::string typed;             ///< that option's argument as typed; empty: `text`

  const std::string& argument() const { return typed.empty() ? text : typed; }
  /// How messages name it: "--set a.b=1", "--to 2.0,0.9".
  std::string cited() const { return option + " " + argument(); }
};

struct ProblemSpec;

/// robustness: the plan is evaluated on every variant of the model — every combination of the
/// varied keys' values (a grid) — and the results combined (robust_problem.hpp).
struct RobustnessSpec {
  /// Numeric document key paths ("robot.payload.mass") and their values, in document order.
  std::vector<std::pair<std::string, std::vector<double>>> vary;
  /// worst: the largest of the variants' objectives; mean: their mean. Constraints hold on every
  /// variant (stacked) either way.
  std::string combine = "worst";
  /// One problem per grid point (the document with those values, built by the loader), and the
  /// values that made it (in `vary` order).
  std::vector<std::shared_ptr<const ProblemSpec>> variants;
  std::vector<std::vector<double>> variant_values;
  bool empty() const { return vary.empty(); }
};

struct ProblemSpec {
  std::string name;
  std::string source;                          ///< file path it was loaded from
  std::string robot_type;                      ///< robot.type, the registered kind's name
  std::shared_ptr<const RobotSpec> robot;      ///< the kind's own spec (robotSpecAs<T>())
  Eigen::VectorXd start_q;                     ///< n
  Pose6 start_pose = Pose6::Zero();            ///< kinds whose start is a pose (mobile bases)
  GoalSpec goal;
  TrajectorySpec trajectory;
  JointLimits limits;
  EnvironmentSpec environment;
  ObjectiveSpec objective;
  SimulationSpec simulation;
  /// The kind's own keys of objective and simulation (kindSectionsAs<T>()); never null after loading.
  std::shared_ptr<const KindSectionsSpec> kind_sections;
  SolverSpec optimizer;
  std::map<std::string, double> initial_guess; ///< decision-variable name -> value
  RobustnessSpec robustness;                   ///< empty: the document's own model only
  std::string resolved_yaml;                   ///< the document after --set overrides
  /// "optimizer.name" and "optimizer.options.<key>" as written.
  std::map<std::string, KeyOrigin> origins;
};

/// The robot spec of `spec` as the kind's own type T. Throws std::invalid_argument naming the
/// expected and the actual robot.type when it is another kind's.
template <class T>
const T& robotSpecAs(const ProblemSpec& spec, const char* expected_type) {
  const auto* robot = dynamic_cast<const T*>(spec.robot.get());
  if (robot == nullptr) {
    throw std::invalid_argument(std::string("robot: expected robot.type ") + expected_type + ", got " +
                                (spec.robot_type.empty() ? "none" : spec.robot_type));
  }
  return *robot;
}

/// The kind's own section keys of `spec` as the kind's type T. Throws std::invalid_argument naming
/// the expected and the actual robot.type when they are another kind's (or absent).
template <class T>
const T& kindSectionsAs(const ProblemSpec& spec, const char* expected_type) {
  const auto* sections = dynamic_cast<const T*>(spec.kind_sections.get());
  if (sections == nullptr) {
    throw std::invalid_argument(std::string("objective, simulation: expected the sections of robot.type ") +
                                expected_type + ", got " + (spec.robot_type.empty() ? "none" : spec.robot_type));
  }
  return *sections;
}

}  // namespace flexplan
