#pragma once
// gnuplot from the run, compare and sweep folders: quoting, running the program and drawing a
// set of PNG figures from one script.
//
// A multi-figure script holds every figure in an `if (figure eq "<name>")` block and is run once
// per figure (`gnuplot -e "figure='<name>'" <script>`), so that one failing figure (gnuplot
// stops a script at its first error) does not cost the others; `gnuplot <script>` in the folder
// redraws them all. Each figure is drawn into "<name>.png.tmp" and renamed to "<name>.png" only
// when gnuplot succeeded, so a folder never holds a half-drawn PNG.
//
// The gnuplot program is $FLEXPLAN_GNUPLOT when set and non-empty, else "gnuplot" on the PATH.
// A missing or failing gnuplot is a warning in the PlotReport, never an exception.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace flexplan {

/// What a plotting step drew and why some plots are missing.
struct PlotReport {
  std::vector<std::string> files;     ///< PNG names written into dir
  std::vector<std::string> warnings;  ///< why some or all plots are missing
};

/// `s` single-quoted for the POSIX shell (a ' inside becomes '\'').
std::string shellQuoted(const std::string& s);

/// `s` as a double-quoted gnuplot string: " and \ are backslash-escaped (gnuplot processes
/// escapes inside ""), a newline becomes a space (a gnuplot command ends at a newline).
std::string gpString(const std::string& s);

/// $FLEXPLAN_GNUPLOT when set and non-empty, else "gnuplot".
std::string gnuplotCommand();

/// Runs `command` through /bin/sh with stderr joined to stdout; returns (the pclose status,
/// the combined output). Status -1 when no shell could be started.
std::pair<int, std::string> runCommand(const std::string& command);

/// Whether `gnuplot` (a program name or path) is something the shell can run.
bool gnuplotFound(const std::string& gnuplot);

/// Runs `gnuplot` on dir/script in dir, with `figure='<figure>'` when `figure` is non-empty,
/// expecting it to draw dir/<png>.tmp; on success renames that to dir/<png> and returns
/// nullopt, else removes the .tmp and returns gnuplot's output (untrimmed).
std::optional<std::string> renderGnuplotPng(const std::filesystem::path& dir,
                                            const std::string& gnuplot, const std::string& script,
                                            const std::string& png, const std::string& figure);

/// One figure of a multi-figure script.
struct GnuplotFigure {
  std::string name;    ///< output file stem and `figure` selector; empty = no figure (skipped)
  std::string script;  ///< gnuplot commands (lines indented by two) that draw it
  int width = 900;     ///< pixels
  int height = 600;    ///< pixels
};

/// The multi-figure script file around the figures.
struct GnuplotScriptOptions {
  std::string file;         ///< script name in the folder, e.g. "plots.gp"
  std::string header;       ///< comment lines at the top, each "# ...\n"
  std::string block_setup;  ///< commands after `reset` in every figure block, e.g. a separator

  /// Throws std::invalid_argument: file non-empty without '/', header made of "#" lines.
  void validate() const;
};

/// `figure`'s `if (figure eq ...)` block: reset, block_setup, a pngcairo terminal of its size
/// writing "<name>.png.tmp", its script, unset output.
std::string gnuplotFigureBlock(const GnuplotFigure& figure, const std::string& block_setup);

/// Writes dir/<options.file> with every figure that has a name (header, a default
/// `figure = "all"`, one block each), then draws them one gnuplot run each. Returns the PNGs
/// drawn and a warning per figure gnuplot did not draw ("gnuplot failed on <png>: <output>"),
/// or the single warning "<gnuplot> not found: no plots written". Throws (std::runtime_error)
/// only when the script cannot be written, std::invalid_argument for invalid options.
PlotReport drawGnuplotFigures(const std::filesystem::path& dir, const GnuplotScriptOptions& options,
                              std::vector<GnuplotFigure> figures);

}  // namespace flexplan
