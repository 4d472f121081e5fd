// Where problems are looked up: a path or the first search directory that has the name, the
// failure listing what was searched and what exists, the sorted unique listing, and the search
// order ($FLEXPLAN_PROBLEMS_PATH, then ./problems, then the built-in directories).
#include "planning/io/problem_search.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/scoped_env.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;

const std::string kSeedFile = std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml";

class ProblemDirs : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::filesystem::temp_directory_path() /
            ("flexplan_problem_file_test_" +
             std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    std::filesystem::create_directories(root_ / "a");
    std::filesystem::create_directories(root_ / "b");
    write("a/zeta.yaml");
    write("a/alpha.yaml");
    write("b/alpha.yaml");
    write("b/notes.txt");
  }
  void TearDown() override { std::filesystem::remove_all(root_); }
  void write(const std::string& rel) { std::ofstream((root_ / rel).string()) << "name: t\n"; }
  std::string dir(const char* name) const { return (root_ / name).string(); }

  std::filesystem::path root_;
};

TEST_F(ProblemDirs, FindProblemTakesAPathOrTheFirstDirectoryThatHasTheName) {
  EXPECT_EQ(findProblem("alpha", {dir("a"), dir("b")}), dir("a") + "/alpha.yaml");
  EXPECT_EQ(findProblem("alpha", {dir("b"), dir("a")}), dir("b") + "/alpha.yaml");
  EXPECT_EQ(findProblem("zeta", {dir("b"), dir("a")}), dir("a") + "/zeta.yaml");
  EXPECT_EQ(findProblem(kSeedFile, {}), kSeedFile);
  EXPECT_EQ(findProblem("yue2002-frm3", {FLEXPLAN_TEST_PROBLEMS}),
            std::string(FLEXPLAN_TEST_PROBLEMS) + "/yue2002-frm3.yaml");
}

TEST_F(ProblemDirs, FindProblemFailureListsDirectoriesAndNames) {
  try {
    findProblem("nosuch", {dir("a"), dir("b")});
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir("a") + "/nosuch.yaml"));
    EXPECT_THAT(e.what(), HasSubstr(dir("b") + "/nosuch.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("alpha, zeta"));
  }
}

TEST_F(ProblemDirs, ListProblemsIsSortedAndUnique) {
  EXPECT_EQ(listProblems({dir("a"), dir("b"), dir("missing")}),
            (std::vector<std::string>{"alpha", "zeta"}));
  const auto shipped = listProblems({FLEXPLAN_TEST_PROBLEMS});
  EXPECT_NE(std::find(shipped.begin(), shipped.end(), "yue2002-frm3"), shipped.end());
}

TEST(ProblemSearch, SearchDirsAreEnvThenWorkingDirThenBuiltIn) {
  std::vector<std::string> with_env, without_env;
  {
    const testing::ScopedEnv env("FLEXPLAN_PROBLEMS_PATH", "/a::/b/c:");  // empty entries are skipped
    with_env = problemSearchDirs({"/src/problems", "/share/problems"});
  }
  {
    const testing::ScopedEnv env("FLEXPLAN_PROBLEMS_PATH", nullptr);
    without_env = problemSearchDirs({"/src/problems"});
  }
  EXPECT_EQ(with_env,
            (std::vector<std::string>{"/a", "/b/c", "problems", "/src/problems", "/share/problems"}));
  EXPECT_EQ(without_env, (std::vector<std::string>{"problems", "/src/problems"}));
}

}  // namespace
}  // namespace flexplan
