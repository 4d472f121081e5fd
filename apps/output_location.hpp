#pragma once
// The output folder of a command (run folder, compare or sweep folder), made ready BEFORE any
// work: an hour of optimization must never be lost because the folder could not be created at
// the end. prepareOutputFolder() creates the folder, proves it writable and takes an exclusive
// lock on it, so two runs writing the same folder at once are refused instead of silently
// replacing each other's files. All failures are bad input (UsageError, exit 2).
#include <filesystem>
#include <string>

namespace flexplan::cli {

/// A created, writable output folder, locked (flock on the folder) for as long as this object
/// lives. Move-only.
class OutputFolder {
 public:
  OutputFolder() = default;
  OutputFolder(std::filesystem::path path, int lock_fd)
      : path_(std::move(path)), lock_fd_(lock_fd) {}
  ~OutputFolder();
  OutputFolder(OutputFolder&& other) noexcept;
  OutputFolder& operator=(OutputFolder&& other) noexcept;
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int lock_fd_ = -1;
};

/// Creates `path` (and its parents) if needed and locks it. `option` names where the path came
/// from in messages ("--out", or "name" for the default results/<name>/...). Throws UsageError
/// when the path is an existing file, cannot be created or written, or another flexplan process
/// holds the lock.
OutputFolder prepareOutputFolder(const std::filesystem::path& path, const std::string& option);

/// The output folder of a verb's run, prepared as above: `out` (--out) when given, else
/// results/<problem>/<leaf> with ':' written as '_' (an optimizer name such as nlopt:LN_COBYLA).
OutputFolder prepareRunFolder(const std::string& out, const std::string& problem,
                              const std::string& leaf);

}  // namespace flexplan::cli
