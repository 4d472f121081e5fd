// sweep.png (--plot): the objective over one swept key (a line) or two (a heat map), drawn by
// gnuplot from sweep.gp and sweep_plot.dat, which stay in the sweep directory.
#include "planning/studies/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "planning/output/gnuplot.hpp"
#include "planning/io/run_output.hpp"
#include "planning/studies/sweep_internal.hpp"

namespace flexplan {
namespace fs = std::filesystem;
using sweep_detail::parseNumber;

// =============================================================================================
// sweep.png

namespace {

/// Positions of an axis's values on the plot: the numbers themselves when every value is one,
/// else 0, 1, 2, ... with the values as tick labels.
struct PlotAxis {
  const SweepAxis* axis = nullptr;
  std::size_t column = 0;  ///< index into SweepCase::values
  bool numeric = true;
  std::vector<double> position;  ///< per value
  double positionOf(const std::string& value) const {
    const auto it = std::find(axis->values.begin(), axis->values.end(), value);
    return position[static_cast<std::size_t>(it - axis->values.begin())];
  }
};

PlotAxis plotAxis(const std::vector<SweepAxis>& axes, std::size_t column) {
  PlotAxis p;
  p.axis = &axes[column];
  p.column = column;
  for (const std::string& v : p.axis->values) p.numeric = p.numeric && parseNumber(v).has_value();
  for (std::size_t i = 0; i < p.axis->values.size(); ++i)
    p.position.push_back(p.numeric ? *parseNumber(p.axis->values[i]) : static_cast<double>(i));
  return p;
}

std::string ticsCommand(const char* which, const PlotAxis& a) {
  if (a.numeric) return fmt::format("set {}tics\n", which);
  std::string tics;
  for (std::size_t i = 0; i < a.axis->values.size(); ++i)
    tics += fmt::format("{}{} {}", i ? ", " : "", gpString(a.axis->values[i]), i);
  return fmt::format("set {}tics ({})\n", which, tics);
}

/// Line: x, objective, success. Failed cases drawn as crosses.
std::string lineScript(const SweepReport& r, const PlotAxis& x, std::string& data) {
  bool any_failed = false;
  for (const SweepRow& row : r.rows) {
    if (!std::isfinite(row.objective)) continue;
    any_failed = any_failed || !row.success;
    data += fmt::format("{:.12g} {:.12g} {}\n", x.positionOf(row.sweep_case.values[x.column]),
                        row.objective, row.success ? 1 : 0);
  }
  std::string s =
      fmt::format("set xlabel {}\nset ylabel \"objective\"\nset grid\n", gpString(x.axis->key));
  s += ticsCommand("x", x);
  if (x.numeric) s += "set format x \"%g\"\nset autoscale xfix\nset offsets graph 0.03, graph 0.03\n";
  else s += fmt::format("set xrange [-0.5:{}]\n", x.axis->values.size() - 0.5);
  if (x.axis->spacing == SweepAxis::Spacing::Log) s += "set logscale x\n";
  s += "plot \"sweep_plot.dat\" using 1:($3 == 1 ? $2 : NaN) with linespoints pt 7 lw 2 "
       "lc rgb \"#1f77b4\" title \"solved / feasible\"";
  if (any_failed)
    s += ", \"\" using 1:($3 == 1 ? NaN : $2) with points pt 2 ps 2 lw 2 lc rgb \"#c0392b\" "
         "title \"not solved\"";
  return s + "\n";
}

/// Heat map on the grid of value indices (cells are cases), coloured by the objective of the
/// successful cases, each labelled with its objective; failed cases grey, labelled with status.
std::string heatMapScript(const SweepReport& r, const PlotAxis& x, const PlotAxis& y,
                          std::string& data) {
  auto index = [](const PlotAxis& a, const std::string& v) {
    return std::find(a.axis->values.begin(), a.axis->values.end(), v) - a.axis->values.begin();
  };
  for (const SweepRow& row : r.rows) {
    const std::string label =
        std::isfinite(row.objective) ? fmt::format("{:.4g}", row.objective) : "-";
    data += fmt::format("{} {} {:.12g} {} {}\n", index(x, row.sweep_case.values[x.column]),
                        index(y, row.sweep_case.values[y.column]),
                        std::isfinite(row.objective) ? row.objective : 0.0, row.success ? 1 : 0,
                        gpString(row.success ? label : label + " (" + row.status + ")"));
  }
  auto indexTics = [](const char* which, const PlotAxis& a) {
    std::string tics;
    for (std::size_t i = 0; i < a.axis->values.size(); ++i)
      tics += fmt::format("{}{} {}", i ? ", " : "", gpString(a.axis->values[i]), i);
    return fmt::format("set {}tics ({})\n", which, tics);
  };
  std::string s = fmt::format("set xlabel {}\nset ylabel {}\nset cblabel \"objective\"\n",
                              gpString(x.axis->key), gpString(y.axis->key));
  s += indexTics("x", x) + indexTics("y", y);
  s += fmt::format("set xrange [-0.5:{}]\nset yrange [-0.5:{}]\n", x.axis->values.size() - 0.5,
                   y.axis->values.size() - 0.5);
  s += "set palette rgbformulae 33,13,10\nset style fill solid 1.0 noborder\n"
       "set style textbox opaque noborder\n";
  // Colour only for successful cases: an infeasible point's objective is not comparable.
  s += "plot \"sweep_plot.dat\" using 1:2:(0.5):(0.5):($4 == 1 ? $3 : NaN) with boxxyerror lc "
       "palette notitle, "
       "\"\" using 1:($4 == 1 ? NaN : $2):(0.5):(0.5) with boxxyerror lc rgb \"#bbbbbb\" notitle, "
       "\"\" using 1:2:5 with labels boxed font \",10\" notitle\n";
  return s;
}

}  // namespace

PlotReport writeSweepPlot(const SweepReport& report, const std::vector<SweepAxis>& axes, bool zip) {
  PlotReport out;
  try {
    std::vector<std::size_t> varying;
    for (std::size_t j = 0; j < axes.size(); ++j)
      if (axes[j].values.size() > 1) varying.push_back(j);
    if (zip && varying.size() > 1)
      varying.erase(varying.begin() + 1, varying.end());  // zipped axes move together
    if (report.rows.empty()) {
      out.warnings.push_back("--plot: no finished case to plot");
      return out;
    }
    if (varying.empty() || varying.size() > 2) {
      out.warnings.push_back(
          fmt::format("--plot: {} swept keys vary; the plot shows one or two", varying.size()));
      return out;
    }
    const fs::path dir = report.dir;
    std::string data;
    const PlotAxis x = plotAxis(axes, varying[0]);
    std::string body = varying.size() == 1
                           ? lineScript(report, x, data)
                           : heatMapScript(report, x, plotAxis(axes, varying[1]), data);
    std::string title = fmt::format("{}: objective, {} of {} cases", report.problem_name,
                                    report.rows.size(), report.total);
    if (zip && axes.size() > 1) title += " (zipped with the other keys)";
    const std::string script = fmt::format(
        "# flexplan sweep plot; `gnuplot sweep.gp` in this folder redraws it\n"
        "set terminal pngcairo noenhanced size 900,650 font \"sans,10\"\nset output "
        "\"sweep.png.tmp\"\n"
        "set title {}\n{}unset output\n",
        gpString(title), body);
    writeFileAtomic(dir, "sweep_plot.dat", data);
    writeFileAtomic(dir, "sweep.gp", script);
    const std::string gnuplot = gnuplotCommand();
    if (!gnuplotFound(gnuplot)) {
      out.warnings.push_back(fmt::format("{} not found: no sweep.png written", gnuplot));
      return out;
    }
    if (const auto failure = renderGnuplotPng(dir, gnuplot, "sweep.gp", "sweep.png", ""))
      out.warnings.push_back(fmt::format("gnuplot failed on sweep.png: {}", *failure));
    else
      out.files.push_back("sweep.png");
  } catch (const std::exception& e) {
    out.warnings.push_back(fmt::format("--plot: {}", e.what()));
  }
  return out;
}

}  // namespace flexplan
