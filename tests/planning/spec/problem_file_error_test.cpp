// ProblemFileError's message, read like a compiler's ("file:line:col: key.path: detail"), without
// a position or a key path, and for --set overrides; the fields keep the parts.
#include "planning/spec/problem_file_error.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

TEST(ProblemFileError, MessageIsFileLineColumnKeyPathDetail) {
  const ProblemFileError e("problems/x.yaml", 12, 7, "robot.links[1].elements",
                           "expected an integer >= 1, got \"abc\"");
  EXPECT_STREQ(
      e.what(),
      "problems/x.yaml:12:7: robot.links[1].elements: expected an integer >= 1, got \"abc\"");
  EXPECT_EQ(e.file, "problems/x.yaml");
  EXPECT_EQ(e.line, 12);
  EXPECT_EQ(e.column, 7);
  EXPECT_EQ(e.key_path, "robot.links[1].elements");
  EXPECT_EQ(e.detail, "expected an integer >= 1, got \"abc\"");
}

TEST(ProblemFileError, WithoutAPositionOrKeyPathThosePartsAreLeftOut) {
  EXPECT_STREQ(ProblemFileError("x.yaml", 0, 0, "start.q", "missing").what(),
               "x.yaml: start.q: missing");
  EXPECT_STREQ(ProblemFileError("x.yaml", 3, 1, "", "invalid YAML").what(),
               "x.yaml:3:1: invalid YAML");
  EXPECT_STREQ(ProblemFileError("/no/such.yaml", 0, 0, "", "cannot open").what(),
               "/no/such.yaml: cannot open");
}

TEST(ProblemFileError, OverrideErrorsHaveNoPosition) {
  const ProblemFileError e("--set", 0, 0, "robot.nosuch",
                           "unknown key \"nosuch\" (in --set robot.nosuch=1)");
  EXPECT_STREQ(e.what(), "--set: robot.nosuch: unknown key \"nosuch\" (in --set robot.nosuch=1)");
  EXPECT_EQ(e.line, 0);
  EXPECT_EQ(e.column, 0);
}

TEST(ProblemFileError, IsARuntimeError) {
  try {
    throw ProblemFileError("f.yaml", 1, 2, "name", "bad");
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "f.yaml:1:2: name: bad");
  }
}

}  // namespace
}  // namespace flexplan
