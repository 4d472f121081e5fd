#pragma once
// Files that are either whole or absent: what every writer of run, compare and sweep folders
// uses, so that an interrupted run never leaves a half-written file.
#include <filesystem>
#include <string>

namespace flexplan {

/// Writes `content` to dir/name through dir/name.tmp and a rename; creates dir. Throws
/// std::runtime_error naming the file when it cannot be written.
void writeFileAtomic(const std::filesystem::path& dir, const std::string& name,
                     const std::string& content);

}  // namespace flexplan
