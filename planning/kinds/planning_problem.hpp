#pragma once
// A planning problem: a robot, a task and a trajectory form from a problem file, posed as one
// NlpProblem that every solver takes. Each robot kind implements it (robot_kind.hpp); the
// command and the solvers see only this.
//
// decision vector x (n = variables().size()) → joint trajectory → simulated response →
// objective and constraints.  record(x) gives the time histories written to a run folder.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "integrators/integrator_stats.hpp"
#include "planning/nlp/nlp.hpp"
#include "planning/spec/problem_spec.hpp"
#include "planning/nlp/formulation.hpp"

namespace flexplan {

struct DecisionVariable {
  std::string name;         ///< e.g. "via1.q2" (used by initial_guess and summary.json)
  std::string unit;         ///< "rad", "rad/s", "s", ...
  std::string description;
  double lower = -kInfinity;
  double upper = kInfinity;
  double start = 0.0;       ///< default start value (initial_guess overrides it)
};

/// A drawing of the robot at one instant: 3-D polylines (the arm's deformed axis, a mobile
/// base's outline, a serial arm's links, ...); planar robots have z = 0.
struct RobotFrame {
  double t = 0.0;
  std::vector<Eigen::Matrix3Xd> polylines;  ///< 3 x points each
};

/// A planar polyline (2 x points) lifted to z = 0.
Eigen::Matrix3Xd planarPolyline(const Eigen::Matrix2Xd& xy);
/// A planar point lifted to z = 0.
inline Eigen::Vector3d planarPoint(const Eigen::Vector2d& xy) { return {xy.x(), xy.y(), 0.0}; }

/// Everything a run folder needs from one simulated decision vector.
/// A time interval to shade in the time plots (e.g. the settling window after arrival), s.
struct TimeSpan {
  std::string label;
  double t0 = 0.0, t1 = 0.0;
};

struct RunRecord {
  bool ok = true;                       ///< the simulation completed
  std::string message;                  ///< why not, when !ok
  std::vector<std::string> columns;     ///< trajectory.csv header (first column "t")
  Eigen::MatrixXd table;                ///< samples x columns
  std::map<std::string, double> metrics;            ///< scalar results for summary.json
  std::map<std::string, std::pair<double, double>> column_limits;  ///< e.g. "qd1" → (−8, 8)
  std::vector<RobotFrame> frames;       ///< drawings at a few instants
  bool planar = true;                   ///< draw in the x-y plane (else in 3-D)
  std::vector<ObstacleSpec> obstacles;  ///< for drawings
  std::vector<Eigen::Vector3d> targets; ///< start / goal points to mark in drawings
  IntegratorStats stats;                ///< of the simulation
  std::vector<TimeSpan> spans;          ///< windows shaded in the time plots
  /// Metrics the compare tables show for every run besides the objective (names in `metrics`).
  std::vector<std::string> table_metrics;
};

/// How record() draws the robot (RunRecord::frames).
struct DrawingOptions {
  /// 0: the kind's few snapshots of the motion; > 0: a drawing every 1/frame_rate s of the
  /// whole record, settling window included (an animation), Hz.
  double frame_rate = 0.0;
  /// Elastic deformations magnified this many times in the drawings only (> 0).
  double deflection_scale = 1.0;
  /// Throws std::invalid_argument: frame_rate < 0 or not finite, scale not > 0 and finite.
  void validate() const;
};

class PlanningProblem : public NlpProblem {
 public:
  explicit PlanningProblem(ProblemSpec spec) : spec_(std::move(spec)) {}
  const ProblemSpec& spec() const { return spec_; }

  /// The decision variables, their bounds and default start values.
  virtual const std::vector<DecisionVariable>& variables() const = 0;
  /// Simulates x (n) on the output grid and returns the run's histories and metrics.
  virtual RunRecord record(const Eigen::VectorXd& x) const = 0;

  // NlpProblem, from variables() and spec().initial_guess:
  std::string name() const override { return spec_.name; }
  int numVariables() const override { return static_cast<int>(variables().size()); }
  Eigen::VectorXd lowerBounds() const override;
  Eigen::VectorXd upperBounds() const override;
  /// Default starts, with initial_guess entries applied by name (unknown names throw
  /// std::invalid_argument listing the valid ones).
  Eigen::VectorXd startPoint() const override;
  std::vector<std::string> variableNames() const override;

  /// Drawing options of later record() calls (validated; not to be changed while one runs).
  void setDrawing(const DrawingOptions& drawing);
  const DrawingOptions& drawing() const { return drawing_; }
  /// The instants to draw: `snapshots` evenly over [0, motion_end], or k / drawing().frame_rate
  /// for k = 0, 1, ... up to record_end (and record_end itself); ascending, s.
  std::vector<double> frameTimes(int snapshots, double motion_end, double record_end) const;

 private:
  ProblemSpec spec_;
  DrawingOptions drawing_;
};

/// "q1", "tau3": a per-joint column or variable name (j from 0).
std::string jointName(const char* prefix, int j);

/// limits[j], or `fallback` when the quantity has no limits (an empty list).
std::pair<double, double> limitOr(const std::vector<std::pair<double, double>>& limits, int j,
                                  std::pair<double, double> fallback);

/// record.column_limits of the joint columns q<j>, qd<j>, qdd<j>, tau<j> (the plots' dashed lines)
/// from the problem's limits, n joints.
void addJointColumnLimits(const JointLimits& limits, int n, RunRecord& record);

}  // namespace flexplan
