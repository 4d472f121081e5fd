#include "planning/spec/schema.hpp"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>
#include <unordered_set>

#include "planning/spec/problem_file_error.hpp"

namespace flexplan::schema {
namespace {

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

/// An override below `path` (e.g. section.area for a message about section): the position in
/// the file is still right, but the user should learn that an override took part.
const Override* overrideBelow(const Source& src, const std::string& path) {
  for (auto it = src.overrides.rbegin(); it != src.overrides.rend(); ++it) {
    if (!path.empty() && isWithin(it->path, path)) return &*it;
  }
  return nullptr;
}

}  // namespace

KeyOrigin originOf(const Source& src, const YAML::Mark& mark, const std::string& path) {
  if (const Override* o = overrideFor(src, path)) return {o->option, 0, 0, o->given().argument()};
  if (mark.is_null()) return {src.file, 0, 0, ""};
  return {src.file, mark.line + 1, mark.column + 1, ""};
}

void failOverride(const OverrideText& given, const std::string& path, const std::string& detail) {
  throw ProblemFileError(given.option, 0, 0, path, detail + " (in " + given.cited() + ")");
}

void failOverride(const std::string& override_text, const std::string& path, const std::string& detail) {
  failOverride(OverrideText{override_text}, path, detail);
}

void failAt(const Source& src, const YAML::Mark& mark, const std::string& path,
                         std::string detail) {
  if (const Override* o = overrideFor(src, path)) failOverride(o->given(), path, detail);
  if (const Override* o = overrideBelow(src, path)) detail += " (after " + o->given().cited() + ")";
  if (mark.is_null()) throw ProblemFileError(src.file, 0, 0, path, detail);
  throw ProblemFileError(src.file, mark.line + 1, mark.column + 1, path, detail);
}

namespace {

/// The first node event of one document: where it is and whether it is a plain null.
class DocumentProbe : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark&) override { seen_node_ = false; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& at, YAML::anchor_t) override { note(at, true); }
  void OnAlias(const YAML::Mark& at, YAML::anchor_t) override { note(at, false); }
  void OnScalar(const YAML::Mark& at, const std::string&, YAML::anchor_t, const std::string&) override {
    note(at, false);
  }
  void OnSequenceStart(const YAML::Mark& at, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    note(at, false);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& at, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    note(at, false);
  }
  void OnMapEnd() override {}

  YAML::Mark first;  ///< where the document's first node is
  bool null = true;  ///< the document is empty or a plain null

 private:
  void note(const YAML::Mark& at, bool is_null) {
    if (seen_node_) return;
    seen_node_ = true;
    first = at;
    null = is_null;
  }
  bool seen_node_ = false;
};

}  // namespace

// yaml-cpp 0.7 cannot consume a stray token after a flow collection ("{a: 1}, b"): its LoadAll
// then yields empty documents at that token for ever, so documents are walked one at a time
// here and an empty document at the position of the one before is the stray text.
std::optional<LaterDocument> laterDocument(const std::string& yaml) {
  std::istringstream in(yaml);
  YAML::Parser parser(in);
  DocumentProbe probe;
  if (!parser.HandleNextDocument(probe)) return std::nullopt;
  std::optional<YAML::Mark> last_empty;
  while (parser.HandleNextDocument(probe)) {
    if (!probe.null)
      return LaterDocument{probe.first, "expected one YAML document, got a second one (after a '---' line)"};
    if (last_empty && last_empty->pos == probe.first.pos)
      return LaterDocument{probe.first, "invalid YAML: unexpected text after the end of the document"};
    last_empty = probe.first;
  }
  return std::nullopt;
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

const KeySpec* MapSchema::find(std::string_view name) const {
  for (const KeySpec& k : keys) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

std::string MapSchema::names() const {
  std::string out;
  for (const KeySpec& k : keys) out += (out.empty() ? "" : ", ") + std::string(k.name);
  return out;
}

MapSchema only(const MapSchema& table, std::initializer_list<std::string_view> names) {
  for (std::string_view name : names) {
    if (table.find(name) == nullptr) {
      throw std::logic_error("section table: \"" + std::string(name) + "\" is not a shared key (expected one of " +
                             table.names() + ")");
    }
  }
  MapSchema out;
  for (const KeySpec& k : table.keys) {
    for (std::string_view name : names) {
      if (k.name == name) out.keys.push_back(k);
    }
  }
  return out;
}

MapSchema with(const MapSchema& table, std::vector<KeySpec> own) {
  MapSchema out = table;
  for (KeySpec& k : own) {
    if (out.find(k.name) != nullptr) {
      throw std::logic_error("section table: \"" + std::string(k.name) + "\" is listed twice");
    }
    out.keys.push_back(std::move(k));
  }
  return out;
}

const MapSchema* schemaOf(const KeySpec& k, const YAML::Node& node) {
  if (k.shape != Shape::Typed) return k.sub;
  if (!node.IsMap()) return nullptr;
  for (const auto& kv : node) {
    if (kv.first.IsScalar() && kv.first.Scalar() == "type" && kv.second.IsScalar()) {
      return k.typed->find(kv.second.Scalar());
    }
  }
  return nullptr;
}

void collectPaths(const MapSchema& schema, const std::string& prefix, std::vector<std::string>& out) {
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
      case Shape::Typed:
        for (const MapSchema* s : k.typed->all()) collectPaths(*s, path + ".", out);
        break;
      case Shape::Value:
        break;
    }
  }
}

