// The layering rules, checked on the source tree: dependencies point one way (apps/python →
// planning → integrators, dynamics), a robot kind never includes a solver and a solver never a
// robot kind, and generic code does not include a kind's headers (it asks the registry).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kRoot = fs::path(FLEXPLAN_TEST_PROBLEMS).parent_path();

struct Include {
  std::string file;  ///< relative to the repository root
  std::string target;
};

std::vector<Include> includesBelow(const std::string& folder) {
  std::vector<Include> out;
  const std::regex include_line(R"(^\s*#\s*include\s*"([^"]+)\")");
  for (const auto& entry : fs::recursive_directory_iterator(kRoot / folder)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if (ext != ".cpp" && ext != ".hpp") continue;
    std::ifstream in(entry.path());
    std::string line;
    std::smatch m;
    while (std::getline(in, line)) {
      if (std::regex_search(line, m, include_line)) {
        out.push_back({fs::relative(entry.path(), kRoot).string(), m[1]});
      }
    }
  }
  return out;
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TEST(Architecture, DynamicsAndIntegratorsIncludeNothingAbove) {
  for (const Include& i : includesBelow("dynamics")) {
    EXPECT_FALSE(startsWith(i.target, "planning/") || startsWith(i.target, "integrators/")) << i.file << " → " << i.target;
  }
  for (const Include& i : includesBelow("integrators")) {
    EXPECT_FALSE(startsWith(i.target, "planning/") || startsWith(i.target, "dynamics/")) << i.file << " → " << i.target;
  }
}

TEST(Architecture, RobotKindsAndSolversDoNotKnowEachOther) {
  for (const Include& i : includesBelow("planning/robots")) {
    const bool in_kind_folder = std::count(i.file.begin(), i.file.end(), '/') >= 3;  // planning/robots/<kind>/x
    if (in_kind_folder) EXPECT_FALSE(startsWith(i.target, "planning/solvers/")) << i.file << " → " << i.target;
  }
  for (const Include& i : includesBelow("planning/solvers")) {
    EXPECT_FALSE(startsWith(i.target, "planning/robots/")) << i.file << " → " << i.target;
  }
}

TEST(Architecture, GenericCodeAsksTheRegistryInsteadOfIncludingAKind) {
  for (const char* folder : {"apps", "python", "planning/studies", "planning/io", "planning/nlp", "planning/solvers",
                             "planning/terms", "planning/trajectory"}) {
    for (const Include& i : includesBelow(folder)) {
      const bool kind_header = startsWith(i.target, "planning/robots/") &&
                               std::count(i.target.begin(), i.target.end(), '/') >= 3;
      EXPECT_FALSE(kind_header) << i.file << " → " << i.target;
    }
  }
}

}  // namespace
