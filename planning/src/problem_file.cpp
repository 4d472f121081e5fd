#include "flexplan/planning/problem_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

namespace flexplan {
namespace {

// ============================================================================================
// Where a value came from. Values set by --set carry marks into the override's own text, so
// positions in the file would be wrong for them: every error below an overridden path is
// reported against the override instead.
// ============================================================================================

struct Override {
  std::string text;  ///< as given: "robot.links[1].elements=6"
  std::string path;  ///< first node the override replaced or created: "robot.links[1].elements"
};

struct Source {
  std::string file;
  std::vector<Override> overrides;
};

/// True if `path` is `prefix` or lies below it ("a.b" is below "a", "a[0]" too; "ab" is not).
bool isWithin(const std::string& path, const std::string& prefix) {
  if (path.compare(0, prefix.size(), prefix) != 0) return false;
  return path.size() == prefix.size() || path[prefix.size()] == '.' || path[prefix.size()] == '[';
}

const Override* overrideFor(const Source& src, const std::string& path) {
  for (auto it = src.overrides.rbegin(); it != src.overrides.rend(); ++it) {
    if (isWithin(path, it->path)) return &*it;  // the last override touching the path wins
  }
  return nullptr;
}

[[noreturn]] void failOverride(const std::string& override_text, const std::string& path,
                               const std::string& detail) {
  throw ProblemFileError("--set", 0, 0, path, detail + " (in --set " + override_text + ")");
}

/// An override below `path` (e.g. section.area for a message about section): the position in
/// the file is still right, but the user should learn that an override took part.
const Override* overrideBelow(const Source& src, const std::string& path) {
  for (auto it = src.overrides.rbegin(); it != src.overrides.rend(); ++it) {
    if (!path.empty() && isWithin(it->path, path)) return &*it;
  }
  return nullptr;
}

[[noreturn]] void failAt(const Source& src, const YAML::Mark& mark, const std::string& path,
                         std::string detail) {
  if (const Override* o = overrideFor(src, path)) failOverride(o->text, path, detail);
  if (const Override* o = overrideBelow(src, path)) detail += " (after --set " + o->text + ")";
  if (mark.is_null()) throw ProblemFileError(src.file, 0, 0, path, detail);
  throw ProblemFileError(src.file, mark.line + 1, mark.column + 1, path, detail);
}

std::string joinPath(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string indexPath(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

/// What a node is, for "expected X, got Y" messages.
std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return "\"" + node.Scalar() + "\"";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Null:
      return "null";
    default:
      return "nothing";
  }
}

/// A node with the key path that leads to it. Handles to yaml-cpp nodes alias the tree, and
/// assigning one Node to another overwrites the target's data, so At is not assignable: that
/// mistake would silently corrupt the document.
struct At {
  YAML::Node node;
  std::string path;
  const Source* src;

  At(YAML::Node n, std::string p, const Source* s)
      : node(std::move(n)), path(std::move(p)), src(s) {}
  At(const At&) = default;
  At& operator=(const At&) = delete;

  [[noreturn]] void fail(const std::string& detail) const {
    failAt(*src, node.Mark(), path, detail);
  }
  [[noreturn]] void expected(const std::string& what) const {
    fail("expected " + what + ", got " + describe(node));
  }
};

// ============================================================================================
// Schema tables. The parser asks MapReader for keys by name and MapReader refuses names that
// are not in the table (a programming error), so the accepted keys, the unknown-key check,
// the override paths and schemaKeyPaths() all come from these tables and cannot drift apart.
// ============================================================================================

enum class Shape {
  Value,    ///< a scalar or a sequence of scalars, read by a value reader
  Map,      ///< a mapping described by `sub`
  MapList,  ///< a sequence of mappings described by `sub`
  FreeMap,  ///< a mapping with any keys (names checked elsewhere)
  Robot,    ///< a mapping whose schema depends on its `type` (kRobotTypes)
};

struct MapSchema;

struct KeySpec {
  std::string_view name;
  bool required = false;
  Shape shape = Shape::Value;
  const MapSchema* sub = nullptr;
};

struct MapSchema {
  std::vector<KeySpec> keys;

