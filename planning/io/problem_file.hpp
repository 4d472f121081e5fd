#pragma once
// Problem files: YAML documents describing one planning problem (docs/problem-files.md).
// The loader checks the whole document against one schema and reports every problem with the
// key path and the line:column it comes from, because yaml-cpp alone says only "bad conversion"
// (type errors) or nothing at all (missing keys). yaml-cpp stays out of this header.
#include <stdexcept>
#include <span>
#include <string>
#include <vector>

#include "planning/spec/problem_file_error.hpp"
#include "planning/spec/problem_spec.hpp"

namespace flexplan {


/// The error for a check made after loading, at the place `key_path` was written
/// (spec.origins); without a recorded origin it names the file alone.
ProblemFileError errorAtKey(const ProblemSpec& spec, const std::string& key_path, const std::string& detail);

/// validateSolverSpec() of spec.optimizer, its SolverOptionError rethrown by errorAtKey at the
/// option (or optimizer.name) it names.
void validateOptimizer(const ProblemSpec& spec);

/// Reads, overrides and validates a problem file. `overrides` are "key.path[i].sub=value" strings
/// (the command line's --set); each value is parsed as YAML (one document) and applied, in
/// order, before validation. Throws ProblemFileError.
ProblemSpec loadProblemFile(const std::string& path,
                            const std::vector<std::string>& overrides = {});
/// The same with overrides that may stand for other options than --set (messages name those).
ProblemSpec loadProblemFile(const std::string& path, std::span<const OverrideText> overrides);

/// As loadProblemFile, from text; `source_name` is used in messages and ProblemSpec::source.
ProblemSpec loadProblemText(const std::string& yaml, const std::string& source_name,
                            const std::vector<std::string>& overrides = {});
ProblemSpec loadProblemText(const std::string& yaml, const std::string& source_name,
                            std::span<const OverrideText> overrides);

/// --set overrides as OverrideText.
std::vector<OverrideText> setOverrides(const std::vector<std::string>& texts);

/// FNV-1a 64 of ProblemSpec::resolved_yaml as 16 hex digits: equal for equal resolved
/// documents (comments and formatting of the source do not matter), different after an
/// override that changes a value.
std::string problemHash(const ProblemSpec& spec);

/// Every key path the loader accepts, generated from the parser's own schema tables, in a
/// normalized form: list elements as "[]" ("robot.links[].section.in_plane"), free-form maps
/// as ".*" ("optimizer.options.*"). Intermediate mappings are listed too ("robot.links").
std::vector<std::string> schemaKeyPaths();

}  // namespace flexplan
