#include "planning/spec/problem_file_error.hpp"

#include <utility>

namespace flexplan {
namespace {

std::string formatMessage(const std::string& file, int line, int column, const std::string& path,
                          const std::string& detail) {
  std::string out = file;
  // append(), not "lit" + std::string&&: GCC 12 -O3 reports a false -Wrestrict on that form.
  if (line > 0) out.append(":").append(std::to_string(line)).append(":").append(std::to_string(column));
  out += ": ";
  if (!path.empty()) out.append(path).append(": ");
  return out + detail;
}

}  // namespace

ProblemFileError::ProblemFileError(std::string file_name, int line_number, int column_number,
                                   std::string path, std::string message)
    : std::runtime_error(formatMessage(file_name, line_number, column_number, path, message)),
      file(std::move(file_name)),
      line(line_number),
      column(column_number),
      key_path(std::move(path)),
      detail(std::move(message)) {}

}  // namespace flexplan
