#include "apps/output_location.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <system_error>
#include <utility>

#include "apps/commands.hpp"

namespace flexplan::cli {
namespace fs = std::filesystem;

OutputFolder::~OutputFolder() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

OutputFolder::OutputFolder(OutputFolder&& other) noexcept
    : path_(std::move(other.path_)), lock_fd_(std::exchange(other.lock_fd_, -1)) {}

OutputFolder& OutputFolder::operator=(OutputFolder&& other) noexcept {
  if (this != &other) {
    if (lock_fd_ >= 0) ::close(lock_fd_);
    path_ = std::move(other.path_);
    lock_fd_ = std::exchange(other.lock_fd_, -1);
  }
  return *this;
}

namespace {

[[noreturn]] void refuse(const std::string& option, const fs::path& path, const std::string& why) {
  throw UsageError(fmt::format("{} {}: {}", option, path.string(), why));
}

/// The first existing ancestor that is not a directory, if any ("results/x" under a file
/// "results").
fs::path fileInTheWay(const fs::path& path) {
  for (fs::path p = path; !p.empty() && p != p.root_path(); p = p.parent_path()) {
    std::error_code ec;
    const fs::file_status s = fs::status(p, ec);
    if (fs::exists(s)) return fs::is_directory(s) ? fs::path() : p;
  }
  return {};
}

}  // namespace

OutputFolder prepareOutputFolder(const fs::path& path, const std::string& option) {
  // A file-size limit (ulimit -f) must fail the write it stops, reported like a full disk, not
  // kill the process with SIGXFSZ before the other files are written.
  std::signal(SIGXFSZ, SIG_IGN);
  if (path.empty()) refuse(option, path, "expected a folder, got an empty path");
  if (const fs::path file = fileInTheWay(path); !file.empty()) {
    refuse(option, path,
           file == path ? "expected a folder, but it is an existing file"
                        : fmt::format("cannot create the folder: {} is a file", file.string()));
  }
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) refuse(option, path, "cannot create the folder: " + ec.message());
  if (::access(path.c_str(), W_OK) != 0)
    refuse(option, path, std::string("the folder is not writable: ") + std::strerror(errno));
  // The lock is on the folder itself, so it leaves no file behind and dies with the process.
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) refuse(option, path, std::string("cannot open the folder: ") + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd);
    refuse(option, path,
           error == EWOULDBLOCK
               ? "another flexplan run is writing this folder; choose another --out"
               : std::string("cannot lock the folder: ") + std::strerror(error));
  }
  return OutputFolder(path, fd);
}

OutputFolder prepareRunFolder(const std::string& out, const std::string& problem,
                              const std::string& leaf) {
  if (!out.empty()) return prepareOutputFolder(out, "--out");
  std::string safe = leaf;
  std::replace(safe.begin(), safe.end(), ':', '_');
  return prepareOutputFolder(fs::path("results") / problem / safe, "run folder (from the problem's name)");
}

}  // namespace flexplan::cli
