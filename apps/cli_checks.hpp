#pragma once
// Command-line value checks with short messages. CLI11's own PositiveNumber / NonNegativeNumber
// print their range with std::to_string, i.e. the largest double as 309 digits; these say
// "expected a number > 0, got -1". They run on the text, before CLI11 converts it, so they also
// catch "-1" given to an unsigned option (which would wrap to 18446744073709551615).
#include <CLI/CLI.hpp>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace flexplan::cli {

/// A number > 0 (finite).
CLI::Validator positiveNumber();
/// A number >= 0 (finite).
CLI::Validator nonNegativeNumber();
/// A number in [lo, hi].
CLI::Validator numberIn(double lo, double hi);
/// Text with something other than blanks ("" and " " are refused, not taken as "not given").
CLI::Validator notBlank();

/// A comma-separated list as one argument ("--at 0.2,0.8,0.6"; repeating the option appends).
/// CLI11's own delimiter drops empty entries, so "ga," meant one name and "0.1,,0.3" two
/// numbers; these split the text themselves and refuse an empty entry ("expected a value in
/// every entry") and, for numbers, text that is not one (nan and inf pass: the command that
/// uses the values decides on them).
CLI::Option* addNumberList(CLI::App* cmd, const std::string& name, std::vector<double>& values,
                           const std::string& help);
CLI::Option* addNameList(CLI::App* cmd, const std::string& name, std::vector<std::string>& values,
                         const std::string& help);

/// The arguments of the options given to `cmd`, as typed, by long name ("--to" -> "2.0,0.9";
/// a repeated option's arguments joined by ',').
std::map<std::string, std::string> typedArguments(const CLI::App& cmd);

/// Edits (insertions, deletions, substitutions, swaps of neighbours) that turn `a` into `b`.
std::size_t editDistance(const std::string& a, const std::string& b);
/// The name of `names` nearest to `typed`, if close enough to be a typo of it (at most 2 edits,
/// and fewer edits than half its length); else empty.
std::string nearestName(const std::string& typed, const std::vector<std::string>& names);
/// When the first argument is not an option and names none of `app`'s subcommands: "unknown
/// command 'slove' (expected one of: list, check, ...); did you mean 'solve'?". Else empty.
std::string unknownSubcommand(const CLI::App& app, int argc, const char* const* argv);

}  // namespace flexplan::cli
