#include "cli_checks.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>

namespace flexplan::cli {
namespace {

std::optional<double> parse(const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

/// A validator accepting finite numbers for which `ok` holds; `what` completes "expected a number".
CLI::Validator numberCheck(const std::string& what, std::function<bool(double)> ok) {
  return CLI::Validator(
      [what, ok](std::string& text) -> std::string {
        const std::optional<double> v = parse(text);
        if (v && ok(*v)) return {};
        return fmt::format("expected a number{}, got \"{}\"", what, text);
      },
      "NUMBER" + what);
}

}  // namespace

CLI::Validator positiveNumber() {
  return numberCheck(" > 0", [](double v) { return v > 0.0; });
}

CLI::Validator nonNegativeNumber() {
  return numberCheck(" >= 0", [](double v) { return v >= 0.0; });
}

CLI::Validator numberIn(double lo, double hi) {
  return numberCheck(fmt::format(" in [{:g}, {:g}]", lo, hi),
                     [lo, hi](double v) { return v >= lo && v <= hi; });
}

CLI::Validator notBlank() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.find_first_not_of(" \t\n") != std::string::npos) return {};
        return fmt::format("expected a name, got \"{}\"", text);
      },
      "NAME");
}

}  // namespace flexplan::cli
