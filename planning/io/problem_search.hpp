#pragma once
// Finding problem files: by path, or by name in a list of search directories.
#include <string>
#include <vector>

namespace flexplan {

/// `name_or_path` if it names an existing file, else the first "<dir>/<name>.yaml" in
/// `search_dirs`. Throws std::runtime_error listing the places searched and the names available.
std::string findProblem(const std::string& name_or_path,
                        const std::vector<std::string>& search_dirs);

/// Where findProblem looks, in order: the entries of $FLEXPLAN_PROBLEMS_PATH (colon-separated,
/// empty entries skipped), then "problems" (relative to the working directory), then
/// `built_in_dirs` (the caller's compile-time source and install directories).
std::vector<std::string> problemSearchDirs(const std::vector<std::string>& built_in_dirs);

/// Names (file stems) of the *.yaml files in `search_dirs`, sorted, without duplicates.
std::vector<std::string> listProblems(const std::vector<std::string>& search_dirs);

}  // namespace flexplan
