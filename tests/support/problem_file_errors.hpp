#pragma once
// Test helper: the ProblemFileError a document (with --set overrides) is refused with; records a
// test failure when the document loads.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "planning/io/problem_file.hpp"

namespace flexplan::testing {

inline ProblemFileError loadError(const std::string& yaml,
                                  const std::vector<std::string>& overrides = {}) {
  try {
    loadProblemText(yaml, "t.yaml", overrides);
  } catch (const ProblemFileError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ProblemFileError";
  return ProblemFileError("", 0, 0, "", "");
}

/// The same for a problem file (by path).
inline ProblemFileError loadFileError(const std::string& path,
                                      const std::vector<std::string>& overrides = {}) {
  try {
    loadProblemFile(path, overrides);
  } catch (const ProblemFileError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ProblemFileError from " << path;
  return ProblemFileError("", 0, 0, "", "");
}

}  // namespace flexplan::testing
