#include "planning/io/problem_search.hpp"

#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <system_error>

namespace flexplan {

std::vector<std::string> problemSearchDirs(const std::vector<std::string>& built_in_dirs) {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("FLEXPLAN_PROBLEMS_PATH")) {
    std::string rest = env;
    for (std::size_t colon; (colon = rest.find(':')) != std::string::npos; rest.erase(0, colon + 1))
      if (colon > 0) dirs.push_back(rest.substr(0, colon));
    if (!rest.empty()) dirs.push_back(rest);
  }
  dirs.push_back("problems");
  dirs.insert(dirs.end(), built_in_dirs.begin(), built_in_dirs.end());
  return dirs;
}

std::vector<std::string> listProblems(const std::vector<std::string>& search_dirs) {
  std::set<std::string> names;
  for (const std::string& dir : search_dirs) {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (entry.is_regular_file() && entry.path().extension() == ".yaml") {
        names.insert(entry.path().stem().string());
      }
    }
  }
  return {names.begin(), names.end()};
}

std::string findProblem(const std::string& name_or_path,
                        const std::vector<std::string>& search_dirs) {
  namespace fs = std::filesystem;
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  if (fs::is_directory(name_or_path)) {
    throw std::runtime_error("problem \"" + name_or_path + "\" is a directory; expected a problem file (.yaml) or a name");
  }
  std::string searched = name_or_path + " (as a path)";
  for (const std::string& dir : search_dirs) {
    const fs::path candidate = fs::path(dir) / (name_or_path + ".yaml");
    if (fs::is_regular_file(candidate)) return candidate.string();
    searched += ", " + candidate.string();
  }
  std::string available;
  for (const std::string& name : listProblems(search_dirs)) {
    available += (available.empty() ? "" : ", ") + name;
  }
  throw std::runtime_error("problem \"" + name_or_path + "\" not found; searched: " + searched +
                           "; available: " + (available.empty() ? "(none)" : available));
}

}  // namespace flexplan
