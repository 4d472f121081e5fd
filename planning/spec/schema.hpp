#pragma once
// The schema engine of problem files: a YAML node with the key path that leads to it (At), key
// tables (MapSchema) that say which keys a mapping may hold, a reader that refuses any other key
// (MapReader), and value readers that report "expected X, got Y" with the file, line, column and
// key path. Robot kinds describe their robot section with these tables and read it with these
// readers, so every kind's errors look alike and `--set` and schemaKeyPaths() know its keys.
//
// Internal to the planning library (it exposes yaml-cpp): the public entry points are in
// problem_file.hpp.
#include <yaml-cpp/yaml.h>

#include <climits>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "planning/spec/problem_spec.hpp"
#include "planning/nlp/nlp.hpp"

namespace flexplan::schema {

/// One override: its text and the first node it replaced or created.
struct Override {
  std::string text;  ///< as applied: "robot.links[1].elements=6"
  std::string path;  ///< "robot.links[1].elements"
  std::string option = "--set";  ///< the option it stands for (OverrideText)
  std::string typed = {};        ///< that option's argument as typed; empty: `text`

  OverrideText given() const { return {text, option, typed}; }
};

/// Where a document came from. Values set by --set carry marks into the override's own text, so
/// positions in the file would be wrong for them: every error below an overridden path is
/// reported against the override instead.
struct Source {
  std::string file;
  std::vector<Override> overrides;
};

/// Throws ProblemFileError at `mark` (or against the override that produced `path`).
[[noreturn]] void failAt(const Source& src, const YAML::Mark& mark, const std::string& path,
                         std::string detail);
/// Where the node at `path` was written (the override that produced it, else `mark`).
KeyOrigin originOf(const Source& src, const YAML::Mark& mark, const std::string& path);
/// Throws ProblemFileError naming the override (file: its option; detail: "(in <cited>)").
[[noreturn]] void failOverride(const OverrideText& given, const std::string& path,
                               const std::string& detail);
/// The same for a --set override.
[[noreturn]] void failOverride(const std::string& override_text, const std::string& path,
                               const std::string& detail);

/// Text after the first YAML document: where it starts and what is wrong with it.
struct LaterDocument {
  YAML::Mark at;
  std::string detail;
};
/// The first content after the first document of `yaml`: a second document that is not empty
/// (YAML::Load would silently drop it), or stray text after the document's end. Empty
/// documents and an explicit end ("...") are fine. Throws YAML::Exception on invalid YAML.
std::optional<LaterDocument> laterDocument(const std::string& yaml);

std::string joinPath(const std::string& parent, std::string_view key);
std::string indexPath(const std::string& parent, std::size_t i);
/// What a node is, for "expected X, got Y" messages: "\"abc\"", "a sequence", "null", ...
std::string describe(const YAML::Node& node);
std::string formatNumber(double x);
std::string entries(std::size_t n);  ///< "1 entry", "3 entries"

/// A node with the key path that leads to it. Handles to yaml-cpp nodes alias the tree, and
/// assigning one Node to another overwrites the target's data, so At is not assignable: that
/// mistake would silently corrupt the document.
struct At {
  YAML::Node node;
  std::string path;
  const Source* src;

  At(YAML::Node n, std::string p, const Source* s) : node(std::move(n)), path(std::move(p)), src(s) {}
  At(const At&) = default;
  At& operator=(const At&) = delete;

  [[noreturn]] void fail(const std::string& detail) const { failAt(*src, node.Mark(), path, detail); }
  [[noreturn]] void expected(const std::string& what) const {
    fail("expected " + what + ", got " + describe(node));
  }
};

// --------------------------------------------------------------------------------------------
// Key tables. The parser asks MapReader for keys by name and MapReader refuses names that are
// not in the table (a programming error), so the accepted keys, the unknown-key check, the
// override paths and schemaKeyPaths() all come from these tables and cannot drift apart.

enum class Shape {
  Value,    ///< a scalar or a sequence of scalars, read by a value reader
  Map,      ///< a mapping described by `sub`
  MapList,  ///< a sequence of mappings described by `sub`
  FreeMap,  ///< a mapping with any keys (names checked elsewhere)
  Typed,    ///< a mapping whose table depends on its `type` key (`typed`, e.g. the robot kinds)
};

struct MapSchema;

/// The tables of a Typed mapping: one per value of its `type` key.
struct TypedSchema {
  /// The table for a type name; nullptr when the name is unknown.
  const MapSchema* (*find)(std::string_view type);
  /// All tables (for schemaKeyPaths()).
  std::vector<const MapSchema*> (*all)();
};

struct KeySpec {
  std::string_view name;
  bool required = false;
  Shape shape = Shape::Value;
  const MapSchema* sub = nullptr;      ///< Map, MapList
  const TypedSchema* typed = nullptr;  ///< Typed
};

struct MapSchema {
  std::vector<KeySpec> keys;

