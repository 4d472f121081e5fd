#pragma once
// Command-line value checks with short messages. CLI11's own PositiveNumber / NonNegativeNumber
// print their range with std::to_string, i.e. the largest double as 309 digits; these say
// "expected a number > 0, got -1". They run on the text, before CLI11 converts it, so they also
// catch "-1" given to an unsigned option (which would wrap to 18446744073709551615).
#include <CLI/CLI.hpp>
#include <string>

namespace flexplan::cli {

/// A number > 0 (finite).
CLI::Validator positiveNumber();
/// A number >= 0 (finite).
CLI::Validator nonNegativeNumber();
/// A number in [lo, hi].
CLI::Validator numberIn(double lo, double hi);
/// Text with something other than blanks ("" and " " are refused, not taken as "not given").
CLI::Validator notBlank();

}  // namespace flexplan::cli
