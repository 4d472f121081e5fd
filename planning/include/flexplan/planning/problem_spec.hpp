#pragma once
// A problem file, parsed and validated: plain values, no behaviour. The loader
// (problem_file.hpp) fills it from YAML; planning problems are built from it.
// Units: SI, angles in rad. "n" below is the robot's number of joints.
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "flexplan/dynamics/flexible_chain_params.hpp"
#include "flexplan/planning/nlp.hpp"

namespace flexplan {

/// One robot type per alternative; later issues add more (differential drive, hexapod, ...).
using RobotSpec = std::variant<FlexibleChainParams>;

struct GoalSpec {
  enum class Kind { None, Joint, Cartesian };
  enum class Elbow { Up, Down, Free };
  Kind kind = Kind::None;
  Eigen::VectorXd q;                           ///< n, Kind::Joint
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< endpoint goal, Kind::Cartesian
  std::optional<double> redundancy;            ///< absolute angle of the last link; empty = free
  Elbow elbow = Elbow::Free;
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
  std::string type = "peak_tip_deflection";
  std::optional<std::pair<double, double>> window;  ///< [t0, t1] s; empty = whole motion
  double settle_time = 0.0;                    ///< extra simulated time after arrival, s (>= 0)
};

struct SimulationSpec {
  double rtol = 1e-6;
  double atol = 1e-9;
  long max_steps = 200000;
  double output_dt = 1e-3;                     ///< s, trajectory.csv and objective samples
  double constraint_dt = 0.01;                 ///< s, torque-limit grid
  std::string gradient = "finite_difference";  ///< finite_difference | sensitivity (later)
};

struct ProblemSpec {
  std::string name;
  std::string source;                          ///< file path it was loaded from
  RobotSpec robot;
  Eigen::VectorXd start_q;                     ///< n
  GoalSpec goal;
  TrajectorySpec trajectory;
  JointLimits limits;
  ObjectiveSpec objective;
  SimulationSpec simulation;
  SolverSpec optimizer;
  std::map<std::string, double> initial_guess; ///< decision-variable name -> value
  std::string resolved_yaml;                   ///< the document after --set overrides
};

}  // namespace flexplan
