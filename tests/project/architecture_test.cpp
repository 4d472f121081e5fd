// What the build cannot check about the layout, checked on the source tree. The layering itself
// is the build's job: every layer is a CMake target that reaches only the headers of the layers
// it links (cmake/flexplan_library.cmake), and the ctest `architecture.upward_include_fails`
// shows that an upward include does not compile. Here:
//   - includes name the path from the repository root (no "../", no absolute paths);
//   - tests mirror the sources: <source dir>/<name>.cpp has tests/<dir>/<name>_test.cpp
//     (planning/robots/<kind>/ ↔ tests/robots/<kind>/, planning/<sub>/ ↔ tests/planning/<sub>/);
//   - one name per robot kind: the folders of a kind's model and of its planning code agree with
//     robot.type, and no source spells a kind's old short names;
//   - comments and results cite nothing outside the repository (paper numbering, trackers,
//     machine paths).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kRoot = fs::path(FLEXPLAN_TEST_PROBLEMS).parent_path();

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Files below the repository folders `folders` with one of `extensions`, relative to the root.
std::vector<std::string> filesBelow(const std::vector<std::string>& folders,
                                    const std::vector<std::string>& extensions) {
  std::vector<std::string> out;
  for (const std::string& folder : folders) {
    if (!fs::exists(kRoot / folder)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(kRoot / folder)) {
      if (!entry.is_regular_file()) continue;
      const std::string ext = entry.path().extension().string();
      if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) continue;
      out.push_back(fs::relative(entry.path(), kRoot).generic_string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

const std::vector<std::string> kSourceFolders{"dynamics", "integrators", "planning", "apps", "python"};
const std::vector<std::string> kCode{".cpp", ".hpp"};

/// The test file a source must have: tests/ + its path with planning/robots/ shortened to
/// robots/ (the kinds' tests sit beside the kind contract test), _test.cpp for .cpp.
std::string mirroredTest(const std::string& source) {
  std::string path = source;
  if (startsWith(path, "planning/robots/")) path = path.substr(std::string("planning/").size());
  return "tests/" + path.substr(0, path.size() - 4) + "_test.cpp";
}

TEST(Architecture, IncludesNameThePathFromTheRepositoryRoot) {
  const std::regex include_line(R"(^\s*#\s*include\s*"([^"]+)\")");
  for (const std::string& file : filesBelow({"dynamics", "integrators", "planning", "apps", "python", "tests", "bench", "fuzz"}, kCode)) {
    std::istringstream in(readText(kRoot / file));
    std::string line;
    std::smatch m;
    while (std::getline(in, line)) {
      if (!std::regex_search(line, m, include_line)) continue;
      const std::string target = m[1];
      EXPECT_EQ(target.find(".."), std::string::npos) << file << " includes " << target;
      EXPECT_FALSE(startsWith(target, "/")) << file << " includes " << target;
      EXPECT_FALSE(startsWith(target, "tests/")) << file << " includes " << target
                                                 << " (test helpers are for tests only)";
    }
  }
}

TEST(Architecture, EverySourceHasATestFileOfItsName) {
  // Sources without logic of their own: the one-line-per-kind list (checked by the registry's
  // test) and the pybind11 glue (checked by the Python tests in tests/python/).
  const std::set<std::string> exempt{"planning/robots/registered_kinds.cpp"};
  for (const std::string& source : filesBelow({"dynamics", "integrators", "planning", "apps"}, {".cpp"})) {
    if (exempt.count(source)) continue;
    EXPECT_TRUE(fs::exists(kRoot / mirroredTest(source))) << source << " has no " << mirroredTest(source);
  }
}

TEST(Architecture, EveryTestFileMirrorsASource) {
  // A test file is <name>_test.cpp, or <name>_<aspect>_test.cpp for one aspect of a large source
  // (cvodes_integrator_sensitivities_test.cpp), beside the mirrored path of its source. Test
  // files of behaviour that spans sources: the kind contract matrix and this file.
  const std::set<std::string> cross_cutting{"tests/robots/robot_kind_contract_test.cpp",
                                            "tests/project/architecture_test.cpp"};
  std::set<std::string> stems;  // mirrored test paths without "_test.cpp"
  for (const std::string& source : filesBelow({"dynamics", "integrators", "planning", "apps"}, kCode)) {
    const std::string test = mirroredTest(source.substr(0, source.size() - 4) + ".cpp");
    stems.insert(test.substr(0, test.size() - std::string("_test.cpp").size()));
  }
  for (const std::string& test : filesBelow({"tests"}, {".cpp"})) {
    if (!test.ends_with("_test.cpp") || cross_cutting.count(test)) continue;
    const std::string stem = test.substr(0, test.size() - std::string("_test.cpp").size());
    const bool mirrors = std::any_of(stems.begin(), stems.end(), [&](const std::string& s) {
      return stem == s || startsWith(stem, s + "_");
    });
    EXPECT_TRUE(mirrors) << test << " tests no source of its name";
  }
}

TEST(Architecture, EachRobotKindHasOneName) {
  // robot.type = the planning folder; its model folder is the same name or named by the model
  // (a planar flexible chain is a flexible_chain model).
  const std::vector<std::pair<std::string, std::string>> kinds{
      {"planar_flexible_chain", "flexible_chain"}, {"differential_drive", "differential_drive"},
      {"serial_chain", "serial_chain"},            {"gough_stewart", "gough_stewart"},
      {"h4", "h4"},                                {"hybrid_serial_parallel", "hybrid_serial_parallel"}};
  for (const auto& [kind, model] : kinds) {
    EXPECT_TRUE(fs::is_directory(kRoot / "planning/robots" / kind)) << kind;
    EXPECT_TRUE(fs::is_directory(kRoot / "dynamics" / model)) << model;
    EXPECT_TRUE(fs::is_directory(kRoot / "tests/robots" / kind)) << kind;
  }
  // The short names the kinds once had in file and type names.
  const std::regex old_names(R"(\b(DiffDrive\w*|diff_drive\w*|Hexapod[A-Z]\w*|kHexapod\w*|FlexibleArm\w*|Arm(Response|Simulation|Data|Objective|Sensitivities|OutputOptions)\b))");
  for (const std::string& file : filesBelow({"dynamics", "integrators", "planning", "apps", "python", "tests", "bench", "fuzz"}, kCode)) {
    if (file == "tests/project/architecture_test.cpp") continue;  // the pattern itself
    const std::string text = readText(kRoot / file);
    std::smatch m;
    EXPECT_FALSE(std::regex_search(text, m, old_names)) << file << ": " << m[0];
    EXPECT_EQ(file.find("diff_drive"), std::string::npos) << file;
  }
}

TEST(Architecture, CommentsAndResultsCiteNothingOutsideTheRepository) {
  // Papers are named by author and year; equations and sections by what they say.
  const std::regex outside(
      R"((\bseed (paper )?0\d\d\b|\bseed eq|\bseed §|\bissue #?\d|/work/|/home/|\bthis (2-core )?machine\b|\bthis round\b|\bthis session\b))",
      std::regex::icase);
  std::vector<std::string> files = filesBelow(kSourceFolders, kCode);
  for (const std::string& f : filesBelow({"tests", "bench", "fuzz", "scripts", "problems", "cmake"}, {".cpp", ".hpp", ".sh", ".yaml", ".txt", ".py"}))
    files.push_back(f);
  for (const std::string& f : filesBelow({"results", "docs"}, {".md", ".txt", ".json", ".csv"})) files.push_back(f);
  for (const std::string& file : files) {
    if (file == "tests/project/architecture_test.cpp") continue;
    const std::string text = readText(kRoot / file);
    std::smatch m;
    EXPECT_FALSE(std::regex_search(text, m, outside)) << file << ": \"" << m[0] << "\"";
  }
}

}  // namespace
