#include "apps/cli_checks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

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

/// The entries of one comma-separated argument, empty ones kept; `name` names the option.
std::vector<std::string> splitEntries(const std::string& name, const std::string& text) {
  std::vector<std::string> entries;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(',', begin);
    std::string entry =
        text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    if (entry.find_first_not_of(" \t\n") == std::string::npos) {
      throw CLI::ValidationError(
          name, fmt::format("expected a value in every entry, got \"{}\" (entry {} is empty)", text,
                            entries.size() + 1));
    }
    entries.push_back(std::move(entry));
    if (end == std::string::npos) return entries;
    begin = end + 1;
  }
}

/// A number as CLI11 reads one, but the whole text must be used.
double number(const std::string& name, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (text.find_first_not_of(" \t", used) == std::string::npos) return v;
  } catch (const std::exception&) {
  }
  throw CLI::ValidationError(name, fmt::format("expected a number, got \"{}\"", text));
}

}  // namespace

CLI::Option* addNumberList(CLI::App* cmd, const std::string& name, std::vector<double>& values,
                           const std::string& help) {
  return cmd
      ->add_option_function<std::vector<std::string>>(
          name,
          [name, &values](const std::vector<std::string>& args) {
            values.clear();
            for (const std::string& arg : args) {
              for (const std::string& entry : splitEntries(name, arg))
                values.push_back(number(name, entry));
            }
          },
          help)
      ->allow_extra_args(false)
      ->type_name("V1,V2,...");
}

CLI::Option* addNameList(CLI::App* cmd, const std::string& name, std::vector<std::string>& values,
                         const std::string& help) {
  return cmd
      ->add_option_function<std::vector<std::string>>(
          name,
          [name, &values](const std::vector<std::string>& args) {
            values.clear();
            for (const std::string& arg : args) {
              for (std::string& entry : splitEntries(name, arg)) values.push_back(std::move(entry));
            }
          },
          help)
      ->allow_extra_args(false)
      ->type_name("A,B,...");
}

std::map<std::string, std::string> typedArguments(const CLI::App& cmd) {
  std::map<std::string, std::string> typed;
  for (const CLI::Option* option : cmd.get_options()) {
    if (option->count() == 0 || option->get_lnames().empty()) continue;
    std::string text;
    for (const std::string& argument : option->results()) text += (text.empty() ? "" : ",") + argument;
    typed["--" + option->get_lnames().front()] = text;
  }
  return typed;
}

// The optimal string alignment distance: a swap of two neighbours ("slove") is one typo.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::string nearestName(const std::string& typed, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_distance = 3;  // more edits than 2 is another word, not a typo
  for (const std::string& name : names) {
    const std::size_t distance = editDistance(typed, name);
    if (distance < best_distance && 2 * distance < name.size()) {
      best = name;
      best_distance = distance;
    }
  }
  return best;
}

std::string unknownSubcommand(const CLI::App& app, int argc, const char* const* argv) {
  if (argc < 2 || argv[1][0] == '-') return {};
  const std::string typed = argv[1];
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->check_name(typed)) return {};
    names.push_back(sub->get_name());
  }
  std::string list;
  for (const std::string& name : names) list += (list.empty() ? "" : ", ") + name;
  const std::string nearest = nearestName(typed, names);
  return fmt::format("unknown command '{}' (expected one of: {}){}", typed, list,
                     nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest));
}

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
