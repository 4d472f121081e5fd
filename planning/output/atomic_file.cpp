#include "planning/output/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace flexplan {
namespace fs = std::filesystem;

void writeFileAtomic(const fs::path& dir, const std::string& name, const std::string& content) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", dir.string(), ec.message()));
  const fs::path target = dir / name;
  fs::path tmp = target;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    const int error = errno;  // what the failing write said (ENOSPC, EFBIG, ENOENT)
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw std::runtime_error(fmt::format("cannot write {}: {}", tmp.string(), std::strerror(error)));
    }
  }
  // rename() replaces the target in one step on POSIX: readers see the old or the new file.
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error(fmt::format("cannot rename {} to {}: {}", tmp.string(),
                                         target.string(), ec.message()));
  }
}

}  // namespace flexplan
