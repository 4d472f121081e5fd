// Problem.get(key_path): reading one value of the resolved problem document from Python, so
// that scripts can derive sweep values from the file (e.g. scale its Young's modulus) instead of
// repeating its numbers. yaml-cpp stays in this file.
#include <yaml-cpp/yaml.h>

#include <string>
#include <string_view>

#include "bindings.hpp"

namespace flexplan::python {
namespace {

/// A plain scalar as the loader reads it: integer, then real (decimal/exponent), then
/// true/false, else the text ("pi/2", "free", names). Quoted scalars stay strings.
py::object scalarValue(const YAML::Node& node) {
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") return py::str(s);
  if (s == "true" || s == "false") return py::bool_(s == "true");
  if (s == "~" || s == "null") return py::none();
  const py::module_ builtins = py::module_::import("builtins");
  for (const char* type : {"int", "float"}) {
    try {
      const py::object v = builtins.attr(type)(s);
      if (std::string_view(type) == "int" || s.find_first_of("0123456789") != std::string::npos)
        return v;  // float("inf") / float("nan") are not numbers in a problem file
    } catch (const py::error_already_set&) {
      // not this type
    }
  }
  return py::str(s);
}

py::object toPython(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return scalarValue(node);
    case YAML::NodeType::Sequence: {
      py::list out;
      for (const auto& item : node) out.append(toPython(item));
      return out;
    }
    case YAML::NodeType::Map: {
      py::dict out;
      for (const auto& kv : node) out[py::str(kv.first.Scalar())] = toPython(kv.second);
      return out;
    }
    default:
      return py::none();
  }
}

[[noreturn]] void missing(const std::string& key_path, const std::string& at,
                          const std::string& why) {
  throw py::key_error(key_path + ": " + (at.empty() ? "the document" : at) + " " + why);
}

}  // namespace

py::object documentValue(const std::string& yaml, const std::string& key_path) {
  const YAML::Node root = YAML::Load(yaml);
  YAML::Node node = root;  // walked with const access only: a missing key is not inserted
  std::string at;          // the path walked so far, for messages
  std::string_view rest = key_path;
  while (!rest.empty()) {
    if (rest.front() == '[') {
      const std::size_t close = rest.find(']');
      if (close == std::string_view::npos)
        missing(key_path, at, "is followed by a malformed index");
      const std::string index(rest.substr(1, close - 1));
      if (!node.IsSequence()) missing(key_path, at, "is not a sequence");
      std::size_t i = 0;
      try {
        i = std::stoul(index);
      } catch (const std::exception&) {
        missing(key_path, at, "has no index \"" + index + "\"");
      }
      if (i >= node.size())
        missing(key_path, at, "has " + std::to_string(node.size()) + " entries");
      node.reset(static_cast<const YAML::Node&>(node)[i]);
      at += "[" + index + "]";
      rest.remove_prefix(close + 1);
    } else {
      const std::size_t cut = rest.find_first_of(".[");
      const std::string key(rest.substr(0, cut));
      const YAML::Node child =
          node.IsMap() ? static_cast<const YAML::Node&>(node)[key] : YAML::Node();
      if (!child.IsDefined()) missing(key_path, at, "has no key \"" + key + "\"");
      node.reset(child);
      at += (at.empty() ? "" : ".") + key;
      rest.remove_prefix(cut == std::string_view::npos ? rest.size() : cut);
    }
    if (!rest.empty() && rest.front() == '.') rest.remove_prefix(1);
  }
  return toPython(node);
}

}  // namespace flexplan::python
