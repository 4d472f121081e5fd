// Sweep axes and cases: --grid arguments (value lists, LO:HI:N[:log] ranges), the cases of the
// axes (Cartesian product or zip) and SweepOptions::validate.
#include "planning/studies/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "planning/studies/sweep_internal.hpp"

namespace flexplan {

// =============================================================================================
// --grid arguments

namespace {

constexpr int kMaxCases = 100000;  // every case's resolved document is kept in memory
constexpr int kMaxJobs = 256;

std::string trimmedText(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

/// Splits at `separator` outside [], {} and quotes, so YAML flow values stay whole.
std::vector<std::string> splitTopLevel(const std::string& text, char separator) {
  std::vector<std::string> parts(1);
  int depth = 0;
  char quote = 0;
  for (char c : text) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    } else if (c == separator && depth == 0) {
      parts.emplace_back();
      continue;
    }
    parts.back() += c;
  }
  return parts;
}

}  // namespace

std::optional<double> sweep_detail::parseNumber(const std::string& text) {
  const std::string t = trimmedText(text);
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

namespace {

using sweep_detail::parseNumber;

[[noreturn]] void badGrid(const std::string& argument, const std::string& what) {
  throw std::invalid_argument(fmt::format("--grid '{}': {}", argument, what));
}

/// 12 significant digits: 0.1:0.3:3 gives 0.2, not 0.20000000000000001.
std::string rangeValue(double v) { return fmt::format("{:.12g}", v); }

SweepAxis parseRange(const std::string& argument, const std::string& key,
                     const std::vector<std::string>& parts) {
  const char* expected = "expected KEY=LO:HI:N or KEY=LO:HI:N:log";
  if (parts.size() != 3 && parts.size() != 4)
    badGrid(argument, fmt::format("{}, got {} ':'-separated fields", expected, parts.size()));
  const std::optional<double> lo = parseNumber(parts[0]), hi = parseNumber(parts[1]);
  if (!lo)
    badGrid(argument, fmt::format("{}; LO must be a finite number, got '{}'", expected, parts[0]));
  if (!hi)
    badGrid(argument, fmt::format("{}; HI must be a finite number, got '{}'", expected, parts[1]));
  const std::optional<double> n = parseNumber(parts[2]);
  if (!n || *n != std::floor(*n) || *n < 2 || *n > kMaxCases)
    badGrid(argument, fmt::format("{}; N must be an integer in [2, {}], got '{}'", expected,
                                  kMaxCases, parts[2]));
  const bool log = parts.size() == 4;
  if (log && trimmedText(parts[3]) != "log")
    badGrid(argument,
            fmt::format("{}; the fourth field must be 'log', got '{}'", expected, parts[3]));
  if (log && !(*lo > 0 && *hi > 0))
    badGrid(argument,
            fmt::format("a log range needs LO > 0 and HI > 0, got LO = {} and HI = {}", *lo, *hi));

  SweepAxis axis;
  axis.key = key;
  axis.spacing = log ? SweepAxis::Spacing::Log : SweepAxis::Spacing::Linear;
  const int count = static_cast<int>(*n);
  for (int i = 0; i < count; ++i) {
    const double t = static_cast<double>(i) / (count - 1);
    double v =
        log ? std::exp(std::log(*lo) + t * (std::log(*hi) - std::log(*lo))) : *lo + t * (*hi - *lo);
    if (i == 0) v = *lo;  // both ends exactly as given
    if (i == count - 1) v = *hi;
    axis.values.push_back(rangeValue(v));
  }
  return axis;
}

}  // namespace

SweepAxis parseGridArgument(const std::string& argument) {
  const auto equals = argument.find('=');
  if (equals == std::string::npos)
    badGrid(argument, "expected KEY=V1,V2,..., KEY=LO:HI:N or KEY=LO:HI:N:log (no '=')");
  const std::string key = trimmedText(argument.substr(0, equals));
  const std::string spec = argument.substr(equals + 1);
  if (key.empty()) badGrid(argument, "the key path before '=' is empty");
  if (trimmedText(spec).empty()) badGrid(argument, "no values after '='");

  const std::vector<std::string> items = splitTopLevel(spec, ',');
  if (items.size() == 1) {
    const std::vector<std::string> fields = splitTopLevel(spec, ':');
    if (fields.size() > 1) return parseRange(argument, key, fields);
  }
  SweepAxis axis;
  axis.key = key;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string value = trimmedText(items[i]);
    if (value.empty())
      badGrid(argument, fmt::format("value {} of {} is empty", i + 1, items.size()));
    axis.values.push_back(value);
  }
  return axis;
}

// =============================================================================================
// Cases and options

namespace {

std::string caseId(int index, int total) {
  int digits = 1;
  for (int t = std::max(total - 1, 0); t >= 10; t /= 10) ++digits;
  return fmt::format("{:0{}}", index, std::max(4, digits));
}

std::string lengths(const std::vector<SweepAxis>& axes) {
  std::string s;
  for (const SweepAxis& a : axes)
    s += fmt::format("{}{} ({})", s.empty() ? "" : ", ", a.values.size(), a.key);
  return s;
}

}  // namespace

std::vector<SweepCase> sweepCases(const std::vector<SweepAxis>& axes, bool zip) {
  if (axes.empty()) throw std::invalid_argument("sweep: no --grid axis given");
  long long total = zip ? static_cast<long long>(axes.front().values.size()) : 1;
  for (const SweepAxis& a : axes) {
    if (a.values.empty()) throw std::invalid_argument(fmt::format("--grid {}: no values", a.key));
    if (zip && a.values.size() != axes.front().values.size())
      throw std::invalid_argument(fmt::format(
          "--zip: every --grid needs the same number of values, got {}", lengths(axes)));
    if (!zip) total *= static_cast<long long>(a.values.size());
    if (total > kMaxCases)
      throw std::invalid_argument(
          fmt::format("sweep: more than {} cases ({})", kMaxCases, lengths(axes)));
  }
  std::vector<SweepCase> cases(static_cast<std::size_t>(total));
  for (int index = 0; index < static_cast<int>(total); ++index) {
    SweepCase& c = cases[static_cast<std::size_t>(index)];
    c.index = index;
    c.id = caseId(index, static_cast<int>(total));
    c.values.resize(axes.size());
    // Product: mixed-radix digits of the index, the last axis fastest.
    long long rest = index;
    for (std::size_t j = axes.size(); j-- > 0;) {
      const auto len = static_cast<long long>(axes[j].values.size());
      const long long digit = zip ? index : rest % len;
      if (!zip) rest /= len;
      c.values[j] = axes[j].values[static_cast<std::size_t>(digit)];
    }
    for (std::size_t j = 0; j < axes.size(); ++j)
      c.overrides.push_back(axes[j].key + "=" + c.values[j]);
  }
  return cases;
}

void SweepOptions::validate() const {
  std::set<std::string> keys;
  for (const SweepAxis& a : axes) {
    if (a.key.empty()) throw std::invalid_argument("--grid: an axis has an empty key path");
    if (!keys.insert(a.key).second)
      throw std::invalid_argument(
          fmt::format("--grid {}: the key is swept twice; give its values in one --grid", a.key));
  }
  sweepCases(axes, zip);  // no axes, empty axes, zip lengths, size
  if (jobs < 1 || jobs > kMaxJobs)
    throw std::invalid_argument(
        fmt::format("-j: expected a number of jobs in [1, {}], got {}", kMaxJobs, jobs));
}

}  // namespace flexplan
