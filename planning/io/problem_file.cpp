#include "planning/io/problem_file.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

#include <fmt/format.h>

#include "planning/kinds/robustness.hpp"
#include "planning/spec/schema.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/trajectory/bspline_trajectory.hpp"
#include "planning/solvers/solver_registry.hpp"

namespace flexplan {
namespace {

using namespace schema;

// ============================================================================================
// The document's tables. The robot section's table comes from its kind (robot_kind.hpp).
// ============================================================================================

const MapSchema* robotSchema(std::string_view type) {
  const RobotKind* kind = findRobotKind(type);
  return kind ? kind->schema : nullptr;
}

std::vector<const MapSchema*> allRobotSchemas() {
  std::vector<const MapSchema*> out;
  for (const RobotKind& kind : robotKinds()) out.push_back(kind.schema);
  return out;
}

const TypedSchema kRobot{&robotSchema, &allRobotSchemas};
const MapSchema kStart{{{"q"}, {"pose"}}};
const MapSchema kRobustness{{{"vary", true, Shape::FreeMap}, {"combine"}}};
const MapSchema kOptimizer{
    {{"name"}, {"seed"}, {"max_violation"}, {"kkt_tolerance"}, {"options", false, Shape::FreeMap}}};

/// Every key some kind takes in a shared section (first declaration wins for nested tables):
/// what --set may write and schemaKeyPaths() lists. Each kind reads the section with its own.
MapSchema unionTable(std::string_view section) {
  MapSchema out;
  for (const RobotKind& kind : robotKinds()) {
    for (const KeySpec& k : kind.sections.of(section).keys) {
      if (out.find(k.name) == nullptr) out.keys.push_back(k);
    }
  }
  return out;
}

/// The document's table. The shared sections' tables are the unions of the kinds' (known once
/// the registry is), so this is built on first use.
const MapSchema& rootTable() {
  static const MapSchema goal = unionTable("goal");
  static const MapSchema trajectory = unionTable("trajectory");
  static const MapSchema limits = unionTable("limits");
  static const MapSchema environment = unionTable("environment");
  static const MapSchema objective = unionTable("objective");
  static const MapSchema simulation = unionTable("simulation");
  static const MapSchema root{{{"name", true},
                               {"robot", true, Shape::Typed, nullptr, &kRobot},
                               {"start", true, Shape::Map, &kStart},
                               {"goal", false, Shape::Map, &goal},
                               {"trajectory", false, Shape::Map, &trajectory},
                               {"limits", false, Shape::Map, &limits},
                               {"environment", false, Shape::Map, &environment},
                               {"objective", false, Shape::Map, &objective},
                               {"simulation", false, Shape::Map, &simulation},
                               {"optimizer", false, Shape::Map, &kOptimizer},
                               {"initial_guess", false, Shape::FreeMap},
                               {"robustness", false, Shape::Map, &kRobustness}}};
  return root;
}

// Allowed values of the enumerated keys (also quoted in docs/problem-files.md). Which objectives
// and gradients a robot supports is its kind's (ProblemRules).
const std::vector<std::string_view> kTrajectoryForms{"quartic_quintic", "task_space", "path", "bspline"};
const std::vector<std::string_view> kObjectiveTypes{"peak_tip_deflection", "residual_vibration",
                                                    "rms_tip_deflection", "energy", "duration",
                                                    "path_length", "peak_torque", "pose_error"};
const std::vector<std::string_view> kGradients{"finite_difference", "sensitivity"};
const std::vector<std::string_view> kObjectiveForms{"auto", "direct", "epigraph"};
const std::vector<std::string_view> kElbows{"up", "down", "free"};
const std::vector<std::string_view> kObstacleShapes{"sphere", "box", "cylinder"};

bool contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

/// The key's value, when the kind's table takes the key (a key it does not take cannot be
/// present: the reader refused it).
std::optional<At> ifTaken(const MapReader& r, std::string_view key) {
  return r.lists(key) ? r.optional(key) : std::nullopt;
}

std::vector<std::string_view> views(const std::vector<std::string>& list) {
  return {list.begin(), list.end()};
}

/// "not available for robot.type X (available for: Y, Z)".
std::string notAvailable(const RobotKind& kind, const std::function<bool(const RobotKind&)>& has) {
  const std::string others = robotKindsWith(has);
  return "not available for robot.type " + kind.name +
         (others.empty() ? std::string() : " (available for: " + others + ")");
}

// ============================================================================================
// The robot section.
// ============================================================================================

const RobotKind& robotKindOf(const At& robot) {
  if (!robot.node.IsMap()) robot.expected("a mapping");
  for (const auto& kv : robot.node) {
    if (!kv.first.IsScalar() || kv.first.Scalar() != "type") continue;
    const At type(kv.second, joinPath(robot.path, "type"), robot.src);
    std::vector<std::string_view> names;
    for (const RobotKind& k : robotKinds()) names.push_back(k.name);
    if (!type.node.IsScalar() || !findRobotKind(type.node.Scalar())) {
      type.expected("a registered robot kind (" + joinChoices(names) + ")");
    }
    return *findRobotKind(type.node.Scalar());
  }
  failAt(*robot.src, robot.node.Mark(), joinPath(robot.path, "type"), "missing required key \"type\"");
}

// ============================================================================================
// The other sections.
// ============================================================================================

/// [x, y, heading] (planar) or [x, y, z, alpha, beta, gamma].
Pose6 pose6(const At& at) {
  const std::vector<double> v = numbers(at);
  Pose6 p = Pose6::Zero();
  if (v.size() == 3) {
    p << v[0], v[1], 0.0, v[2], 0.0, 0.0;
  } else if (v.size() == 6) {
    p << v[0], v[1], v[2], v[3], v[4], v[5];
  } else {
    at.fail("expected 3 entries (x, y, heading) or 6 (x, y, z, alpha, beta, gamma), got " +
            std::to_string(v.size()));
  }
  return p;
}

/// [x, y] (z = 0) or [x, y, z].
Eigen::Vector3d point(const At& at) {
  const std::vector<double> v = numbers(at);
  if (v.size() != 2 && v.size() != 3) {
    at.fail("expected 2 entries (x, y) or 3 (x, y, z), got " + std::to_string(v.size()));
  }
  return {v[0], v[1], v.size() == 3 ? v[2] : 0.0};
}

/// The goal form the section uses: "q", "position" or "pose" (one the kind accepts).
std::string goalForm(const MapReader& r, const RobotKind& kind) {
  std::vector<std::string> forms;
  for (const char* f : {"q", "position", "pose"}) {
    if (!r.has(f)) continue;
    if (!contains(kind.rules.goals, f)) {
      r.required(f).fail(std::string("a ") + f + " goal is " + notAvailable(kind, [&](const RobotKind& k) {
                           return contains(k.rules.goals, f);
                         }));
    }
    forms.push_back(f);
  }
  if (forms.size() > 1) r.at().fail("expected one of q, position or pose, got " + forms[0] + " and " + forms[1]);
  if (forms.empty() && kind.rules.goals.size() == 1) r.required(kind.rules.goals.front());
  if (forms.empty()) {
    r.at().fail("expected one of " + joinChoices(views(kind.rules.goals)) + " (the goal forms of robot.type " +
                kind.name + ")");
  }
  return forms.front();
}

GoalSpec parseGoal(const MapReader& r, int n, const RobotKind& kind) {
  const std::string form = goalForm(r, kind);
  GoalSpec goal;
  if (form != "position") r.refuse({"redundancy", "elbow"}, "only allowed with an endpoint goal (position)");
  if (form != "pose") r.refuse({"tolerance"}, "only allowed with a pose goal (pose)");
  if (form == "q") {
    goal.kind = GoalSpec::Kind::Joint;
    goal.q = jointVector(r.required("q"), n);
  } else if (form == "position") {
    goal.kind = GoalSpec::Kind::Cartesian;
    goal.position = point(r.required("position"));
    if (auto v = r.optional("redundancy")) goal.redundancy = numberOrFree(*v);
    if (auto v = r.optional("elbow")) {
      const std::string e = choice(*v, kElbows);
      goal.elbow = e == "up" ? GoalSpec::Elbow::Up : e == "down" ? GoalSpec::Elbow::Down : GoalSpec::Elbow::Free;
    }
  } else {
    goal.kind = GoalSpec::Kind::Pose;
    goal.pose = pose6(r.required("pose"));
    if (auto t = r.lists("tolerance") ? r.map("tolerance") : std::nullopt) {
      if (auto v = t->optional("position")) goal.position_tolerance = number(*v, Bound::Positive);
      if (auto v = t->optional("heading")) goal.heading_tolerance = number(*v, Bound::Positive);
    }
  }
  return goal;
}

// trajectory.degree and trajectory.control_points (form bspline only; via_points refused there:
// the spline's shape is its control points). The count's minimum depends on the degree, so
// both are checked together by the trajectory's own validate(), at the key that was given.
void parseBSplineShape(const MapReader& r, TrajectorySpec& t) {
  const std::optional<At> degree = ifTaken(r, "degree"), points = ifTaken(r, "control_points");
  if (t.form != "bspline") {
    for (const std::optional<At>& v : {degree, points}) {
      if (v) v->fail("only allowed with trajectory.form: bspline (form is " + t.form + ")");
    }
    return;
  }
  if (auto v = ifTaken(r, "via_points")) {
    v->fail("not allowed with trajectory.form: bspline (its shape is trajectory.control_points)");
  }
  t.via_points = 0;
  if (degree) t.degree = static_cast<int>(integer(*degree, BSplineTrajectory::kMinDegree, BSplineTrajectory::kMaxDegree));
  if (points) t.control_points = static_cast<int>(integer(*points, 1, 1000));
  try {
    BSplineTrajectoryOptions{t.degree, t.control_points}.validate();
  } catch (const std::invalid_argument& e) {
    // The key is named by fail(); drop the struct's own "BSplineTrajectoryOptions.field: ".
    const std::string what = e.what();
    const std::size_t colon = what.find(": ");
    (points ? *points : *degree).fail(colon == std::string::npos ? what : what.substr(colon + 2));
  }
}

TrajectorySpec parseTrajectory(const std::optional<MapReader>& r, const RobotKind& kind) {
  TrajectorySpec t;
  if (r) {
    if (auto v = r->optional("form")) {
      t.form = choice(*v, kTrajectoryForms);
      if (!contains(kind.rules.trajectory_forms, t.form)) {
        v->fail(t.form + " is " + notAvailable(kind, [&](const RobotKind& k) {
                  return contains(k.rules.trajectory_forms, t.form);
                }));
      }
    }
    parseBSplineShape(*r, t);
    if (auto v = ifTaken(*r, "via_points"); v && t.form != "bspline") t.via_points = static_cast<int>(integer(*v, 0, 1000));
  }
  const std::size_t segments = static_cast<std::size_t>(t.via_points) + 1;
  t.segment_durations.assign(segments, 1.0);  // default: 1 s per segment
  if (!r) return t;
  if (auto v = ifTaken(*r, "segment_durations")) {
    t.segment_durations = numbers(*v, Bound::Positive);
    requireSize(*v, segments, t.segment_durations.size(),
                t.form == "bspline" ? "the motion's duration T, form bspline" : "via_points + 1");
  }
  if (auto v = ifTaken(*r, "free_durations")) t.free_durations = boolean(*v);
  if (auto v = ifTaken(*r, "duration_bounds")) t.duration_bounds = interval(*v, Bound::Positive);
  return t;
}

JointLimits parseLimits(const MapReader& r, int n) {
  JointLimits limits;
  if (auto v = ifTaken(r, "q")) limits.q = jointIntervals(*v, n);
  if (auto v = ifTaken(r, "qd")) limits.qd = jointIntervals(*v, n);
  if (auto v = ifTaken(r, "qdd")) limits.qdd = jointIntervals(*v, n);
  if (auto v = r.optional("tau")) limits.tau = jointNumbers(*v, n, Bound::Positive);
  return limits;
}

ObstacleSpec::Shape obstacleShape(const MapReader& o, bool planar_center) {
  if (auto v = o.optional("shape")) {
    const std::string s = choice(*v, kObstacleShapes);
    return s == "sphere" ? ObstacleSpec::Shape::Sphere
           : s == "box"  ? ObstacleSpec::Shape::Box
                         : ObstacleSpec::Shape::Cylinder;
  }
  // Default: a circle [x, y] is a vertical cylinder, a point [x, y, z] a sphere.
  return planar_center ? ObstacleSpec::Shape::Cylinder : ObstacleSpec::Shape::Sphere;
}

ObstacleSpec parseObstacle(const MapReader& o) {
  ObstacleSpec obstacle;
  const At center = o.required("center");
  obstacle.center = point(center);
  obstacle.shape = obstacleShape(o, center.node.size() == 2);
  if (obstacle.shape == ObstacleSpec::Shape::Box) {
    o.refuse({"radius", "z_range"}, "not a key of a box (expected center and size)");
    const Eigen::Vector3d size = vector3(o.required("size"), "size along x, y, z");
    if (!(size.minCoeff() > 0.0)) o.required("size").fail("expected sizes > 0");
    obstacle.half_extents = 0.5 * size;
    return obstacle;
  }
  o.refuse({"size"}, std::string("not a key of a ") + toString(obstacle.shape) + " (expected center and radius)");
  obstacle.radius = number(o.required("radius"), Bound::Positive);
  if (auto v = o.optional("z_range")) {
    if (obstacle.shape != ObstacleSpec::Shape::Cylinder) v->fail("only allowed for a cylinder");
    obstacle.z_range = interval(*v);
  }
  return obstacle;
}

EnvironmentSpec parseEnvironment(const MapReader& r) {
  EnvironmentSpec env;
  for (const MapReader& o : r.list("obstacles")) env.obstacles.push_back(parseObstacle(o));
  if (auto v = ifTaken(r, "workspace")) {
    const std::vector<double> w = numbers(*v);
    requireSize(*v, 4, w.size(), "[xmin, xmax, ymin, ymax]");
    if (!(w[0] < w[1]) || !(w[2] < w[3])) {
      v->fail("expected xmin < xmax and ymin < ymax, got [" + formatNumber(w[0]) + ", " +
              formatNumber(w[1]) + ", " + formatNumber(w[2]) + ", " + formatNumber(w[3]) + "]");
    }
    env.workspace = std::array<double, 4>{w[0], w[1], w[2], w[3]};
  }
  if (auto v = r.optional("clearance")) env.clearance = number(*v, Bound::NonNegative);
  if (auto v = r.optional("robot_radius")) env.robot_radius = number(*v, Bound::Positive);
  return env;
}

/// An objective type of the kind's (objective.type, objective.terms[].type).
std::string objectiveType(const At& v, const RobotKind& kind) {
  std::string type = choice(v, kObjectiveTypes);
  if (!contains(kind.rules.objectives, type)) {
    v.fail("\"" + type + "\" is not available for robot.type " + kind.name + " (expected one of " +
           joinChoices(views(kind.rules.objectives)) + ")");
  }
  return type;
}

ObjectiveSpec parseObjective(const MapReader& r, const RobotKind& kind) {
  ObjectiveSpec o;
  o.type = kind.rules.objectives.front();
  if (auto v = r.optional("type")) o.type = objectiveType(*v, kind);
  if (auto v = ifTaken(r, "scale")) o.scale = number(*v, Bound::Positive);
  if (auto v = r.optional("form")) o.form = choice(*v, kObjectiveForms);
  return o;
}

SimulationSpec parseSimulation(const MapReader& r, const RobotKind& kind) {
  SimulationSpec s;
  if (auto v = r.optional("rtol")) s.rtol = number(*v, Bound::Positive);
  if (auto v = r.optional("atol")) s.atol = number(*v, Bound::Positive);
  if (auto v = r.optional("max_steps")) s.max_steps = integer(*v, 1);
  if (auto v = r.optional("output_dt")) s.output_dt = number(*v, Bound::Positive);
  if (auto v = r.optional("constraint_dt")) s.constraint_dt = number(*v, Bound::Positive);
  if (auto v = r.optional("gradient")) {
    s.gradient = choice(*v, kGradients);
    if (!contains(kind.rules.gradients, s.gradient)) {
      v->fail(s.gradient + " is not available for robot.type " + kind.name + " (expected " +
              joinChoices(views(kind.rules.gradients)) + ")");
    }
  }
  return s;
}

/// A name some registered back-end accepts ("ipopt", "nlopt:<ALGORITHM>", ...); the back-end
/// checks the algorithm itself.
std::string optimizerName(const At& at) {
  const std::string name = at.node.IsScalar() ? at.node.Scalar() : "";
  std::string patterns;
  for (const SolverBackend& b : solverBackends()) {
    if (b.matches(name)) return name;
    patterns += (patterns.empty() ? "" : " | ") + b.pattern;
  }
  at.expected(patterns);
  return name;
}

SolverSpec parseOptimizer(const MapReader& r, std::map<std::string, KeyOrigin>& origins) {
  SolverSpec s;
  if (auto v = r.optional("name")) {
    s.name = optimizerName(*v);
    origins[v->path] = originOf(*v->src, v->node.Mark(), v->path);
  }
  if (auto v = r.optional("seed")) s.seed = static_cast<unsigned long>(integer(*v, 0));
  if (auto v = r.optional("max_violation")) s.max_violation = number(*v, Bound::Positive);
  if (auto v = r.optional("kkt_tolerance")) s.kkt_tolerance = number(*v, Bound::Positive);
  for (const auto& [key, value] : r.freeMap("options")) {
    s.options[key] = optionValue(value);
    origins[value.path] = originOf(*value.src, value.node.Mark(), value.path);
  }
  return s;
}

/// The node at a dotted document path ("objective.window"), if present and not null.
std::optional<At> nodeAt(const At& root, const std::string& path) {
  YAML::Node node;
  node.reset(root.node);
  std::size_t begin = 0;
  while (begin <= path.size()) {
    const std::size_t end = std::min(path.find('.', begin), path.size());
    const std::string key = path.substr(begin, end - begin);
    if (!node.IsMap()) return std::nullopt;
    YAML::Node next;
    bool found = false;
    for (const auto& kv : node) {
      if (kv.first.IsScalar() && kv.first.Scalar() == key) {
        next.reset(kv.second);
        found = true;
      }
    }
    if (!found || next.IsNull()) return std::nullopt;
    node.reset(next);
    begin = end + 1;
  }
  return At(node, path, root.src);
}

/// A shared section read with the kind's table. A key that only other kinds take is refused
/// naming them (a key no kind takes: the reader's own "unknown key").
std::optional<MapReader> sectionReader(const MapReader& root, std::string_view section, const RobotKind& kind) {
  const std::optional<At> at = root.optional(section);
  if (!at) return std::nullopt;
  const MapSchema& table = kind.sections.of(section);
  if (at->node.IsMap()) {
    for (const auto& kv : at->node) {
      if (!kv.first.IsScalar() || table.find(kv.first.Scalar()) != nullptr) continue;
      const std::string key = kv.first.Scalar();
      const auto takes = [&](const RobotKind& k) { return k.sections.of(section).find(key) != nullptr; };
      if (robotKindsWith(takes).empty()) continue;
      At(kv.first, joinPath(at->path, key), at->src).fail(notAvailable(kind, takes));
    }
  }
  return MapReader(*at, table);
}

/// The kind's own keys of limits, objective and simulation (a plain KindSectionsSpec when it has none).
void parseKindSections(const std::optional<MapReader>& limits, const std::optional<MapReader>& objective,
                       const std::optional<MapReader>& simulation, const RobotKind& kind, ProblemSpec& spec) {
  if (!kind.parseSections) {
    spec.kind_sections = std::make_shared<const KindSectionsSpec>();
    return;
  }
  const auto pointer = [](const std::optional<MapReader>& r) { return r ? &*r : nullptr; };
  kind.parseSections({pointer(limits), pointer(objective), pointer(simulation)}, spec);
}

void parseStart(const MapReader& start, const RobotKind& kind, int n, ProblemSpec& spec) {
  spec.start_q = Eigen::VectorXd::Zero(n);
  if (kind.rules.start_q_required) {
    spec.start_q = jointVector(start.required("q"), n);
  } else if (auto v = start.optional("q")) {
    spec.start_q = jointVector(*v, n);
  }
  if (auto v = start.optional("pose")) {
    if (!kind.rules.start_pose) {
      v->fail(notAvailable(kind, [](const RobotKind& k) { return k.rules.start_pose; }));
    }
    spec.start_pose = pose6(*v);
  }
}

/// The kind's cross-section checks: "key.path: message" becomes an error at that key.
void validateWithKind(const At& root, const RobotKind& kind, const ProblemSpec& spec) {
  if (!kind.validate) return;
  try {
    kind.validate(spec);
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    const std::size_t colon = message.find(": ");
    const std::string path = colon == std::string::npos ? "" : message.substr(0, colon);
    const std::optional<At> at = path.empty() ? std::nullopt : nodeAt(root, path);
    if (at) at->fail(message.substr(colon + 2));
    failAt(*root.src, root.node.Mark(), path, colon == std::string::npos ? message : message.substr(colon + 2));
  }
}

/// Variants a robust problem evaluates at every point: each costs a full evaluation.
constexpr std::size_t kMaxVariants = 64;

RobustnessSpec parseRobustness(const MapReader& r) {
  RobustnessSpec out;
  std::size_t variants = 1;
  for (const auto& [key, value] : r.freeMap("vary")) {
    if (key.rfind("robustness", 0) == 0 || key.rfind("name", 0) == 0) {
      value.fail("expected a numeric key of the problem, got \"" + key + "\"");
    }
    std::vector<double> values = numbers(value);
    if (values.empty()) value.expected("a non-empty list of numbers");
    variants *= values.size();
    if (variants > kMaxVariants) {
      value.fail(fmt::format("the grid has more than {} variants (each costs an evaluation per point)", kMaxVariants));
    }
    out.vary.emplace_back(key, std::move(values));
  }
  if (out.vary.empty()) r.required("vary").expected("at least one key: {key: [values], ...}");
  if (auto v = r.optional("combine")) out.combine = choice(*v, {"worst", "mean"});
  return out;
}

/// The name is the run folder below results/ (results/<name>/<optimizer>): a plain file name,
/// so that no name writes outside results/.
std::string runName(const At& at) {
  const std::string name = text(at);
  const bool path_part = name.find_first_of("/\\") != std::string::npos || name == "." || name == "..";
  const bool control = std::any_of(name.begin(), name.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f; });
  if (path_part || control) {
    at.fail("expected a plain name (the run folder results/<name>/...: no '/', '\\', control characters, "
            "'.' or '..'), got \"" + name + "\"");
  }
  return name;
}

/// Samples the simulation will store (trajectory table, objective and constraint grids): bounded
/// so that a typo (segment_durations: [1e9]) is refused here instead of exhausting the memory.
constexpr double kMaxSamples = 2e6;

void requireSampleBudget(const At& root, const ProblemSpec& spec) {
  const TrajectorySpec& t = spec.trajectory;
  double motion = 0.0;
  for (double d : t.segment_durations) motion += t.free_durations ? std::max(d, t.duration_bounds.second) : d;
  const double after = spec.kind_sections->timeAfterArrival();
  const std::string after_key = spec.kind_sections->timeAfterArrivalKey();
  const double simulated = motion + after;
  const double dt = std::min(spec.simulation.output_dt, spec.simulation.constraint_dt);
  const double samples = simulated / dt;
  if (samples <= kMaxSamples) return;
  const std::string detail = fmt::format(
      "{:.3g} s simulated (motion {:.3g} s + {:.3g} s after arrival) every {:.3g} s is {:.3g} samples; at most {:.3g} "
      "(shorten the motion or lengthen simulation.output_dt / constraint_dt)",
      simulated, motion, after, dt, samples, kMaxSamples);
  const std::string key = after > motion && !after_key.empty() ? after_key
                          : t.free_durations                   ? "trajectory.duration_bounds"
                                                               : "trajectory.segment_durations";
  if (auto at = nodeAt(root, key)) at->fail(detail);
  if (auto at = nodeAt(root, "simulation.output_dt")) at->fail(detail);
  failAt(*root.src, root.node.Mark(), key, detail);
}

ProblemSpec parseProblem(const At& root) {
  const MapReader r(root, rootTable());
  ProblemSpec spec;
  spec.name = runName(r.required("name"));
  const At robot = r.required("robot");
  const RobotKind& kind = robotKindOf(robot);
  spec.robot_type = kind.name;
  spec.robot = kind.parse(MapReader(robot, *kind.schema));
  const int n = spec.robot->joints();
  parseStart(*r.map("start"), kind, n, spec);
  if (auto g = sectionReader(r, "goal", kind)) spec.goal = parseGoal(*g, n, kind);
  spec.trajectory = parseTrajectory(sectionReader(r, "trajectory", kind), kind);
  const std::optional<MapReader> limits = sectionReader(r, "limits", kind);
  if (limits) spec.limits = parseLimits(*limits, n);
  if (auto e = sectionReader(r, "environment", kind)) {
    if (!kind.rules.environment) {
      e->at().fail(notAvailable(kind, [](const RobotKind& k) { return k.rules.environment; }));
    }
    spec.environment = parseEnvironment(*e);
  }
  spec.objective.type = kind.rules.objectives.front();
  const std::optional<MapReader> objective = sectionReader(r, "objective", kind);
  const std::optional<MapReader> simulation = sectionReader(r, "simulation", kind);
  if (objective) spec.objective = parseObjective(*objective, kind);
  if (simulation) spec.simulation = parseSimulation(*simulation, kind);
  parseKindSections(limits, objective, simulation, kind, spec);
  if (spec.simulation.gradient.empty()) spec.simulation.gradient = kind.rules.gradients.front();
  if (auto o = r.map("optimizer")) spec.optimizer = parseOptimizer(*o, spec.origins);
  for (const auto& [key, value] : r.freeMap("initial_guess")) {
    spec.initial_guess[key] = number(value);
  }
  if (auto robustness = r.map("robustness")) spec.robustness = parseRobustness(*robustness);
  requireSampleBudget(root, spec);
  validateWithKind(root, kind, spec);
  return spec;
}

// ============================================================================================
// Loading.
// ============================================================================================

/// Length of the UTF-8 sequence starting at text[i], 0 if it is not valid UTF-8 (overlong forms,
/// surrogates and code points above U+10FFFF included).
std::size_t utf8Length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xbf;  // allowed range of the second byte
  if (c >= 0xc2 && c <= 0xdf) n = 2;
  else if (c >= 0xe0 && c <= 0xef) n = 3, lo = c == 0xe0 ? 0xa0 : 0x80, hi = c == 0xed ? 0x9f : 0xbf;
  else if (c >= 0xf0 && c <= 0xf4) n = 4, lo = c == 0xf0 ? 0x90 : 0x80, hi = c == 0xf4 ? 0x8f : 0xbf;
  if (n == 0 || i + n > text.size() || byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (byte(i + k) < 0x80 || byte(i + k) > 0xbf) return 0;
  return n;
}

/// Problem files are UTF-8 (the run folder's JSON must be): anything else is refused at its line
/// and column here, instead of passing `check` and failing the JSON writer after the solve.
void requireUtf8(std::string_view text, const std::string& file) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8Length(text, i);
    if (n == 0) {
      throw ProblemFileError(file, line, column, "",
                             fmt::format("expected UTF-8 text, got the byte 0x{:02x} (save the file as UTF-8)",
                                         static_cast<unsigned char>(text[i])));
    }
    if (text[i] == '\n') line += 1, column = 0;
    column += 1;
    i += n;
  }
}