  const KeySpec* find(std::string_view name) const;
  std::string names() const;  ///< "a, b, c"
};

/// The keys of `table` named in `names`, in the table's order. Throws std::logic_error naming a
/// name the table does not list (a kind declaring a key generic code never reads).
MapSchema only(const MapSchema& table, std::initializer_list<std::string_view> names);
/// `table` with the keys `own` appended. Throws std::logic_error when one is listed already.
MapSchema with(const MapSchema& table, std::vector<KeySpec> own);

/// The table of `node` for a key of shape `k`: k.sub, or for a Typed key the table its `type`
/// names; nullptr when unknown.
const MapSchema* schemaOf(const KeySpec& k, const YAML::Node& node);

/// Every key path below `schema`, normalized: "[]" for list elements, ".*" for free maps.
void collectPaths(const MapSchema& schema, const std::string& prefix, std::vector<std::string>& out);

class MapReader {
 public:
  /// Checks that `at` is a mapping with scalar, unique, known keys and all required keys.
  MapReader(const At& at, const MapSchema& schema);

  const At& at() const { return at_; }
  /// True if the table lists the key (whether or not it is present).
  bool lists(std::string_view key) const { return schema_->find(key) != nullptr; }
  /// True if the key is present with a non-null value.
  bool has(std::string_view key) const { return optional(key).has_value(); }
  /// The key's value; absent or null (`~`) means "use the default".
  std::optional<At> optional(std::string_view key) const;
  /// The key's value (null included, so that the value reader reports "got null").
  At required(std::string_view key) const;
  /// A nested mapping, with the table the schema gives for it. Required ones always have a value.
  std::optional<MapReader> map(std::string_view key) const;
  /// A sequence of mappings, each with the table the schema gives for it.
  std::vector<MapReader> list(std::string_view key) const;
  /// A free-form mapping: (key, value) pairs in document order.
  std::vector<std::pair<std::string, At>> freeMap(std::string_view key) const;
  /// Fails at the first present key of `keys` with "<detail>" (keys the table does not list
  /// cannot be present).
  void refuse(const std::vector<std::string_view>& keys, const std::string& detail) const;

 private:
  struct Entry {
    std::string name;
    YAML::Node value;
  };
  void addEntry(const YAML::Node& key, const YAML::Node& value);
  const KeySpec& spec(std::string_view key) const;
  const KeySpec& spec(std::string_view key, Shape shape) const;

  At at_;
  const MapSchema* schema_;
  std::vector<Entry> entries_;
};

// --------------------------------------------------------------------------------------------
// Value readers. Numbers are parsed by hand (not yaml-cpp's as<T>) for precise messages and
// strict forms: decimal or exponent notation, or multiples of pi ("pi/2", "-3*pi/4").

enum class Bound { Any, NonNegative, Positive };

std::optional<long> parseInteger(std::string_view s);
std::vector<At> sequence(const At& at, const std::string& what);
double number(const At& at, Bound bound = Bound::Any);
/// A number, or "free" (returned as empty) for a quantity the optimizer may choose.
std::optional<double> numberOrFree(const At& at);
long integer(const At& at, long min, long max = LONG_MAX);
/// YAML 1.2 core booleans only: "yes"/"no" stay strings (Ipopt options use them as such).
bool boolean(const At& at);
std::string text(const At& at);
std::string joinChoices(const std::vector<std::string_view>& choices);
std::string choice(const At& at, const std::vector<std::string_view>& choices);
/// int -> long, float -> double, true/false -> bool, anything else (or quoted) -> string.
OptionValue optionValue(const At& at);
std::vector<double> numbers(const At& at, Bound bound = Bound::Any);
void requireSize(const At& at, std::size_t expected, std::size_t actual, const std::string& why);
std::vector<double> jointNumbers(const At& at, int n, Bound bound = Bound::Any);
Eigen::VectorXd jointVector(const At& at, int n);
Eigen::Vector2d vector2(const At& at);
Eigen::Vector3d vector3(const At& at, const std::string& why = "x, y, z");
/// [lo, hi] with lo < hi, both satisfying `bound`.
std::pair<double, double> interval(const At& at, Bound bound = Bound::Any);
/// One [lo, hi] for every joint, or a list of n of them.
std::vector<std::pair<double, double>> jointIntervals(const At& at, int n);

/// Applies one --set override "key.path[i].sub=value" to the document `root`, walking the path
/// with the tables from `root_schema` so that keys are added only where a table allows them and
/// typos are caught with the override named. Returns the path of the first node it replaced or
/// created. Throws ProblemFileError (file "--set", or the option `given` stands for).
std::string applyOverride(YAML::Node root, const OverrideText& given, const MapSchema& root_schema);
std::string applyOverride(YAML::Node root, const std::string& text, const MapSchema& root_schema);

/// Turns a model's validate() message "<prefix><field path> <rest>" (e.g. "flexible chain:
/// links[1].length must be > 0") into a problem-file error at the deepest node of the field
/// path below `at` that exists.
[[noreturn]] void failValidation(const At& at, const std::string& message, std::string_view prefix);

}  // namespace flexplan::schema
