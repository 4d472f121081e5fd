#pragma once
// Robot kinds: what generic code (the problem-file loader, --set, the commands, compare, sweep,
// Python) needs to know about one value of robot.type, in one descriptor. Generic code never
// branches on a kind; it asks the registry (planning/robots/robot_registry.hpp).
//
// The required core, which every kind fills:
//   robot section   schema (its key table) + parse (MapReader → the kind's RobotSpec)
//   the document    sections: the kind's key table of each shared section (goal, trajectory,
//                   limits, environment, objective, simulation), with keys of its own read by
//                   parseSections into its KindSectionsSpec; rules: which goals, start poses,
//                   environments, objectives and gradients it accepts (the loader checks them
//                   and names the kinds that do)
//   planning        makeProblem (ProblemSpec + Formulation → PlanningProblem)
//   run folders     recordColumns (the documented trajectory.csv header)
// and optional capabilities, each a struct declared in its verb's own header (inspection.hpp:
// kinematics, dynamics; modes.hpp; accuracy.hpp; baselines.hpp; control.hpp;
// identification.hpp). A kind provides one with `kind.provide(ModesCapability{...})`; a verb
// asks `kind.capability<ModesCapability>()` (nullptr: the kind does not have it). So a verb's
// types reach only the translation units of that verb and of the kinds that offer it.
//
// Adding a kind: its folders (dynamics/<model>/, planning/robots/<kind>/, tests/robots/<kind>/),
// a function returning its RobotKind, and one line in planning/robots/registered_kinds.cpp.
#include <any>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <stdexcept>
#include <vector>

#include "planning/nlp/formulation.hpp"
#include "planning/spec/document_tables.hpp"
#include "planning/spec/problem_spec.hpp"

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
  bool planar = false;            ///< moves in the x–y plane: 2-D drawings, [x, y] positions
  /// Pose6 indices a shorter pose argument of the inspection verbs fills, in order (the rest 0):
  /// e.g. {0, 1, 2, 3} lets a 4-dof robot take --pose x,y,z,alpha. Empty: 6 values only.
  std::vector<int> short_pose;
};

/// The readers of the document's sections that may hold a kind's own keys, each with the kind's
/// table (null: the section is absent).
struct SectionReaders {
  const schema::MapReader* limits = nullptr;
  const schema::MapReader* objective = nullptr;
  const schema::MapReader* simulation = nullptr;
};

struct RobotKind {
  std::string name;      ///< robot.type
  std::string summary;   ///< one line for listings and docs
  const schema::MapSchema* schema = nullptr;  ///< the robot section's keys ("type" included)
  std::function<std::shared_ptr<const RobotSpec>(const schema::MapReader&)> parse;
  ProblemRules rules;
  /// The keys the kind takes in each shared section (the defaults: every shared key).
  schema::SectionTables sections;
  /// Reads the kind's own keys of limits, objective and simulation (those its tables add to the
  /// shared ones) into spec.kind_sections, and may refine spec.objective.type. Optional: without it the
  /// kind has no keys of its own and spec.kind_sections is a plain KindSectionsSpec.
  std::function<void(const SectionReaders&, ProblemSpec&)> parseSections;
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
  /// The optional capabilities (see the top of this header); at most one of each type.
  std::vector<std::any> capabilities;

  /// Adds a capability; throws std::logic_error when the kind has one of that type already.
  template <class Capability>
  void provide(Capability capability) {
    if (this->capability<Capability>() != nullptr) {
      throw std::logic_error("robot kind " + name + ": capability '" + Capability::verb +
                             "' provided twice");
    }
    capabilities.emplace_back(std::move(capability));
  }
  /// The kind's capability of that type, or nullptr.
  template <class Capability>
  const Capability* capability() const {
    for (const std::any& c : capabilities) {
      if (const auto* found = std::any_cast<Capability>(&c)) return found;
    }
    return nullptr;
  }
};

}  // namespace flexplan
