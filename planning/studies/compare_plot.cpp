// The gnuplot figures of a comparison: convergence (best feasible objective so far over model
// evaluations and over wall time, median and min-max band per optimizer) and the performance
// profile, with their .dat files.
#include "planning/studies/compare.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "planning/output/gnuplot.hpp"
#include "planning/studies/compare_internal.hpp"

namespace flexplan {
namespace fs = std::filesystem;
using compare_detail::median;

// ------------------------------------------------------------------------------------- plots
// As run_output.cpp: one script, compare.gp, with an `if (figure eq ...)` block per figure, run
// once per figure so that one failing figure does not cost the others.

namespace {

constexpr std::array<const char*, 8> kColours{"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                              "#9467bd", "#8c564b", "#e377c2", "#17becf"};

const char* colour(std::size_t s) { return kColours[s % kColours.size()]; }

/// gnuplot reads "NaN" as an undefined value and breaks the line there.
std::string gpNumber(double v) {
  return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string("NaN");
}

struct BandRow {
  double x, median, low, high;
};

/// Best feasible objective so far of one run after x (evaluations or seconds): the last trace
/// point at or before x (held after the run ended), +inf before the first feasible point.
double bestAt(const CompareRun& run, double x, bool time_axis) {
  double best = kInfinity;
  for (const CompareTracePoint& p : run.trace) {
    if ((time_axis ? p.elapsed_s : double(p.evaluations)) > x) break;
    best = p.objective;
  }
  return best;
}

/// Median over the runs of one optimizer (+inf while half of them have no feasible point) and
/// min–max over the runs that have one, at every point where one of them changes, as a
/// staircase (each x twice: the value before and after).
std::vector<BandRow> band(const std::vector<const CompareRun*>& runs, bool time_axis) {
  std::set<double> grid;
  for (const CompareRun* run : runs) {
    for (const CompareTracePoint& p : run->trace)
      grid.insert(time_axis ? p.elapsed_s : double(p.evaluations));
    grid.insert(time_axis ? run->elapsed_s : double(run->evaluations));
  }
  std::erase_if(grid, [](double x) { return !(x > 0); });  // log axes
  std::vector<BandRow> rows;
  for (double x : grid) {
    std::vector<double> values;
    double low = kInfinity, high = -kInfinity;
    for (const CompareRun* run : runs) {
      values.push_back(bestAt(*run, x, time_axis));
      if (std::isfinite(values.back()))
        low = std::min(low, values.back()), high = std::max(high, values.back());
    }
    const BandRow row{x, median(values), low, high};
    if (!rows.empty()) rows.push_back({x, rows.back().median, rows.back().low, rows.back().high});
    rows.push_back(row);
  }
  return rows;
}

using Figure = GnuplotFigure;

std::vector<std::vector<const CompareRun*>> runsByOptimizer(const CompareReport& report) {
  std::vector<std::vector<const CompareRun*>> out(report.options.optimizers.size());
  for (const CompareRun& run : report.runs) {
    const auto& names = report.options.optimizers;
    const auto it = std::find(names.begin(), names.end(), run.optimizer);
    if (it != names.end()) out[std::size_t(it - names.begin())].push_back(&run);
  }
  return out;
}

int feasibleRuns(const std::vector<const CompareRun*>& runs) {
  return int(std::count_if(runs.begin(), runs.end(),
                           [](const CompareRun* r) { return !r->trace.empty(); }));
}

/// Writes <name>.dat (one block per optimizer) and returns the figure; empty when nothing is
/// feasible.
Figure convergenceFigure(const fs::path& dir, const CompareReport& report, bool time_axis) {
  const std::string name =
      time_axis ? "compare_convergence_time" : "compare_convergence_evaluations";
  const auto groups = runsByOptimizer(report);
  fmt::memory_buffer data;
  std::string clauses;
  double top = -kInfinity, bottom = kInfinity;
  const std::string file = gpString(name + ".dat");
  for (std::size_t s = 0; s < groups.size(); ++s) {
    const std::vector<BandRow> rows =
        groups[s].empty() ? std::vector<BandRow>{} : band(groups[s], time_axis);
    fmt::format_to(std::back_inserter(data), "# {}: x median min max\n",
                   report.options.optimizers[s]);
    for (const BandRow& r : rows) {
      fmt::format_to(std::back_inserter(data), "{} {} {} {}\n", gpNumber(r.x), gpNumber(r.median),
                     gpNumber(r.low), gpNumber(r.high));
      if (std::isfinite(r.low)) top = std::max(top, r.high), bottom = std::min(bottom, r.low);
    }
    if (rows.empty()) fmt::format_to(std::back_inserter(data), "NaN NaN NaN NaN\n");
    fmt::format_to(std::back_inserter(data), "\n\n");  // the end of a gnuplot data block (index)
    const int feasible = feasibleRuns(groups[s]);
    if (feasible == 0) continue;
    clauses += fmt::format(
        "{}{} index {} using 1:3:4 with filledcurves fc rgb \"{}\" fs transparent solid 0.18 "
        "noborder notitle, "
        "{} index {} using 1:2 with lines lw 2 lc rgb \"{}\" title {}",
        clauses.empty() ? "" : ", ", file, s, colour(s), file, s, colour(s),
        gpString(fmt::format("{} ({} of {} runs feasible)", report.options.optimizers[s], feasible,
                             groups[s].size())));
  }
  writeFileAtomic(dir, name + ".dat", fmt::to_string(data));
  if (clauses.empty()) return {};
  std::string script = "  set grid\n  set logscale x\n  set key outside bottom center horizontal\n";
  if (bottom > 0 && top > 20 * bottom)
    script += "  set logscale y\n";  // only where it spans decades
  script += time_axis ? "  set xlabel \"wall time [s]\"\n" : "  set xlabel \"model evaluations\"\n";
  script += "  set ylabel \"best feasible objective so far\"\n";
  script +=
      "  set title \"Convergence: median over all runs (line; none while half have no feasible "
      "point),\\n"
      "min-max over the runs with a feasible point (band)\"\n";
  script += "  plot " + clauses + "\n";
  return {name, script};
}

Figure profileFigure(const fs::path& dir, const CompareReport& report) {
  const PerformanceProfile p = performanceProfile(report);
  if (p.instances.empty()) return {};
  double tau_max = 2.0;
  for (Eigen::Index i = 0; i < p.ratio.size(); ++i)
    if (std::isfinite(p.ratio(i))) tau_max = std::max(tau_max, 1.2 * p.ratio(i));
  fmt::memory_buffer data;
  std::string clauses;
  for (std::size_t s = 0; s < p.optimizers.size(); ++s) {
    std::set<double> steps{1.0};
    for (Eigen::Index k = 0; k < p.ratio.cols(); ++k)
      if (std::isfinite(p.ratio(Eigen::Index(s), k))) steps.insert(p.ratio(Eigen::Index(s), k));
    fmt::format_to(std::back_inserter(data), "# {}: tau P(ratio <= tau)\n", p.optimizers[s]);
    double previous = 0.0;
    for (double tau : steps) {
      const double value = p.fraction(int(s), tau);
      if (tau > 1.0)
        fmt::format_to(std::back_inserter(data), "{} {}\n", gpNumber(tau), gpNumber(previous));
      fmt::format_to(std::back_inserter(data), "{} {}\n", gpNumber(tau), gpNumber(value));
      previous = value;
    }
    fmt::format_to(std::back_inserter(data), "{} {}\n\n\n", gpNumber(tau_max), gpNumber(previous));
    // Dashes tell apart the curves that coincide (several optimizers often share a level).
    clauses += fmt::format("{}{} index {} using 1:2 with lines lw 2 dt {} lc rgb \"{}\" title {}",
                           s ? ", " : "", gpString("compare_profile.dat"), s, s % 5 + 1, colour(s),
                           gpString(p.optimizers[s]));
  }
  writeFileAtomic(dir, "compare_profile.dat", fmt::to_string(data));
  std::string script =
      "  set grid\n  set logscale x 2\n  set key outside bottom center horizontal\n";
  script += fmt::format("  set xrange [1:{}]\n  set yrange [0:1.05]\n", gpNumber(tau_max));
  script +=
      "  set xlabel \"performance ratio tau (evaluations to target / fewest of all optimizers)\"\n";
  script +=
      fmt::format("  set ylabel \"share of the {} runs with ratio <= tau\"\n", p.instances.size());
  script += fmt::format(
      "  set title {}\n",
      gpString(fmt::format(
          "Performance profile (target: feasible and within {:g} % of the best known objective)",
          100 * report.options.tolerance)));
  script += "  plot " + clauses + "\n";
  return {"compare_profile", script};
}

}  // namespace

std::vector<GnuplotFigure> compare_detail::compareFigures(const fs::path& dir,
                                                          const CompareReport& report) {
  return {convergenceFigure(dir, report, false), convergenceFigure(dir, report, true),
          profileFigure(dir, report)};
}

}  // namespace flexplan
