#include <yaml-cpp/yaml.h>

#include <optional>

#include "planning/spec/schema.hpp"

namespace flexplan::schema {
namespace {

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
  OverrideWalk(YAML::Node root, OverrideText given, const MapSchema& root_schema)
      : given_(std::move(given)), place_{Shape::Map, &root_schema} {
    node_.reset(root);
  }

  /// Applies "path=value"; returns the path of the first node replaced or created.
  std::string apply() {
    const std::size_t eq = given_.text.find('=');
    if (eq == std::string::npos) fail(given_.text, "expected key.path=value");
    rest_ = std::string_view(given_.text).substr(0, eq);
    const YAML::Node value = parseValue(given_.text.substr(eq + 1));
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
    failOverride(given_, path, detail);
  }

  /// One YAML document: YAML::Load alone would drop a second one ("x\n---\ny") silently.
  YAML::Node parseValue(const std::string& value) const {
    std::optional<LaterDocument> later;
    YAML::Node node;
    try {
      node = YAML::Load(value);
      later = laterDocument(value);
    } catch (const YAML::Exception& e) {
      fail(std::string(rest_), "value is not valid YAML: " + e.msg);
    }
    if (later) fail(std::string(rest_), "value: " + later->detail);
    return node;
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

  OverrideText given_;
  std::string_view rest_;
  std::string path_;
  std::string origin_;
  YAML::Node node_;
  Place place_;
};


}  // namespace

std::string applyOverride(YAML::Node root, const OverrideText& given, const MapSchema& root_schema) {
  return OverrideWalk(root, given, root_schema).apply();
}

std::string applyOverride(YAML::Node root, const std::string& text, const MapSchema& root_schema) {
  return applyOverride(root, OverrideText{text}, root_schema);
}

}  // namespace flexplan::schema
