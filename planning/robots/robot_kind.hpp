#pragma once
// Robot kinds: everything generic code (the problem-file loader, --set, the commands, compare,
// sweep, Python) needs to know about one value of robot.type, in one registered descriptor.
// Generic code never branches on a kind; it asks the registry:
//
//   robot section   schema (its key table) + parse (MapReader → the kind's RobotSpec)
//   the document    rules: which goals, start poses, environments, objectives, gradients and
//                   keys the kind accepts (the loader checks them and names the kinds that do)
//   planning        makeProblem (ProblemSpec + Formulation → PlanningProblem)
//   inspection      optional verbs: kinematics, dynamics, modes, accuracy, baselines (absent = "not available")
//   run folders     recordColumns (the documented trajectory.csv header)
//
// Adding a kind: its folders (dynamics/<model>/, planning/robots/<kind>/, tests/robots/<kind>/),
// a function returning its RobotKind, and one line in registered_kinds.cpp.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "planning/io/problem_spec.hpp"
#include "planning/nlp/formulation.hpp"
#include "planning/robots/accuracy.hpp"
#include "planning/robots/baselines.hpp"
#include "planning/robots/inspection.hpp"

namespace flexplan {

class PlanningProblem;
namespace schema {
struct MapSchema;
class MapReader;
}  // namespace schema

/// What a kind accepts in the rest of the document besides its robot section.
struct ProblemRules {
  /// Goal forms: "q" (joint goal), "position" (endpoint goal, with redundancy/elbow for planar
  /// redundant arms), "pose" (pose goal with tolerances). Empty: no goal section.
  std::vector<std::string> goals;
  /// trajectory.form values: quartic_quintic (joint space) and, for kinds planned in task space,
  /// task_space (the same timing on the pose coordinates of the end effector).
  std::vector<std::string> trajectory_forms{"quartic_quintic"};
  bool start_q_required = true;   ///< else start.q defaults to zeros
  bool start_pose = false;        ///< start.pose allowed (a mobile base's pose)
  bool environment = false;       ///< environment section allowed
  std::vector<std::string> objectives;  ///< objective.type values; the first is the default
  std::vector<std::string> gradients;   ///< simulation.gradient values; the first is the default
  /// Document key paths the kind does not use ("objective.window", "simulation.max_order"):
  /// present in a file, they are an error naming the kinds that do use them.
  std::vector<std::string> unused_keys;
  bool planar = false;            ///< moves in the x–y plane: 2-D drawings, [x, y] positions
  /// Pose6 indices a shorter pose argument of the inspection verbs fills, in order (the rest 0):
  /// e.g. {0, 1, 2, 3} lets a 4-dof robot take --pose x,y,z,alpha. Empty: 6 values only.
  std::vector<int> short_pose;
};

struct RobotKind {
  std::string name;      ///< robot.type
  std::string summary;   ///< one line for listings and docs
  const schema::MapSchema* schema = nullptr;  ///< the robot section's keys ("type" included)
  std::function<std::shared_ptr<const RobotSpec>(const schema::MapReader&)> parse;
  ProblemRules rules;
  /// Cross-section checks after the whole document is read; throws std::invalid_argument with
  /// "key.path: message" (the loader turns it into a located problem-file error). Optional.
  std::function<void(const ProblemSpec&)> validate;
  std::function<std::unique_ptr<PlanningProblem>(const ProblemSpec&, const Formulation&)> makeProblem;
  /// --set overrides that make a problem of this kind cheap to check derivatives on (a coarser
  /// model, tight integration), for the contract tests and `flexplan check --gradients` users.
  /// Optional: none needed when the kind has no gradients of its own.
  std::function<std::vector<std::string>(const ProblemSpec&)> gradientCheckOverrides;
  /// trajectory.csv columns of a record (first "t"), for the docs and the contract tests.
  std::function<std::vector<std::string>(const ProblemSpec&)> recordColumns;
  // Optional inspection verbs (throw std::invalid_argument for a bad query).
  std::function<InspectionReport(const ProblemSpec&, const KinematicsQuery&)> kinematics;
  std::function<InspectionReport(const ProblemSpec&, const DynamicsQuery&)> dynamics;
  bool dynamics_regressor = false;  ///< dynamics answers DynamicsQuery::regressor
  std::function<std::vector<double>(const ProblemSpec&, const ModesQuery&)> modes;  ///< Hz, ascending
  /// Optional static accuracy study (flexplan accuracy): real robots with geometric errors under
  /// the nominal controller (throw std::invalid_argument for a bad query).
  std::function<AccuracyReport(const ProblemSpec&, const AccuracyQuery&)> accuracy;
  /// flexplan baselines: the practitioner's motions for the problem, simulated with its model
  /// (optional; throws std::invalid_argument for a bad query).
  std::function<BaselineReport(const ProblemSpec&, const BaselineQuery&)> baselines;
  /// Optional closed-loop simulation (flexplan simulate --controller NAME): the controllers the
  /// kind offers and the run (throws std::invalid_argument for a bad controller or problem).
  std::vector<std::string> controllers;
  std::function<ControlledRun(const ProblemSpec&, const std::string& controller)> simulateControlled;
  /// Optional parameter identification (flexplan identify): estimates, standard deviations,
  /// condition number (throws std::invalid_argument for missing columns or bad weights).
  std::function<IdentificationReport(const ProblemSpec&, const IdentifyQuery&)> identify;
};

/// The registered kinds, in registration order (registered_kinds.cpp).
const std::vector<RobotKind>& robotKinds();
/// The kind named `name`, or nullptr.
const RobotKind* findRobotKind(std::string_view name);
/// The kind named `name`; throws std::invalid_argument listing the registered kinds.
const RobotKind& robotKind(std::string_view name);
/// "a | b | c" of the registered kinds.
std::string robotKindNames();
/// The names of the kinds for which `has` is true, "a, b" (for "available for ..." messages).
std::string robotKindsWith(const std::function<bool(const RobotKind&)>& has);

/// The kinds built into flexplan: defined in registered_kinds.cpp, one line per kind.
std::vector<RobotKind> builtInRobotKinds();

}  // namespace flexplan