MapReader::MapReader(const At& at, const MapSchema& schema) : at_(at), schema_(&schema) {
  if (!at.node.IsMap()) at.expected("a mapping");
  for (const auto& kv : at.node) addEntry(kv.first, kv.second);
  for (const KeySpec& k : schema.keys) {
    if (k.required) required(k.name);
  }
}

std::optional<At> MapReader::optional(std::string_view key) const {
  spec(key);
  for (const Entry& e : entries_) {
    if (e.name == key && !e.value.IsNull()) return At(e.value, joinPath(at_.path, key), at_.src);
  }
  return std::nullopt;
}

At MapReader::required(std::string_view key) const {
  spec(key);
  for (const Entry& e : entries_) {
    if (e.name == key) return At(e.value, joinPath(at_.path, key), at_.src);
  }
  // yaml-cpp has no position for an absent key: point at the mapping that lacks it.
  failAt(*at_.src, at_.node.Mark(), joinPath(at_.path, key),
         "missing required key \"" + std::string(key) + "\"");
}

std::optional<MapReader> MapReader::map(std::string_view key) const {
  const KeySpec& k = spec(key, Shape::Map);
  if (k.required) return MapReader(required(key), *k.sub);  // null is an error, not "absent"
  if (auto v = optional(key)) return MapReader(*v, *k.sub);
  return std::nullopt;
}

void MapReader::refuse(const std::vector<std::string_view>& keys, const std::string& detail) const {
  for (std::string_view key : keys) {
    if (!lists(key)) continue;  // the table refused it already
    if (auto v = optional(key)) v->fail(detail);
  }
}

void MapReader::addEntry(const YAML::Node& key, const YAML::Node& value) {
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

const KeySpec& MapReader::spec(std::string_view key) const {
  const KeySpec* k = schema_->find(key);
  if (!k)
    throw std::logic_error("problem file parser reads \"" + std::string(key) +
                           "\", which its schema table does not list");
  return *k;
}

const KeySpec& MapReader::spec(std::string_view key, Shape shape) const {
  const KeySpec& k = spec(key);
  if (k.shape != shape)
    throw std::logic_error("problem file parser reads \"" + std::string(key) + "\" with the wrong shape");
  return k;
}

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
  std::unordered_set<std::string> seen;  // a hash set: a huge mapping must load in linear time
  for (const auto& kv : v->node) {
    At key_at(kv.first, v->path, v->src);
    if (!kv.first.IsScalar()) key_at.expected("a key name");
    const std::string name = kv.first.Scalar();
    key_at.path = joinPath(v->path, name);
    if (!seen.insert(name).second) key_at.fail("duplicate key \"" + name + "\"");
    out.emplace_back(name, At(kv.second, key_at.path, v->src));
  }
  return out;
}

// ============================================================================================
// Scalars. Parsed by hand (not yaml-cpp's as<T>) for precise messages and strict forms.
// ============================================================================================

namespace {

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

}  // namespace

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


namespace {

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

}  // namespace

double number(const At& at, Bound bound) {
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

long integer(const At& at, long min, long max) {
  const std::string what =
      max == LONG_MAX ? "an integer >= " + std::to_string(min)
                      : "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!at.node.IsScalar()) at.expected(what);
  const auto i = parseInteger(at.node.Scalar());
  if (!i || *i < min || *i > max) at.expected(what);
  return *i;
}

namespace {

/// YAML 1.2 core booleans only: "yes"/"no" stay strings (Ipopt options use them as such).
std::optional<bool> parseBool(std::string_view s) {
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

}  // namespace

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

std::vector<double> numbers(const At& at, Bound bound) {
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

std::vector<double> jointNumbers(const At& at, int n, Bound bound) {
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
std::pair<double, double> interval(const At& at, Bound bound) {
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

namespace {

/// Splits a validate() message "<prefix>links[1].length must ..." into the field path and the rest.
std::pair<std::string, std::string> splitValidationMessage(std::string message, std::string_view prefix) {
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

}  // namespace

void failValidation(const At& at, const std::string& message, std::string_view prefix) {
  const auto [field, detail] = splitValidationMessage(message, prefix);
  failAt(*at.src, deepestMark(at, field), joinPath(at.path, field), detail);
}

Eigen::Vector3d vector3(const At& at, const std::string& why) {
  const std::vector<double> v = numbers(at);
  requireSize(at, 3, v.size(), why);
  return {v[0], v[1], v[2]};
}

}  // namespace flexplan::schema