  const KeySpec* find(std::string_view name) const {
    for (const KeySpec& k : keys) {
      if (k.name == name) return &k;
    }
    return nullptr;
  }
  std::string names() const {
    std::string out;
    for (const KeySpec& k : keys) out += (out.empty() ? "" : ", ") + std::string(k.name);
    return out;
  }
};

// --- planar_flexible_chain
const MapSchema kDamping{{{"alpha"}, {"beta"}}};
const MapSchema kJoint{{{"hub_inertia", true}}};
// Either {in_plane, out_of_plane} or {area, second_moment}; parseSection enforces the pairing.
const MapSchema kSection{{{"in_plane"}, {"out_of_plane"}, {"area"}, {"second_moment"}}};
const MapSchema kLink{{{"length", true},
                       {"elements"},
                       {"youngs_modulus", true},
                       {"shear_modulus"},
                       {"density", true},
                       {"section", true, Shape::Map, &kSection},
                       {"tip_mass"},
                       {"tip_inertia"}}};
const MapSchema kPayload{{{"mass"}, {"inertia"}}};
const MapSchema kFlexibleChain{{{"type", true},
                                {"gravity"},
                                {"damping", false, Shape::Map, &kDamping},
                                {"joints", true, Shape::MapList, &kJoint},
                                {"links", true, Shape::MapList, &kLink},
                                {"payload", false, Shape::Map, &kPayload}}};

// --- differential_drive
const MapSchema kDiffDrive{{{"type", true},
                            {"body_mass", true},
                            {"body_radius", true},
                            {"wheel_mass", true},
                            {"wheel_radius", true},
                            {"wheel_separation", true},
                            {"viscous_friction"},
                            {"rolling_resistance"},
                            {"rolling_smoothing"},
                            {"decoupled"}}};

// --- the rest of the document
// start.q is required for arms, optional (default 0) for mobile robots; parseProblem decides.
const MapSchema kStart{{{"q"}, {"pose"}}};
const MapSchema kTolerance{{{"position"}, {"heading"}}};
// Arms: either {q} or {position, redundancy, elbow}; mobile robots: {pose, tolerance}.
// parseGoal enforces the pairing.
const MapSchema kGoal{{{"q"},
                       {"position"},
                       {"redundancy"},
                       {"elbow"},
                       {"pose"},
                       {"tolerance", false, Shape::Map, &kTolerance}}};
const MapSchema kObstacle{{{"center", true}, {"radius", true}}};
const MapSchema kEnvironment{{{"obstacles", false, Shape::MapList, &kObstacle},
                              {"workspace"},
                              {"clearance"},
                              {"robot_radius"}}};
const MapSchema kTrajectory{
    {{"form"}, {"via_points"}, {"segment_durations"}, {"free_durations"}, {"duration_bounds"}}};
const MapSchema kLimits{{{"q"}, {"qd"}, {"qdd"}, {"tau"}}};
const MapSchema kObjective{{{"type"}, {"window"}, {"settle_time"}, {"scale"}, {"form"}}};
const MapSchema kSensitivity{{{"method"}, {"rhs"}, {"error_control"}, {"rtol"}, {"atol"}}};
const MapSchema kSimulation{{{"rtol"},
                             {"atol"},
                             {"max_steps"},
                             {"output_dt"},
                             {"constraint_dt"},
                             {"gradient"},
                             {"max_order"},
                             {"sensitivity", false, Shape::Map, &kSensitivity}}};
const MapSchema kOptimizer{
    {{"name"}, {"seed"}, {"max_violation"}, {"options", false, Shape::FreeMap}}};
const MapSchema kRoot{{{"name", true},
                       {"robot", true, Shape::Robot},
                       {"start", true, Shape::Map, &kStart},
                       {"goal", false, Shape::Map, &kGoal},
                       {"trajectory", false, Shape::Map, &kTrajectory},
                       {"limits", false, Shape::Map, &kLimits},
                       {"environment", false, Shape::Map, &kEnvironment},
                       {"objective", false, Shape::Map, &kObjective},
                       {"simulation", false, Shape::Map, &kSimulation},
                       {"optimizer", false, Shape::Map, &kOptimizer},
                       {"initial_guess", false, Shape::FreeMap}}};

// Allowed values of the enumerated keys (also quoted in docs/problem-files.md).
const std::vector<std::string_view> kTrajectoryForms{"quartic_quintic"};
const std::vector<std::string_view> kObjectiveTypes{"peak_tip_deflection", "residual_vibration",
                                                    "rms_tip_deflection", "energy", "duration",
                                                    "path_length", "peak_torque"};
// The objectives each robot kind can evaluate (checked after the robot is known).
const std::vector<std::string_view> kArmObjectives{"peak_tip_deflection", "residual_vibration",
                                                   "rms_tip_deflection", "energy", "duration"};
const std::vector<std::string_view> kMobileObjectives{"energy", "duration", "path_length",
                                                      "peak_torque"};
const std::vector<std::string_view> kGradients{"finite_difference", "sensitivity"};
const std::vector<std::string_view> kObjectiveForms{"auto", "direct", "epigraph"};
const std::vector<std::string_view> kSensitivityMethods{"staggered", "simultaneous"};
const std::vector<std::string_view> kSensitivityRhs{"exact", "difference_quotient"};
const std::vector<std::string_view> kElbows{"up", "down", "free"};

// ============================================================================================
// Reading mappings against a schema.
// ============================================================================================

class MapReader {
 public:
  /// Checks that `at` is a mapping with scalar, unique, known keys and all required keys.
  MapReader(const At& at, const MapSchema& schema) : at_(at), schema_(&schema) {
    if (!at.node.IsMap()) at.expected("a mapping");
    for (const auto& kv : at.node) addEntry(kv.first, kv.second);
    for (const KeySpec& k : schema.keys) {
      if (k.required) required(k.name);
    }
  }

  const At& at() const { return at_; }

  /// True if the key is present with a non-null value.
  bool has(std::string_view key) const { return optional(key).has_value(); }

  /// The key's value; absent or null (`~`) means "use the default".
  std::optional<At> optional(std::string_view key) const {
    spec(key);
    for (const Entry& e : entries_) {
      if (e.name == key && !e.value.IsNull()) return At(e.value, joinPath(at_.path, key), at_.src);
    }
    return std::nullopt;
  }

  /// The key's value (null included, so that the value reader reports "got null").
  At required(std::string_view key) const {
    spec(key);
    for (const Entry& e : entries_) {
      if (e.name == key) return At(e.value, joinPath(at_.path, key), at_.src);
    }
    // yaml-cpp has no position for an absent key: point at the mapping that lacks it.
    failAt(*at_.src, at_.node.Mark(), joinPath(at_.path, key),
           "missing required key \"" + std::string(key) + "\"");
  }

  /// A nested mapping, with the schema the table gives for it. Required ones always have a value.
  std::optional<MapReader> map(std::string_view key) const {
    const KeySpec& k = spec(key, Shape::Map);
    if (k.required) return MapReader(required(key), *k.sub);  // null is an error, not "absent"
    if (auto v = optional(key)) return MapReader(*v, *k.sub);
    return std::nullopt;
  }

  /// A sequence of mappings, each with the schema the table gives for it.
  std::vector<MapReader> list(std::string_view key) const;

  /// A free-form mapping: (key, value) pairs in document order.
  std::vector<std::pair<std::string, At>> freeMap(std::string_view key) const;

 private:
  struct Entry {
    std::string name;
    YAML::Node value;
  };

  void addEntry(const YAML::Node& key, const YAML::Node& value) {
    At key_at(key, at_.path, at_.src);
    if (!key.IsScalar()) key_at.expected("a key name");
    const std::string& name = key.Scalar();
    key_at.path = joinPath(at_.path, name);
    if (!schema_->find(name)) {
      key_at.fail("unknown key \"" + name + "\" (allowed here: " + schema_->names() + ")");
    }
    for (const Entry& e : entries_) {
      if (e.name == name) key_at.fail("duplicate key \"" + name + "\"");
    }
    entries_.push_back({name, value});
  }

  const KeySpec& spec(std::string_view key) const {
    const KeySpec* k = schema_->find(key);
    if (!k)
      throw std::logic_error("problem file parser reads \"" + std::string(key) +
                             "\", which its schema table does not list");
    return *k;
  }
  const KeySpec& spec(std::string_view key, Shape shape) const {
    const KeySpec& k = spec(key);
    if (k.shape != shape)
      throw std::logic_error("problem file parser reads \"" + std::string(key) +
                             "\" with the wrong shape");
    return k;
  }

