#include "planning/kinds/baselines.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <stdexcept>

#include "planning/output/gnuplot.hpp"

namespace flexplan {
namespace {

std::string shownValue(const BaselineColumn& c, double v) {
  if (!std::isfinite(v)) return "—";
  return fmt::format(fmt::runtime(c.format), c.scale * v);
}

std::string csvQuoted(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

}  // namespace

void BaselineQuery::validate() const {
  if (modes < 1 || modes > 2) {
    throw std::invalid_argument("baselines: expected 1 or 2 modes to shape, got " +
                                std::to_string(modes));
  }
  if (plan_x && plan_label.empty())
    throw std::invalid_argument("baselines: the plan needs a label");
}

std::string baselineMarkdown(const BaselineReport& report) {
  std::string s = fmt::format("# Baselines: {}\n\n", report.problem_name);
  for (const std::string& note : report.notes) s += "- " + note + "\n";
  s += "\n| motion |";
  std::string rule = "|---|";
  for (const BaselineColumn& c : report.columns) {
    s += " " + c.header + " |";
    rule += "---|";
  }
  s += " limits respected | how |\n" + rule + "---|---|\n";
  for (const BaselineRun& run : report.runs) {
    s += "| " + run.name + " |";
    for (std::size_t i = 0; i < report.columns.size(); ++i) {
      s += fmt::format(" {} |",
                       shownValue(report.columns[i], i < run.values.size() ? run.values[i] : NAN));
    }
    const std::string limits = !run.ok                ? "failed: " + run.message
                               : run.limits_respected ? std::string("yes")
                                                      : "no: " + run.violations;
    s += " " + limits + " | " + run.description + " |\n";
  }
  return s;
}

std::string baselineCsv(const BaselineReport& report) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "name");
  for (const BaselineColumn& c : report.columns)
    fmt::format_to(std::back_inserter(out), ",{}", c.key);
  fmt::format_to(std::back_inserter(out), ",ok,limits_respected,violations,description\n");
  for (const BaselineRun& run : report.runs) {
    fmt::format_to(std::back_inserter(out), "{}", run.name);
    for (std::size_t i = 0; i < report.columns.size(); ++i) {
      const double v = i < run.values.size() ? run.values[i] : NAN;
      fmt::format_to(std::back_inserter(out), ",{:.10g}", v);
    }
    fmt::format_to(std::back_inserter(out), ",{},{},{},{}\n", run.ok, run.limits_respected,
                   csvQuoted(run.violations), csvQuoted(run.description));
  }
  return fmt::to_string(out);
}

std::string baselineSignalData(const BaselineReport& report) {
  fmt::memory_buffer out;
  for (const BaselineRun& run : report.runs) {
    fmt::format_to(std::back_inserter(out), "# {}\n", run.name);
    for (Eigen::Index k = 0; k < run.t.size() && k < run.signal.size(); ++k) {
      fmt::format_to(std::back_inserter(out), "{:.10g} {:.10g}\n", run.t[k], run.signal[k]);
    }
    fmt::format_to(std::back_inserter(out), "\n\n");
  }
  return fmt::to_string(out);
}

std::string baselinePlotScript(const BaselineReport& report) {
  std::string s =
      "  set grid\n  set xlabel \"t [s]\"\n  set ylabel " + gpString(report.signal_label) + "\n";
  s += "  set title " + gpString("Baselines: " + report.problem_name) +
       "\n  set key outside right top\n";
  if (report.shaded) {
    s += fmt::format(
        "  set object 1 rect from {:.10g}, graph 0 to {:.10g}, graph 1 behind "
        "fc rgb \"#e8e8e8\" fs solid 1.0 noborder\n",
        report.shaded->first, report.shaded->second);
  }
  std::string clauses;
  for (std::size_t i = 0; i < report.runs.size(); ++i) {
    const BaselineRun& run = report.runs[i];
    if (!run.plotted || run.t.size() == 0) continue;
    clauses += fmt::format("{}\"baselines.dat\" index {} using 1:2 with lines lw 2 title {}",
                           clauses.empty() ? "" : ", ", i, gpString(run.name));
  }
  if (clauses.empty()) return "";
  return s + "  plot " + clauses + "\n";
}

}  // namespace flexplan
