#pragma once
// The error of a malformed problem document: where (file, line, column, or the --set that wrote
// it) and which key path, with the message. Thrown by the schema readers and the loader.
#include <stdexcept>
#include <string>

namespace flexplan {

/// A problem file that cannot be used. what() reads like a compiler message:
///   problems/x.yaml:12:7: robot.links[1].elements: expected an integer >= 1, got "abc"
/// Errors caused by a --set override have file "--set" and line = column = 0, and the detail
/// names the override.
class ProblemFileError : public std::runtime_error {
 public:
  ProblemFileError(std::string file_name, int line_number, int column_number, std::string path,
                   std::string message);

  std::string file;      ///< source name (file path, or "--set")
  int line = 0;          ///< 1-based; 0 when there is no position (overrides, unreadable file)
  int column = 0;        ///< 1-based; 0 when there is no position
  std::string key_path;  ///< e.g. "robot.links[1].elements"; empty for document-level errors
  std::string detail;    ///< the message without location and key path
};

}  // namespace flexplan