  At at_;
  const MapSchema* schema_;
  std::vector<Entry> entries_;
};

std::vector<At> sequence(const At& at, const std::string& what) {
  if (!at.node.IsSequence()) at.expected(what);
  std::vector<At> items;
  for (std::size_t i = 0; i < at.node.size(); ++i) {
    items.emplace_back(at.node[i], indexPath(at.path, i), at.src);
  }
  return items;
}

std::vector<MapReader> MapReader::list(std::string_view key) const {
  const KeySpec& k = spec(key, Shape::MapList);
  std::vector<MapReader> readers;
  const auto v = k.required ? std::optional<At>(required(key)) : optional(key);
  if (v) {
    for (const At& item : sequence(*v, "a sequence of mappings"))
      readers.emplace_back(item, *k.sub);
  }
  return readers;
}

std::vector<std::pair<std::string, At>> MapReader::freeMap(std::string_view key) const {
  spec(key, Shape::FreeMap);
  std::vector<std::pair<std::string, At>> out;
  const auto v = optional(key);
  if (!v) return out;
  if (!v->node.IsMap()) v->expected("a mapping");
  for (const auto& kv : v->node) {
    At key_at(kv.first, v->path, v->src);
    if (!kv.first.IsScalar()) key_at.expected("a key name");
    const std::string name = kv.first.Scalar();
    key_at.path = joinPath(v->path, name);
    for (const auto& seen : out) {
      if (seen.first == name) key_at.fail("duplicate key \"" + name + "\"");
    }
    out.emplace_back(name, At(kv.second, key_at.path, v->src));
  }
  return out;
}

// ============================================================================================
// Scalars. Parsed by hand (not yaml-cpp's as<T>) for precise messages and strict forms.
// ============================================================================================

/// Decimal or exponent notation only: "inf", "nan" and hex are not numbers here.
std::optional<double> parseReal(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const std::size_t first = !s.empty() && s.front() == '-' ? 1 : 0;
  if (s.size() <= first ||
      !(std::isdigit(static_cast<unsigned char>(s[first])) || s[first] == '.')) {
    return std::nullopt;
  }
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return value;
}

/// "pi", "-pi", "2*pi", "pi/2", "-3*pi/4": joint limits are naturally written this way.
std::optional<double> parsePiMultiple(std::string s) {
  std::erase(s, ' ');
  std::string_view v = s;
  double sign = 1.0;
  if (!v.empty() && (v.front() == '-' || v.front() == '+')) {
    sign = v.front() == '-' ? -1.0 : 1.0;
    v.remove_prefix(1);
  }
  const std::size_t at = v.find("pi");
  if (at == std::string_view::npos) return std::nullopt;
  double factor = 1.0;
  if (at > 0) {
    const auto coef = v[at - 1] == '*' ? parseReal(v.substr(0, at - 1)) : std::nullopt;
    if (!coef) return std::nullopt;
    factor = *coef;
  }
  std::string_view rest = v.substr(at + 2);
  if (!rest.empty()) {
    const auto div = rest.front() == '/' ? parseReal(rest.substr(1)) : std::nullopt;
    if (!div || *div == 0.0) return std::nullopt;
    factor /= *div;
  }
  return sign * factor * std::numbers::pi;
}

std::optional<long> parseInteger(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return value;
}

std::string formatNumber(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

enum class Bound { Any, NonNegative, Positive };

const char* boundText(Bound b) {
  switch (b) {
    case Bound::NonNegative:
      return " >= 0";
    case Bound::Positive:
      return " > 0";
    default:
      return "";
  }
}

bool satisfies(double x, Bound b) {
  if (b == Bound::Positive) return x > 0.0;
  if (b == Bound::NonNegative) return x >= 0.0;
  return true;
}

/// The node's value if it is a finite number or multiple of pi satisfying `bound`.
std::optional<double> scalarNumber(const At& at, Bound bound) {
  if (!at.node.IsScalar()) return std::nullopt;
  auto x = parseReal(at.node.Scalar());
  if (!x) x = parsePiMultiple(at.node.Scalar());
  if (!x || !std::isfinite(*x) || !satisfies(*x, bound)) return std::nullopt;
  return x;
}

double number(const At& at, Bound bound = Bound::Any) {
  const auto x = scalarNumber(at, bound);
  if (!x) at.expected(std::string("a number") + boundText(bound));
  return *x;
}

/// A number, or "free" (returned as empty) for a quantity the optimizer may choose.
std::optional<double> numberOrFree(const At& at) {
  if (at.node.IsScalar() && at.node.Scalar() == "free") return std::nullopt;
  const auto x = scalarNumber(at, Bound::Any);
  if (!x) at.expected("a number or free");
  return x;
}

long integer(const At& at, long min, long max = LONG_MAX) {
  const std::string what =
      max == LONG_MAX ? "an integer >= " + std::to_string(min)
                      : "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!at.node.IsScalar()) at.expected(what);
  const auto i = parseInteger(at.node.Scalar());
  if (!i || *i < min || *i > max) at.expected(what);
  return *i;
}

/// YAML 1.2 core booleans only: "yes"/"no" stay strings (Ipopt options use them as such).
std::optional<bool> parseBool(std::string_view s) {
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

bool boolean(const At& at) {
  const auto b = at.node.IsScalar() ? parseBool(at.node.Scalar()) : std::nullopt;
  if (!b) at.expected("true or false");
  return *b;
}

std::string text(const At& at) {
  if (!at.node.IsScalar() || at.node.Scalar().empty()) at.expected("a non-empty string");
  return at.node.Scalar();
}

std::string joinChoices(const std::vector<std::string_view>& choices) {
  std::string out;
  for (std::string_view c : choices) out += (out.empty() ? "" : " | ") + std::string(c);
  return out;
}

std::string choice(const At& at, const std::vector<std::string_view>& choices) {
  const std::string what = "one of " + joinChoices(choices);
  if (!at.node.IsScalar()) at.expected(what);
  const std::string& s = at.node.Scalar();
  if (std::find(choices.begin(), choices.end(), s) == choices.end()) at.expected(what);
  return s;
}

/// int -> long, float -> double, true/false -> bool, anything else (or quoted) -> string.
OptionValue optionValue(const At& at) {
  if (!at.node.IsScalar()) at.expected("a scalar (number, true/false or string)");
  const std::string& s = at.node.Scalar();
  if (at.node.Tag() == "!") return s;  // quoted in the file: the user asked for a string
  if (auto b = parseBool(s)) return *b;
  if (auto i = parseInteger(s)) return *i;
  if (auto x = parseReal(s)) return *x;
  return s;
}

// ============================================================================================
// Sequences.
// ============================================================================================

std::vector<double> numbers(const At& at, Bound bound = Bound::Any) {
  std::vector<double> out;
  for (const At& item : sequence(at, "a sequence of numbers")) out.push_back(number(item, bound));
  return out;
}

std::string entries(std::size_t n) { return std::to_string(n) + (n == 1 ? " entry" : " entries"); }

void requireSize(const At& at, std::size_t expected, std::size_t actual, const std::string& why) {
  if (expected != actual) {
    at.fail("expected " + entries(expected) + " (" + why + "), got " + std::to_string(actual));
  }
}

std::vector<double> jointNumbers(const At& at, int n, Bound bound = Bound::Any) {
  std::vector<double> out = numbers(at, bound);
  requireSize(at, static_cast<std::size_t>(n), out.size(), "one per joint");
  return out;
}

Eigen::VectorXd jointVector(const At& at, int n) {
  const std::vector<double> v = jointNumbers(at, n);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

Eigen::Vector2d vector2(const At& at) {
  const std::vector<double> v = numbers(at);
  requireSize(at, 2, v.size(), "x, y");
  return {v[0], v[1]};
}

/// [lo, hi] with lo < hi, both satisfying `bound`.
std::pair<double, double> interval(const At& at, Bound bound = Bound::Any) {
  const std::vector<double> v = numbers(at, bound);
  requireSize(at, 2, v.size(), "[lo, hi]");
  if (!(v[0] < v[1])) {
    at.fail("expected lo < hi, got [" + formatNumber(v[0]) + ", " + formatNumber(v[1]) + "]");
  }
  return {v[0], v[1]};
}

/// One [lo, hi] for every joint, or a list of n of them.
std::vector<std::pair<double, double>> jointIntervals(const At& at, int n) {
  const std::vector<At> items = sequence(at, "[lo, hi] or a list of [lo, hi] per joint");
  const bool per_joint = !items.empty() && items.front().node.IsSequence();
  if (!per_joint) return std::vector<std::pair<double, double>>(n, interval(at));
  if (items.size() != static_cast<std::size_t>(n)) {
    at.fail("expected " + std::to_string(n) + " [lo, hi] pairs (one per joint), got " +
            std::to_string(items.size()));
  }
  std::vector<std::pair<double, double>> out;
  for (const At& item : items) out.push_back(interval(item));
  return out;
}

// ============================================================================================
// Robot types. Adding one = a schema table, a parse function, a row in kRobotTypes and an
// alternative in RobotSpec.
// ============================================================================================

/// Splits FlexibleChainParams::validate()'s "flexible chain: links[1].length must ..." into
/// the field path and the rest.
std::pair<std::string, std::string> splitValidationMessage(std::string message) {
  const std::string prefix = "flexible chain: ";
  if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
  const std::size_t space = message.find(' ');
  if (space == std::string::npos) return {"", message};
  return {message.substr(0, space), message.substr(space + 1)};
}

/// One step of a field path: a key, or an index when index >= 0.
struct Segment {
  std::string key;
  long index = -1;
};

/// "links[1].elements" -> links, [1], elements. Only for the well-formed paths of validate().
std::vector<Segment> splitFieldPath(std::string_view path) {
  std::vector<Segment> out;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') {
      ++i;
    } else if (path[i] == '[') {
      const std::size_t close = std::min(path.find(']', i), path.size());
      out.push_back({"", parseInteger(path.substr(i + 1, close - i - 1)).value_or(-1)});
      i = close + 1;
    } else {
      const std::size_t end = std::min(path.find_first_of(".[", i), path.size());
      out.push_back({std::string(path.substr(i, end - i))});
      i = end;
    }
  }
  return out;
}

YAML::Node childOf(const YAML::Node& node, const Segment& s) {
  if (s.index >= 0) {
    const bool inside = node.IsSequence() && static_cast<std::size_t>(s.index) < node.size();
    return inside ? node[static_cast<std::size_t>(s.index)] : YAML::Node(YAML::NodeType::Undefined);
  }
  if (node.IsMap()) {
    for (const auto& kv : node) {
      if (kv.first.IsScalar() && kv.first.Scalar() == s.key) return kv.second;
    }
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

/// The deepest node of `field` ("links[1].elements") that exists below `at`: the best position
/// for a message about a field that may not appear literally (area comes from section).
YAML::Mark deepestMark(const At& at, const std::string& field) {
  YAML::Node node;
  node.reset(at.node);
  for (const Segment& s : splitFieldPath(field)) {
    const YAML::Node next = childOf(node, s);
    if (!next.IsDefined() || next.IsNull()) break;
    node.reset(next);
  }
  return node.Mark();
}

void validateChain(const FlexibleChainParams& chain, const At& robot) {
  try {
    chain.validate();
  } catch (const std::invalid_argument& e) {
    const auto [field, detail] = splitValidationMessage(e.what());
    failAt(*robot.src, deepestMark(robot, field), joinPath(robot.path, field), detail);
  }
}

void parseSection(const MapReader& r, FlexibleLinkParams& link) {
  const bool rectangle = r.has("in_plane") || r.has("out_of_plane");
  const bool explicit_values = r.has("area") || r.has("second_moment");
  if (rectangle == explicit_values) {
    r.at().fail(std::string(rectangle ? "mixes the two forms: " : "expected ") +
                "either {in_plane, out_of_plane} (a rectangle, m) or {area, second_moment}");
  }
  if (rectangle) {
    link.setRectangle(number(r.required("in_plane"), Bound::Positive),
                      number(r.required("out_of_plane"), Bound::Positive));
  } else {
    link.area = number(r.required("area"), Bound::Positive);
    link.second_moment = number(r.required("second_moment"), Bound::Positive);
  }
}

FlexibleLinkParams parseLink(const MapReader& r) {
  FlexibleLinkParams link;
  link.length = number(r.required("length"), Bound::Positive);
  // Only the lower bound here, so the message reads ">= 1"; validate() has the upper one.
  if (auto v = r.optional("elements")) {
    link.elements = static_cast<int>(std::min<long>(integer(*v, 1), INT_MAX));
  }
  link.youngs_modulus = number(r.required("youngs_modulus"), Bound::Positive);
  if (auto v = r.optional("shear_modulus")) link.shear_modulus = number(*v, Bound::NonNegative);
  link.density = number(r.required("density"), Bound::Positive);
  parseSection(*r.map("section"), link);
  if (auto v = r.optional("tip_mass")) link.tip_mass = number(*v, Bound::NonNegative);
  if (auto v = r.optional("tip_inertia")) link.tip_inertia = number(*v, Bound::NonNegative);
  return link;
}

RobotSpec parseFlexibleChain(const MapReader& r) {
  FlexibleChainParams chain;
  if (auto v = r.optional("gravity")) chain.gravity = vector2(*v);
  if (auto d = r.map("damping")) {
    if (auto v = d->optional("alpha")) chain.damping_alpha = number(*v, Bound::NonNegative);
    if (auto v = d->optional("beta")) chain.damping_beta = number(*v, Bound::NonNegative);
  }
  for (const MapReader& link : r.list("links")) chain.links.push_back(parseLink(link));
  if (chain.links.empty()) r.required("links").fail("expected at least 1 link, got 0");
  const std::vector<MapReader> joints = r.list("joints");
  requireSize(r.required("joints"), chain.links.size(), joints.size(), "one per link");
  for (const MapReader& joint : joints) {
    chain.hub_inertia.push_back(number(joint.required("hub_inertia"), Bound::NonNegative));
  }
  if (auto p = r.map("payload")) {
    if (auto v = p->optional("mass")) chain.payload_mass = number(*v, Bound::NonNegative);
    if (auto v = p->optional("inertia")) chain.payload_inertia = number(*v, Bound::NonNegative);
  }
  validateChain(chain, r.at());
  return chain;
}

RobotSpec parseDiffDrive(const MapReader& r) {
  DiffDriveRobotSpec robot;
  DiffDriveParams& p = robot.params;
  p.body_mass = number(r.required("body_mass"), Bound::Positive);
  p.body_radius = number(r.required("body_radius"), Bound::NonNegative);
  p.wheel_mass = number(r.required("wheel_mass"), Bound::NonNegative);
  p.wheel_radius = number(r.required("wheel_radius"), Bound::Positive);
  p.wheel_separation = number(r.required("wheel_separation"), Bound::Positive);
  if (auto v = r.optional("viscous_friction")) p.viscous_friction = number(*v, Bound::NonNegative);
  if (auto v = r.optional("rolling_resistance")) p.rolling_resistance = number(*v, Bound::NonNegative);
  if (auto v = r.optional("rolling_smoothing")) p.rolling_smoothing = number(*v, Bound::NonNegative);
  if (auto v = r.optional("decoupled")) p.decoupled = boolean(*v);
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    std::string detail = e.what();
    const std::string prefix = "diff drive: ";
    if (detail.rfind(prefix, 0) == 0) detail.erase(0, prefix.size());
    r.at().fail(detail);
  }
  return robot;
}

struct RobotType {
  std::string_view name;
  const MapSchema* schema;
  RobotSpec (*parse)(const MapReader&);
};

const std::vector<RobotType> kRobotTypes{
    {"planar_flexible_chain", &kFlexibleChain, &parseFlexibleChain},
    {"differential_drive", &kDiffDrive, &parseDiffDrive},
};

const RobotType* findRobotType(std::string_view name) {
  for (const RobotType& t : kRobotTypes) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

/// The robot's type, read before its schema is known (the schema depends on it).
const RobotType& robotTypeOf(const At& robot) {
  if (!robot.node.IsMap()) robot.expected("a mapping");
  for (const auto& kv : robot.node) {
    if (!kv.first.IsScalar() || kv.first.Scalar() != "type") continue;
    const At type(kv.second, joinPath(robot.path, "type"), robot.src);
    std::vector<std::string_view> names;
    for (const RobotType& t : kRobotTypes) names.push_back(t.name);
    return *findRobotType(choice(type, names));
  }
  failAt(*robot.src, robot.node.Mark(), joinPath(robot.path, "type"),
         "missing required key \"type\"");
}

RobotSpec parseRobot(const At& robot) {
  const RobotType& type = robotTypeOf(robot);
  return type.parse(MapReader(robot, *type.schema));
}

int jointCount(const RobotSpec& robot) {
  return std::visit([](const auto& params) { return params.joints(); }, robot);
}

// ============================================================================================
// The other sections.
// ============================================================================================

bool isMobile(const RobotSpec& robot) { return std::holds_alternative<DiffDriveRobotSpec>(robot); }

/// [x, y, heading].
Eigen::Vector3d pose3(const At& at) {
  const std::vector<double> v = numbers(at);
  requireSize(at, 3, v.size(), "x, y, heading");
  return {v[0], v[1], v[2]};
}

GoalSpec parseMobileGoal(const MapReader& r) {
  for (std::string_view key : {"q", "position", "redundancy", "elbow"}) {
    if (auto v = r.optional(key)) {
      v->fail("not allowed for a mobile robot (its goal is a pose: {pose: [x, y, heading]})");
    }
  }
  GoalSpec goal;
  goal.kind = GoalSpec::Kind::Pose;
  goal.pose = pose3(r.required("pose"));
  if (auto t = r.map("tolerance")) {
    if (auto v = t->optional("position")) goal.position_tolerance = number(*v, Bound::Positive);
    if (auto v = t->optional("heading")) goal.heading_tolerance = number(*v, Bound::Positive);
  }
  return goal;
}

GoalSpec parseGoal(const MapReader& r, int n) {
  GoalSpec goal;
  for (std::string_view key : {"pose", "tolerance"}) {
    if (auto v = r.optional(key)) {
      v->fail("only allowed for a mobile robot (robot.type differential_drive)");
    }
  }
  const bool joint = r.has("q");
  if (joint == r.has("position")) {
    r.at().fail(joint ? "expected either q or position, got both"
                      : "expected q (joint goal) or position (endpoint goal)");
  }
  if (joint) {
    for (std::string_view key : {"redundancy", "elbow"}) {
      if (auto v = r.optional(key)) v->fail("only allowed with an endpoint goal (position)");
    }
    goal.kind = GoalSpec::Kind::Joint;
    goal.q = jointVector(r.required("q"), n);
    return goal;
  }
  goal.kind = GoalSpec::Kind::Cartesian;
  goal.position = vector2(r.required("position"));
  if (auto v = r.optional("redundancy")) goal.redundancy = numberOrFree(*v);
  if (auto v = r.optional("elbow")) {
    const std::string e = choice(*v, kElbows);
    goal.elbow = e == "up"     ? GoalSpec::Elbow::Up
                 : e == "down" ? GoalSpec::Elbow::Down
                               : GoalSpec::Elbow::Free;
  }
  return goal;
}

TrajectorySpec parseTrajectory(const std::optional<MapReader>& r) {
  TrajectorySpec t;
  if (r) {
    if (auto v = r->optional("form")) t.form = choice(*v, kTrajectoryForms);
    if (auto v = r->optional("via_points")) t.via_points = static_cast<int>(integer(*v, 0, 1000));
  }
  const std::size_t segments = static_cast<std::size_t>(t.via_points) + 1;
  t.segment_durations.assign(segments, 1.0);  // default: 1 s per segment
  if (!r) return t;
  if (auto v = r->optional("segment_durations")) {
    t.segment_durations = numbers(*v, Bound::Positive);
    requireSize(*v, segments, t.segment_durations.size(), "via_points + 1");
  }
  if (auto v = r->optional("free_durations")) t.free_durations = boolean(*v);
  if (auto v = r->optional("duration_bounds")) t.duration_bounds = interval(*v, Bound::Positive);
  return t;
}

JointLimits parseLimits(const MapReader& r, int n) {
  JointLimits limits;
  if (auto v = r.optional("q")) limits.q = jointIntervals(*v, n);
  if (auto v = r.optional("qd")) limits.qd = jointIntervals(*v, n);
  if (auto v = r.optional("qdd")) limits.qdd = jointIntervals(*v, n);
  if (auto v = r.optional("tau")) limits.tau = jointNumbers(*v, n, Bound::Positive);
  return limits;
}

EnvironmentSpec parseEnvironment(const MapReader& r) {
  EnvironmentSpec env;
  for (const MapReader& o : r.list("obstacles")) {
    env.obstacles.push_back(
        {vector2(o.required("center")), number(o.required("radius"), Bound::Positive)});
  }
  if (auto v = r.optional("workspace")) {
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

ObjectiveSpec parseObjective(const MapReader& r) {
  ObjectiveSpec o;
  if (auto v = r.optional("type")) o.type = choice(*v, kObjectiveTypes);
  if (auto v = r.optional("window")) o.window = interval(*v, Bound::NonNegative);
  if (auto v = r.optional("settle_time")) o.settle_time = number(*v, Bound::NonNegative);
  if (auto v = r.optional("scale")) o.scale = number(*v, Bound::Positive);
  if (auto v = r.optional("form")) o.form = choice(*v, kObjectiveForms);
  return o;
}

SimulationSpec parseSimulation(const MapReader& r) {
  SimulationSpec s;
  if (auto v = r.optional("rtol")) s.rtol = number(*v, Bound::Positive);
  if (auto v = r.optional("atol")) s.atol = number(*v, Bound::Positive);
  if (auto v = r.optional("max_steps")) s.max_steps = integer(*v, 1);
  if (auto v = r.optional("output_dt")) s.output_dt = number(*v, Bound::Positive);
  if (auto v = r.optional("constraint_dt")) s.constraint_dt = number(*v, Bound::Positive);
  if (auto v = r.optional("gradient")) s.gradient = choice(*v, kGradients);
  if (auto v = r.optional("max_order")) s.max_order = static_cast<int>(integer(*v, 1, 5));
  if (auto m = r.map("sensitivity")) {
    if (auto v = m->optional("method")) s.sensitivity.method = choice(*v, kSensitivityMethods);
    if (auto v = m->optional("rhs")) s.sensitivity.rhs = choice(*v, kSensitivityRhs);
    if (auto v = m->optional("error_control")) s.sensitivity.error_control = boolean(*v);
    if (auto v = m->optional("rtol")) s.sensitivity.rtol = number(*v, Bound::NonNegative);
    if (auto v = m->optional("atol")) s.sensitivity.atol = number(*v, Bound::NonNegative);
  }
  return s;
}

/// "ipopt", "ga" or "nlopt:<ALGORITHM>"; the back-end checks the algorithm itself.
std::string optimizerName(const At& at) {
  const std::string name = at.node.IsScalar() ? at.node.Scalar() : "";
  const bool nlopt = name.rfind("nlopt:", 0) == 0 && name.size() > 6;
  if (name != "ipopt" && name != "ga" && !nlopt) at.expected("ipopt | ga | nlopt:<ALGORITHM>");
  return name;
}

SolverSpec parseOptimizer(const MapReader& r) {
  SolverSpec s;
  if (auto v = r.optional("name")) s.name = optimizerName(*v);
  if (auto v = r.optional("seed")) s.seed = static_cast<unsigned long>(integer(*v, 0));
  if (auto v = r.optional("max_violation")) s.max_violation = number(*v, Bound::Positive);
  for (const auto& [key, value] : r.freeMap("options")) s.options[key] = optionValue(value);
  return s;
}

ProblemSpec parseProblem(const At& root) {
  const MapReader r(root, kRoot);
  ProblemSpec spec;
  spec.name = text(r.required("name"));
  spec.robot = parseRobot(r.required("robot"));
  const int n = jointCount(spec.robot);
  const bool mobile = isMobile(spec.robot);
  const MapReader start = *r.map("start");
  if (mobile) {
    spec.start_q = Eigen::VectorXd::Zero(n);
    if (auto v = start.optional("q")) spec.start_q = jointVector(*v, n);
    if (auto v = start.optional("pose")) spec.start_pose = pose3(*v);
  } else {
    spec.start_q = jointVector(start.required("q"), n);
    if (auto v = start.optional("pose")) {
      v->fail("only allowed for a mobile robot (robot.type differential_drive)");
    }
  }
  if (auto g = r.map("goal")) spec.goal = mobile ? parseMobileGoal(*g) : parseGoal(*g, n);
  spec.trajectory = parseTrajectory(r.map("trajectory"));
  if (auto l = r.map("limits")) spec.limits = parseLimits(*l, n);
  if (auto e = r.map("environment")) {
    if (!mobile) e->at().fail("only allowed for a mobile robot (robot.type differential_drive)");
    spec.environment = parseEnvironment(*e);
  }
  if (mobile) spec.objective.type = "energy";  // the mobile default; peak_tip_deflection needs an arm
  if (auto o = r.map("objective")) {
    const std::string mobile_default = spec.objective.type;
    spec.objective = parseObjective(*o);
    if (mobile) {
      if (!o->has("type")) spec.objective.type = mobile_default;
      for (std::string_view key : {"window", "settle_time"}) {
        if (auto v = o->optional(key)) v->fail("only allowed for an arm (robot.type planar_flexible_chain)");
      }
      if (spec.objective.form == "epigraph") {
        o->required("form").fail("epigraph is only available for an arm's peak objectives (expected auto or direct)");
      }
    } else if (auto v = o->optional("scale")) {
      v->fail("only allowed for a mobile robot (robot.type differential_drive) so far");
    }
    const auto& allowed = mobile ? kMobileObjectives : kArmObjectives;
    if (std::find(allowed.begin(), allowed.end(), spec.objective.type) == allowed.end()) {
      o->required("type").fail("\"" + spec.objective.type + "\" is not available for robot.type " +
                               (mobile ? "differential_drive" : "planar_flexible_chain") +
                               " (expected one of " + joinChoices(allowed) + ")");
    }
  }
  if (auto s = r.map("simulation")) {
    spec.simulation = parseSimulation(*s);
    if (mobile && spec.simulation.gradient == "sensitivity") {
      s->required("gradient").fail(
          "sensitivity is not available for robot.type differential_drive yet (expected finite_difference)");
    }
    if (mobile) {
      for (std::string_view key : {"sensitivity", "max_order"}) {
        if (auto v = s->optional(key)) v->fail("only allowed for an arm (robot.type planar_flexible_chain) so far");
      }
    }
  }
  if (spec.simulation.gradient.empty()) spec.simulation.gradient = mobile ? "finite_difference" : "sensitivity";
  if (auto o = r.map("optimizer")) spec.optimizer = parseOptimizer(*o);
  for (const auto& [key, value] : r.freeMap("initial_guess")) {
    spec.initial_guess[key] = number(value);
  }
  return spec;
}

// ============================================================================================
// --set overrides: walk the path through the document, guided by the schema so that new keys
// can be added where the schema allows them and typos are caught with the override named.
// ============================================================================================

/// What the walk knows about the node it stands on.
struct Place {
  Shape shape = Shape::Map;
  const MapSchema* schema = nullptr;  ///< Map / MapList element; null when unknown
};

class OverrideWalk {
 public:
  OverrideWalk(YAML::Node root, std::string text) : text_(std::move(text)) { node_.reset(root); }

  /// Applies "path=value"; returns the path of the first node replaced or created.
  std::string apply() {
    const std::size_t eq = text_.find('=');
    if (eq == std::string::npos) fail(text_, "expected key.path=value");
    rest_ = std::string_view(text_).substr(0, eq);
    const YAML::Node value = parseValue(text_.substr(eq + 1));
    if (rest_.empty()) fail("", "empty key path");
    while (true) {
      const bool last = isLastSegment();
      if (rest_.front() == '[') {
        if (indexStep(value, last)) break;
      } else if (keyStep(value, last)) {
        break;
      }
    }
    return origin_;
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& detail) const {
    failOverride(text_, path, detail);
  }

  YAML::Node parseValue(const std::string& value) const {
    try {
      return YAML::Load(value);
    } catch (const YAML::Exception& e) {
      fail(std::string(rest_), "value is not valid YAML: " + e.msg);
    }
  }

  /// The current segment ends the path when nothing but its own text follows.
  bool isLastSegment() const {
    if (rest_.front() == '[') return rest_.find(']') + 1 == rest_.size();
    if (place_.shape == Shape::FreeMap) return true;  // free keys may contain dots
    return rest_.find_first_of(".[") == std::string_view::npos;
  }

  /// Consumes a segment and the '.' after it; "a..b", "a.", "a[0]b" are malformed.
  void advance(std::size_t consumed) {
    rest_.remove_prefix(consumed);
    if (!rest_.empty() && rest_.front() != '.' && rest_.front() != '[') {
      fail(path_, "malformed key path");
    }
    if (!rest_.empty() && rest_.front() == '.') {
      rest_.remove_prefix(1);
      if (rest_.empty() || rest_.front() == '.' || rest_.front() == '[') {
        fail(path_, "malformed key path");
      }
    }
  }

  const MapSchema* schemaOf(const KeySpec& k, const YAML::Node& child) const {
    if (k.shape != Shape::Robot) return k.sub;
    if (!child.IsMap()) return nullptr;
    for (const auto& kv : child) {
      if (kv.first.IsScalar() && kv.first.Scalar() == "type" && kv.second.IsScalar()) {
        const RobotType* t = findRobotType(kv.second.Scalar());
        return t ? t->schema : nullptr;
      }
    }
    return nullptr;
  }

  YAML::Node findChild(std::string_view key) const {
    for (const auto& kv : node_) {
      if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.second;
    }
    return YAML::Node(YAML::NodeType::Undefined);
  }

  /// One "key" segment; returns true when the value has been placed.
  bool keyStep(const YAML::Node& value, bool last) {
    const std::size_t cut =
        place_.shape == Shape::FreeMap ? std::string_view::npos : rest_.find_first_of(".[");
    const std::string key(rest_.substr(0, cut));
    if (key.empty()) fail(path_, "malformed key path (empty key)");
    const std::string parent = path_;
    path_ = joinPath(path_, key);
    if (!node_.IsMap()) fail(path_, parent + " is " + describe(node_) + ", not a mapping");
    const KeySpec* spec = lookup(key, parent);
    YAML::Node child = findChild(key);
    if (last) {
      place(child, value, [&] { node_.force_insert(key, value); });
      return true;
    }
    if (!child.IsDefined()) child.reset(create(key, spec));
    enter(child, spec);
    advance(key.size());
    return false;
  }

  /// The key's schema entry; a key the schema does not know may only be replaced, not added.
  const KeySpec* lookup(const std::string& key, const std::string& parent) const {
    if (place_.shape == Shape::FreeMap) return nullptr;
    const KeySpec* spec = place_.schema ? place_.schema->find(key) : nullptr;
    if (!spec && !findChild(key).IsDefined()) {
      fail(path_,
           "unknown key \"" + key + "\"" +
               (place_.schema ? " (allowed in " + (parent.empty() ? "the document" : parent) +
                                    ": " + place_.schema->names() + ")"
                              : ""));
    }
    return spec;
  }

  /// A missing intermediate mapping the schema allows (e.g. robot.damping for .alpha).
  YAML::Node create(const std::string& key, const KeySpec* spec) {
    const bool mapping = spec && (spec->shape == Shape::Map || spec->shape == Shape::FreeMap);
    if (!mapping) fail(path_, "does not exist; set " + path_ + " as a whole instead");
    node_.force_insert(key, YAML::Node(YAML::NodeType::Map));
    if (origin_.empty()) origin_ = path_;
    return findChild(key);
  }

  void enter(const YAML::Node& child, const KeySpec* spec) {
    if (place_.shape == Shape::FreeMap || !spec) {
      place_ = {Shape::Value, nullptr};
    } else {
      place_ = {spec->shape, schemaOf(*spec, child)};
    }
    node_.reset(child);
  }

  /// One "[i]" segment; returns true when the value has been placed.
  bool indexStep(const YAML::Node& value, bool last) {
    const std::size_t close = rest_.find(']');
    const auto i =
        close == std::string_view::npos ? std::nullopt : parseInteger(rest_.substr(1, close - 1));
    if (!i || *i < 0) fail(path_, "malformed index in key path");
    const std::string parent = path_;
    path_ = indexPath(path_, static_cast<std::size_t>(*i));
    if (!node_.IsSequence()) fail(path_, parent + " is " + describe(node_) + ", not a sequence");
    if (static_cast<std::size_t>(*i) >= node_.size()) {
      fail(path_, "index " + std::to_string(*i) + " is out of range: " + parent + " has " +
                      entries(node_.size()));
    }
    YAML::Node child = node_[static_cast<std::size_t>(*i)];
    if (last) {
      place(child, value, [] {});
      return true;
    }
    place_ = place_.shape == Shape::MapList ? Place{Shape::Map, place_.schema}
                                            : Place{Shape::Value, nullptr};
    node_.reset(child);
    advance(close + 1);
    return false;
  }

  /// Replaces an existing node's data in place (yaml-cpp assignment writes through the handle)
  /// or inserts a new one.
  template <class Insert>
  void place(YAML::Node child, const YAML::Node& value, Insert insert) {
    if (child.IsDefined()) {
      child = value;
    } else {
      insert();
    }
    if (origin_.empty()) origin_ = path_;
  }

  std::string text_;
  std::string_view rest_;
  std::string path_;
  std::string origin_;
  YAML::Node node_;
  Place place_{Shape::Map, &kRoot};
};

// ============================================================================================
// Loading.
// ============================================================================================

YAML::Node parseDocument(const std::string& yaml, const Source& src) {
  try {
    return YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    failAt(src, e.mark, "", "invalid YAML: " + e.msg);
  }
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

void collectPaths(const MapSchema& schema, const std::string& prefix,
                  std::vector<std::string>& out) {
  for (const KeySpec& k : schema.keys) {
    const std::string path = prefix + std::string(k.name);
    if (std::find(out.begin(), out.end(), path) == out.end()) out.push_back(path);
    switch (k.shape) {
      case Shape::Map:
        collectPaths(*k.sub, path + ".", out);
        break;
      case Shape::MapList:
        collectPaths(*k.sub, path + "[].", out);
        break;
      case Shape::FreeMap:
        out.push_back(path + ".*");
        break;
      case Shape::Robot:
        for (const RobotType& t : kRobotTypes) collectPaths(*t.schema, path + ".", out);
        break;
      case Shape::Value:
        break;
    }
  }
}

std::string formatMessage(const std::string& file, int line, int column, const std::string& path,
                          const std::string& detail) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line) + ":" + std::to_string(column);
  out += ": ";
  if (!path.empty()) out += path + ": ";
  return out + detail;
}

}  // namespace

ProblemFileError::ProblemFileError(std::string file_name, int line_number, int column_number,
                                   std::string path, std::string message)
    : std::runtime_error(formatMessage(file_name, line_number, column_number, path, message)),
      file(std::move(file_name)),
      line(line_number),
      column(column_number),
      key_path(std::move(path)),
      detail(std::move(message)) {}

ProblemSpec loadProblemText(const std::string& yaml, const std::string& source_name,
                            const std::vector<std::string>& overrides) {
  Source src{source_name, {}};
  YAML::Node root = parseDocument(yaml, src);
  if (!root.IsMap()) At(root, "", &src).expected("a mapping at the top level");
  for (const std::string& text : overrides) {
    src.overrides.push_back({text, OverrideWalk(root, text).apply()});
  }
  ProblemSpec spec = parseProblem(At(root, "", &src));
  spec.source = source_name;
  spec.resolved_yaml = emit(root);
  return spec;
}

ProblemSpec loadProblemFile(const std::string& path, const std::vector<std::string>& overrides) {
  return loadProblemText(readFile(path), path, overrides);
}

std::vector<std::string> problemSearchDirs(const std::vector<std::string>& built_in_dirs) {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("FLEXPLAN_PROBLEMS_PATH")) {
    std::string rest = env;
    for (std::size_t colon; (colon = rest.find(':')) != std::string::npos; rest.erase(0, colon + 1))
      if (colon > 0) dirs.push_back(rest.substr(0, colon));
    if (!rest.empty()) dirs.push_back(rest);
  }
  dirs.push_back("problems");
  dirs.insert(dirs.end(), built_in_dirs.begin(), built_in_dirs.end());
  return dirs;
}

std::vector<std::string> listProblems(const std::vector<std::string>& search_dirs) {
  std::set<std::string> names;
  for (const std::string& dir : search_dirs) {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (entry.is_regular_file() && entry.path().extension() == ".yaml") {
        names.insert(entry.path().stem().string());
      }
    }
  }
  return {names.begin(), names.end()};
}

std::string findProblem(const std::string& name_or_path,
                        const std::vector<std::string>& search_dirs) {
  namespace fs = std::filesystem;
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  std::string searched = name_or_path + " (as a path)";
  for (const std::string& dir : search_dirs) {
    const fs::path candidate = fs::path(dir) / (name_or_path + ".yaml");
    if (fs::is_regular_file(candidate)) return candidate.string();
    searched += ", " + candidate.string();
  }
  std::string available;
  for (const std::string& name : listProblems(search_dirs)) {
    available += (available.empty() ? "" : ", ") + name;
  }
  throw std::runtime_error("problem \"" + name_or_path + "\" not found; searched: " + searched +
                           "; available: " + (available.empty() ? "(none)" : available));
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

std::vector<std::string> schemaKeyPaths() {
  std::vector<std::string> paths;
  collectPaths(kRoot, "", paths);
  return paths;
}

}  // namespace flexplan