/// Refuses content after the first document: a second document would be ignored silently
/// (most likely two problems pasted into one file).
void refuseLaterDocuments(const std::string& yaml, const Source& src) {
  if (const auto later = laterDocument(yaml)) failAt(src, later->at, "", later->detail);
}

YAML::Node parseDocument(const std::string& yaml, const Source& src) {
  requireUtf8(yaml, src.file);
  YAML::Node document;
  try {
    document = YAML::Load(yaml);
    refuseLaterDocuments(yaml, src);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own message here is "bad file"; say what is wrong.
    failAt(src, e.mark, "", "invalid YAML: nested deeper than yaml-cpp's limit of " + std::to_string(e.depth()) +
                                " levels (a problem file needs fewer than 10)");
  } catch (const YAML::Exception& e) {
    failAt(src, e.mark, "", "invalid YAML: " + e.msg);
  }
  return document;
}

std::string emit(const YAML::Node& root) {
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ProblemFileError(path, 0, 0, "", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}


}  // namespace


ProblemFileError errorAtKey(const ProblemSpec& spec, const std::string& key_path,
                            const std::string& detail) {
  const auto it = spec.origins.find(key_path);
  if (it == spec.origins.end()) return ProblemFileError(spec.source, 0, 0, key_path, detail);
  const KeyOrigin& o = it->second;
  if (!o.override_text.empty())
    return ProblemFileError(o.file, 0, 0, key_path, detail + " (in " + o.file + " " + o.override_text + ")");
  return ProblemFileError(o.file, o.line, o.column, key_path, detail);
}

