#include "planning/kinds/robustness.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planning/output/gnuplot.hpp"

namespace flexplan {
namespace {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

std::vector<const RobustnessRow*> rowsOf(const RobustnessReport& report, const std::string& motion) {
  std::vector<const RobustnessRow*> rows;
  for (const RobustnessRow& row : report.rows) {
    if (row.motion == motion) rows.push_back(&row);
  }
  std::stable_sort(rows.begin(), rows.end(), [](const RobustnessRow* a, const RobustnessRow* b) {
    return a->frequency_ratio < b->frequency_ratio;
  });
  return rows;
}

}  // namespace

void RobustnessQuery::validate() const {
  if (modes < 1 || modes > 2) {
    throw std::invalid_argument("robustness: expected 1 or 2 modes to shape, got " + std::to_string(modes));
  }
  if (plan_label.empty()) throw std::invalid_argument("robustness: the plan needs a label");
  if (plan_x.size() == 0) throw std::invalid_argument("robustness: the plan has no decision variables");
}

std::vector<std::vector<double>> variantGrid(const std::vector<std::vector<double>>& axes) {
  std::vector<std::vector<double>> grid{{}};
  for (const std::vector<double>& values : axes) {
    std::vector<std::vector<double>> next;
    next.reserve(grid.size() * values.size());
    for (const std::vector<double>& partial : grid) {
      for (double v : values) {
        next.push_back(partial);
        next.back().push_back(v);
      }
    }
    grid = std::move(next);
  }
  return grid;
}

std::string robustnessCsv(const RobustnessReport& report) {
  std::string s = "motion";
  for (const std::string& key : report.keys) s.append(",").append(csvField(key));
  s += ",frequency_ratio,peak,residual,duration,ok,message\n";
  for (const RobustnessRow& row : report.rows) {
    s += csvField(row.motion);
    for (double v : row.values) s += fmt::format(",{:.10g}", v);
    s += fmt::format(",{:.10g},{:.10g},{:.10g},{:.10g},{},{}\n", row.frequency_ratio, row.peak, row.residual,
                     row.duration, row.ok ? "true" : "false", csvField(row.message));
  }
  return s;
}

std::string robustnessData(const RobustnessReport& report) {
  std::string s;
  for (std::size_t m = 0; m < report.motions.size(); ++m) {
    if (m > 0) s += "\n\n";
    s.append("# ").append(report.motions[m]).append("\n");
    for (const RobustnessRow* row : rowsOf(report, report.motions[m])) {
      if (row->ok) s += fmt::format("{:.10g} {:.10g}\n", row->frequency_ratio, report.signal_scale * row->residual);
    }
  }
  return s;
}

std::string robustnessPlotScript(const RobustnessReport& report) {
  std::string s = fmt::format(
      "set title {}\nset xlabel \"lowest natural frequency / nominal\"\n"
      "set ylabel \"residual vibration [{}]\"\nset logscale y\nset key outside right\nset grid\n",
      gpString("Robustness: " + report.problem_name), report.signal_unit);
  std::string plots;
  for (std::size_t m = 0; m < report.motions.size(); ++m) {
    plots += fmt::format("{}\"robustness.dat\" index {} using 1:2 with linespoints title {}", plots.empty() ? "" : ", ",
                         m, gpString(report.motions[m]));
  }
  if (std::isfinite(report.reference_residual) && report.reference_residual > 0) {
    plots += fmt::format(", {:.10g} with lines dashtype 2 lc rgb \"gray40\" title \"5 % of the unshaped residual\"",
                         0.05 * report.signal_scale * report.reference_residual);
  }
  return s + "plot " + plots + "\n";
}

std::vector<std::string> worstResiduals(const RobustnessReport& report) {
  std::vector<std::string> lines;
  for (const std::string& motion : report.motions) {
    double worst = 0.0;
    bool any = false;
    for (const RobustnessRow* row : rowsOf(report, motion)) {
      if (!row->ok) continue;
      worst = std::max(worst, row->residual);
      any = true;
    }
    lines.push_back(any ? fmt::format("{}: worst residual {:.4g} {}", motion, report.signal_scale * worst,
                                      report.signal_unit)
                        : fmt::format("{}: no variant simulated", motion));
  }
  return lines;
}

}  // namespace flexplan
