#include "planning/output/gnuplot.hpp"

#include "planning/output/atomic_file.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace flexplan {
namespace fs = std::filesystem;

std::string shellQuoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string gpString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

std::string gnuplotCommand() {
  const char* env = std::getenv("FLEXPLAN_GNUPLOT");
  return env && *env ? env : "gnuplot";
}

std::pair<int, std::string> runCommand(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return {-1, "cannot start a shell"};
  std::string output;
  std::array<char, 512> buffer{};
  while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  return {status, output};
}

bool gnuplotFound(const std::string& gnuplot) {
  return runCommand("command -v " + shellQuoted(gnuplot)).first == 0;
}

std::optional<std::string> renderGnuplotPng(const fs::path& dir, const std::string& gnuplot,
                                            const std::string& script, const std::string& png,
                                            const std::string& figure) {
  const std::string selector =
      figure.empty() ? "" : "-e " + shellQuoted(fmt::format("figure='{}'", figure)) + " ";
  const auto [status, output] = runCommand(fmt::format(
      "cd {} && {} {}{}", shellQuoted(dir.string()), shellQuoted(gnuplot), selector, script));
  std::error_code ec;
  if (status == 0 && fs::exists(dir / (png + ".tmp"))) {
    fs::rename(dir / (png + ".tmp"), dir / png, ec);
    if (!ec) return std::nullopt;
  }
  fs::remove(dir / (png + ".tmp"), ec);
  return output;
}

void GnuplotScriptOptions::validate() const {
  if (file.empty() || file.find('/') != std::string::npos)
    throw std::invalid_argument(fmt::format(
        "gnuplot script options: file must be a non-empty name without '/', got \"{}\"", file));
  for (std::size_t start = 0; start < header.size();) {
    const std::size_t end = header.find('\n', start);
    if (header[start] != '#' || end == std::string::npos)
      throw std::invalid_argument(fmt::format(
          "gnuplot script options ({}): header must be lines \"# ...\\n\", got \"{}\"", file,
          header.substr(start, end == std::string::npos ? std::string::npos : end - start)));
    start = end + 1;
  }
}

std::string gnuplotFigureBlock(const GnuplotFigure& f, const std::string& block_setup) {
  return fmt::format(
      "if (figure eq \"all\" || figure eq {0}) {{\n  reset\n{5}"
      "  set terminal pngcairo noenhanced size {3},{4} font \"sans,10\"\n  set output {1}\n{2}  "
      "unset output\n}}\n",
      gpString(f.name), gpString(f.name + ".png.tmp"), f.script, f.width, f.height, block_setup);
}

namespace {

/// Without the trailing newlines and blanks gnuplot ends its messages with.
std::string withoutTrailingSpace(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

PlotReport drawGnuplotFigures(const fs::path& dir, const GnuplotScriptOptions& options,
                              std::vector<GnuplotFigure> figures) {
  options.validate();
  PlotReport report;
  std::erase_if(figures, [](const GnuplotFigure& f) { return f.name.empty(); });
  if (figures.empty()) return report;
  std::string script = options.header + "if (!exists(\"figure\")) figure = \"all\"\n";
  for (const GnuplotFigure& f : figures) script += gnuplotFigureBlock(f, options.block_setup);
  writeFileAtomic(dir, options.file, script);

  const std::string gnuplot = gnuplotCommand();
  if (!gnuplotFound(gnuplot)) {
    report.warnings.push_back(fmt::format("{} not found: no plots written", gnuplot));
    return report;
  }
  for (const GnuplotFigure& f : figures) {
    const std::string png = f.name + ".png";
    if (const auto failure = renderGnuplotPng(dir, gnuplot, options.file, png, f.name))
      report.warnings.push_back(
          fmt::format("gnuplot failed on {}: {}", png, withoutTrailingSpace(*failure)));
    else
      report.files.push_back(png);
  }
  return report;
}

}  // namespace flexplan