void validateOptimizer(const ProblemSpec& spec) {
  try {
    validateSolverSpec(spec.optimizer);
  } catch (const SolverOptionError& e) {
    throw errorAtKey(spec, e.option.empty() ? "optimizer.name" : "optimizer.options." + e.option, e.what());
  }
}

namespace {

/// robustness.vary's grid: each point is the document without its robustness section, with the
/// point's values applied as overrides that messages name "robustness.vary".
void buildVariants(const YAML::Node& root, const Source& src, ProblemSpec& spec) {
  RobustnessSpec& robustness = spec.robustness;
  std::vector<std::vector<double>> axes;
  for (const auto& [key, values] : robustness.vary) axes.push_back(values);
  for (const std::vector<double>& values : variantGrid(axes)) {
    YAML::Node copy = YAML::Clone(root);
    copy.remove("robustness");
    Source variant_src = src;
    for (std::size_t a = 0; a < values.size(); ++a) {
      const std::string& key = robustness.vary[a].first;
      const OverrideText given(fmt::format("{}={:.17g}", key, values[a]), "robustness.vary",
                               fmt::format("{}: {:g}", key, values[a]));
      variant_src.overrides.push_back({given.text, applyOverride(copy, given, rootTable()), given.option, given.typed});
    }
    auto variant = std::make_shared<ProblemSpec>(parseProblem(At(copy, "", &variant_src)));
    variant->source = spec.source;
    variant->resolved_yaml = emit(copy);
    robustness.variants.push_back(std::move(variant));
    robustness.variant_values.push_back(values);
  }
}

}  // namespace

