// libFuzzer target: the problem-file loader and --set overrides (loadProblemText), the code that
// reads untrusted text. The input is a YAML document, optionally followed by NUL-separated
// override texts ("key.path=value"), as flexplan gets them from a file and its command line.
//
// Contract checked: any input either loads or throws ProblemFileError (bad input, exit 2). Any
// other exception, a crash, a leak, an overflow or undefined behaviour is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t end = input.find('\0', begin);
    parts.push_back(
        input.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  const std::vector<std::string> overrides(parts.begin() + 1, parts.end());
  try {
    flexplan::loadProblemText(parts.front(), "fuzz.yaml", overrides);
  } catch (const flexplan::ProblemFileError&) {
    // bad input, reported: the expected outcome for most inputs
  } catch (const std::exception& e) {
    std::cerr << "problem loader threw something other than ProblemFileError: " << e.what() << "\n";
    std::abort();
  }
  return 0;
}