ProblemSpec loadProblemText(const std::string& yaml, const std::string& source_name,
                            std::span<const OverrideText> overrides) {
  Source src{source_name, {}};
  YAML::Node root = parseDocument(yaml, src);
  if (!root.IsMap()) At(root, "", &src).expected("a mapping at the top level");
  for (const OverrideText& given : overrides) {
    requireUtf8(given.text, given.option);
    src.overrides.push_back({given.text, applyOverride(root, given, rootTable()), given.option, given.typed});
  }
  ProblemSpec spec = parseProblem(At(root, "", &src));
  spec.source = source_name;
  spec.resolved_yaml = emit(root);
  if (!spec.robustness.empty()) buildVariants(root, src, spec);
  return spec;
}

ProblemSpec loadProblemText(const std::string& yaml, const std::string& source_name,
                            const std::vector<std::string>& overrides) {
  return loadProblemText(yaml, source_name, setOverrides(overrides));
}

ProblemSpec loadProblemFile(const std::string& path, std::span<const OverrideText> overrides) {
  return loadProblemText(readFile(path), path, overrides);
}

ProblemSpec loadProblemFile(const std::string& path, const std::vector<std::string>& overrides) {
  return loadProblemFile(path, setOverrides(overrides));
}

std::vector<OverrideText> setOverrides(const std::vector<std::string>& texts) {
  std::vector<OverrideText> given;
  given.reserve(texts.size());
  for (const std::string& text : texts) given.emplace_back(text);
  return given;
}

std::string problemHash(const ProblemSpec& spec) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a 64 offset basis
  for (const unsigned char c : spec.resolved_yaml) {
    hash ^= c;
    hash *= 1099511628211ull;  // FNV-1a 64 prime
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

const char* toString(ObstacleSpec::Shape shape) {
  switch (shape) {
    case ObstacleSpec::Shape::Sphere:
      return "sphere";
    case ObstacleSpec::Shape::Box:
      return "box";
    default:
      return "cylinder";
  }
}

std::vector<std::string> schemaKeyPaths() {
  std::vector<std::string> paths;
  collectPaths(rootTable(), "", paths);
  return paths;
}

}  // namespace flexplan