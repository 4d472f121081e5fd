#include "planning/io/run_output.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "planning/output/gnuplot.hpp"
#include "planning/io/problem_file.hpp"
#include "flexplan/version.hpp"

namespace flexplan {
namespace fs = std::filesystem;
// ordered_json keeps the fields in reading order (status first), unlike json's sorted map.
using json = nlohmann::ordered_json;

RunContext makeRunContext(const std::string& command, const ProblemSpec& spec,
                          std::vector<std::string> variable_names) {
  RunContext c;
  c.command = command;
  c.problem_name = spec.name;
  c.problem_source = spec.source;
  c.problem_hash = problemHash(spec);
  c.resolved_yaml = spec.resolved_yaml;
  c.optimizer = spec.optimizer;
  c.variable_names = std::move(variable_names);
  return c;
}


namespace {

void appendNumber(fmt::memory_buffer& out, double v) { fmt::format_to(std::back_inserter(out), "{:.10g}", v); }

std::string joined(const std::vector<std::string>& items, const char* separator) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) s += separator;
    s += items[i];
  }
  return s;
}

}  // namespace

void writeTrajectoryCsv(const fs::path& dir, const RunRecord& record) {
  if (record.table.rows() > 0 && record.table.cols() != static_cast<Eigen::Index>(record.columns.size()))
    throw std::invalid_argument(fmt::format("trajectory.csv: {} columns named, table has {}",
                                            record.columns.size(), record.table.cols()));
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "{}\n", joined(record.columns, ","));
  for (Eigen::Index r = 0; r < record.table.rows(); ++r) {
    for (Eigen::Index c = 0; c < record.table.cols(); ++c) {
      if (c) out.push_back(',');
      appendNumber(out, record.table(r, c));
    }
    out.push_back('\n');
  }
  writeFileAtomic(dir, "trajectory.csv", fmt::to_string(out));
}

void writeHistoryCsv(const fs::path& dir, const SolveResult& result) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "iteration,objective,violation,evaluations,elapsed_s\n");
  for (const HistoryEntry& h : result.history) {
    fmt::format_to(std::back_inserter(out), "{},", h.iteration);
    appendNumber(out, h.objective);
    out.push_back(',');
    appendNumber(out, h.violation);
    fmt::format_to(std::back_inserter(out), ",{},", h.evaluations);
    appendNumber(out, h.elapsed_s);
    out.push_back('\n');
  }
  writeFileAtomic(dir, "history.csv", fmt::to_string(out));
}

// ---------------------------------------------------------------------------------------------
// summary.json

namespace {

/// JSON has no NaN or infinity: a value that is not finite is written as null.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json optionJson(const OptionValue& value) {
  return std::visit(
      [](const auto& v) -> json {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, double>) return number(v);
        else return json(v);
      },
      value);
}

/// name → value; names come from the context, or x0, x1, ... when they do not match x.
json variablesJson(const std::vector<std::string>& names, const Eigen::VectorXd& x) {
  json out = json::object();
  const bool named = names.size() == static_cast<std::size_t>(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    out[named ? names[static_cast<std::size_t>(i)] : fmt::format("x{}", i)] = number(x[i]);
  return out;
}

json contextJson(const RunContext& c) {
  json options_map = json::object();
  for (const auto& [key, value] : c.optimizer.options) options_map[key] = optionJson(value);
  return {{"optimizer",
           {{"name", c.optimizer.name},
            {"seed", c.optimizer.seed},
            {"max_violation", number(c.optimizer.max_violation)},
            {"kkt_tolerance", number(c.optimizer.kkt_tolerance)},
            {"options", options_map}}},
          {"problem_yaml", c.resolved_yaml}};
}

json simulationJson(const RunRecord& record) {
  return {{"ok", record.ok},
          {"message", record.message},
          {"samples", record.table.rows()},
          {"steps", record.stats.steps},
          {"rhs_evaluations", record.stats.rhs_evaluations},
          {"jacobian_evaluations", record.stats.jacobian_evaluations},
          {"error_test_failures", record.stats.error_test_failures},
          {"wall_time_s", number(record.stats.wall_time_s)}};
}

json metricsJson(const RunRecord& record) {
  json out = json::object();
  for (const auto& [key, value] : record.metrics) out[key] = number(value);
  return out;
}

}  // namespace

std::string summaryJsonText(const RunContext& context, const SolveResult* result,
                            const Eigen::VectorXd& x, const RunRecord& record) {
  json j;
  j["command"] = context.command;
  if (result) {
    j["status"] = toString(result->status);
    j["success"] = isSuccess(result->status);
    j["message"] = result->message;
    j["optimizer"] = result->optimizer.empty() ? context.optimizer.name : result->optimizer;
    j["objective"] = number(result->objective);
    j["max_violation"] = number(result->max_violation);
    // null: not checked (a stochastic back-end, or not Solved by the back-end).
    j["kkt_residual"] = result->kkt_residual ? number(*result->kkt_residual) : json(nullptr);
  } else {
    j["status"] = record.ok ? "simulated" : "failed";
    j["success"] = record.ok;
    j["message"] = record.message;
    j["optimizer"] = nullptr;
  }
  j["x"] = variablesJson(context.variable_names, x);
  if (result) {
    j["iterations"] = result->iterations;
    j["evaluations"] = result->evaluations;
    j["gradient_evaluations"] = result->gradient_evaluations;
    j["wall_time_s"] = number(result->wall_time_s);
  }
  j["seed"] = context.optimizer.seed;
  j["options"] = contextJson(context);
  j["problem"] = {{"name", context.problem_name},
                  {"source", context.problem_source},
                  {"hash", context.problem_hash}};
  j["version"] = kVersion;
  j["metrics"] = metricsJson(record);
  j["simulation"] = simulationJson(record);
  // Replace, never throw: a file path in another encoding must not cost the summary.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void writeSummaryJson(const fs::path& dir, const RunContext& context, const SolveResult& result,
                      const RunRecord& record) {
  writeFileAtomic(dir, "summary.json", summaryJsonText(context, &result, result.x, record));
}

void writeSimulationSummaryJson(const fs::path& dir, const RunContext& context,
                                const Eigen::VectorXd& x, const RunRecord& record) {
  writeFileAtomic(dir, "summary.json", summaryJsonText(context, nullptr, x, record));
}

// ---------------------------------------------------------------------------------------------
// Plots. One script, plots.gp, holds every figure in an `if (figure eq ...)` block; it is run
// once per figure so that one failing figure (gnuplot stops a script at its first error) does
// not cost the others. `gnuplot plots.gp` in the folder redraws them all.

namespace {

int columnIndex(const RunRecord& record, const std::string& name) {
  const auto it = std::find(record.columns.begin(), record.columns.end(), name);
  return it == record.columns.end() ? -1 : static_cast<int>(it - record.columns.begin());
}

/// Joints are the columns q1, q2, ... in a row from 1.
int jointCount(const RunRecord& record) {
  int n = 0;
  while (columnIndex(record, fmt::format("q{}", n + 1)) >= 0) ++n;
  return n;
}

using Figure = GnuplotFigure;

/// Dashed horizontal lines at the finite bounds of `column`'s limits, as extra plot clauses.
std::string limitClauses(const RunRecord& record, const std::string& column) {
  const auto it = record.column_limits.find(column);
  if (it == record.column_limits.end()) return "";
  std::string s;
  bool titled = false;
  for (double v : {it->second.first, it->second.second}) {
    if (!std::isfinite(v)) continue;
    s += fmt::format(", {:.10g} with lines dt 2 lw 1.5 lc rgb \"#c0392b\" {}", v,
                     titled ? "notitle" : "title \"limit\"");
    titled = true;
  }
  return s;
}

Figure jointFigure(const RunRecord& record, int joint) {
  struct Panel {
    const char* prefix;
    const char* label;
  };
  static constexpr std::array<Panel, 4> kPanels{{{"q", "q%d [rad]"},
                                                  {"qd", "qd%d [rad/s]"},
                                                  {"qdd", "qdd%d [rad/s^2]"},
                                                  {"tau", "tau%d [N m]"}}};
  std::string body;
  int panels = 0;
  for (const Panel& p : kPanels) panels += columnIndex(record, fmt::format("{}{}", p.prefix, joint)) >= 0;
  body += fmt::format("  set multiplot layout {},1 title {}\n", panels, gpString(fmt::format("Joint {}", joint)));
  body += "  set grid\n  unset xlabel\n";
  int drawn = 0;
  for (const Panel& p : kPanels) {
    const std::string column = fmt::format("{}{}", p.prefix, joint);
    const int c = columnIndex(record, column);
    if (c < 0) continue;
    if (++drawn == panels) body += "  set xlabel \"t [s]\"\n";
    std::string label = p.label;
    label.replace(label.find("%d"), 2, std::to_string(joint));
    body += fmt::format("  set ylabel {}\n", gpString(label));
    body += fmt::format("  plot \"trajectory.csv\" skip 1 using 1:{} with lines lw 2 lc rgb \"#1f77b4\" title {}{}\n",
                        c + 1, gpString(column), limitClauses(record, column));
  }
  body += "  unset multiplot\n";
  return {fmt::format("joint{}", joint), body, 900, 250 * panels + 50};
}

}  // namespace

std::string spanObjects(const std::vector<TimeSpan>& spans) {
  std::string s;
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const TimeSpan& span = spans[i];
    s += fmt::format("  set object {} rect from {:.10g}, graph 0 to {:.10g}, graph 1 behind "
                     "fc rgb \"#e8e8e8\" fs solid 1.0 noborder\n",
                     i + 1, span.t0, span.t1);
    s += fmt::format("  set label {} {} at {:.10g}, graph 0.95 offset 0.5, 0 tc rgb \"#606060\"\n",
                     i + 1, gpString(span.label), span.t0);
  }
  return s;
}

namespace {

/// The "tip_*" columns (endpoint deflections in m by the trajectory.csv convention), in mm.
Figure tipFigure(const RunRecord& record) {
  std::string clauses;
  for (std::size_t c = 0; c < record.columns.size(); ++c) {
    if (record.columns[c].rfind("tip_", 0) != 0) continue;
    clauses += fmt::format("{}\"trajectory.csv\" skip 1 using 1:(1e3*column({})) with lines lw 2 title {}",
                           clauses.empty() ? "" : ", ", c + 1, gpString(record.columns[c]));
  }
  if (clauses.empty()) return {};
  return {"tip_deflection",
          "  set grid\n  set xlabel \"t [s]\"\n  set ylabel \"tip deflection [mm]\"\n"
          "  set title \"Tip deflection\"\n" + spanObjects(record.spans) + "  plot " + clauses + "\n",
          900, 500};
}

/// Linear interpolation through viridis-like stops: early frames dark blue, late ones yellow.
std::string gradientColour(double s) {
  static constexpr std::array<std::array<double, 3>, 3> kStops{{{68, 1, 84}, {33, 145, 140}, {253, 231, 37}}};
  s = std::clamp(s, 0.0, 1.0) * 2.0;
  const int k = std::min(static_cast<int>(s), 1);
  const double u = s - k;
  std::array<int, 3> rgb{};
  for (int i = 0; i < 3; ++i)
    rgb[static_cast<std::size_t>(i)] = static_cast<int>(std::lround(
        kStops[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] * (1 - u) +
        kStops[static_cast<std::size_t>(k + 1)][static_cast<std::size_t>(i)] * u));
  return fmt::format("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2]);
}

/// frames.dat: one gnuplot data block (index) per frame, polylines separated by a blank line;
/// "x y" per point for planar records, "x y z" otherwise.
std::string framesData(const RunRecord& record) {
  fmt::memory_buffer out;
  for (const RobotFrame& frame : record.frames) {
    fmt::format_to(std::back_inserter(out), "# t = {:.10g}\n", frame.t);
    for (const Eigen::Matrix3Xd& line : frame.polylines) {
      for (Eigen::Index k = 0; k < line.cols(); ++k) {
        fmt::format_to(std::back_inserter(out), "{:.10g} {:.10g}", line(0, k), line(1, k));
        if (!record.planar) fmt::format_to(std::back_inserter(out), " {:.10g}", line(2, k));
        out.push_back('\n');
      }
      out.push_back('\n');
    }
    out.push_back('\n');  // a second blank line ends the block
  }
  return fmt::to_string(out);
}

/// A circle of `radius` about `center` in the plane spanned by unit vectors u, v (3 x 37).
Eigen::Matrix3Xd circle3(const Eigen::Vector3d& center, double radius, const Eigen::Vector3d& u,
                         const Eigen::Vector3d& v) {
  constexpr int kPoints = 37;
  Eigen::Matrix3Xd out(3, kPoints);
  for (int k = 0; k < kPoints; ++k) {
    const double a = 2.0 * std::numbers::pi * k / (kPoints - 1);
    out.col(k) = center + radius * (std::cos(a) * u + std::sin(a) * v);
  }
  return out;
}

/// Wire outlines of an obstacle for 3-D drawings: three great circles of a sphere, the rims
/// and four rulings of a cylinder (±1 m when unbounded), the twelve edges of a box.
std::vector<Eigen::Matrix3Xd> obstacleOutline(const ObstacleSpec& o) {
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY(), ez = Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Matrix3Xd> lines;
  if (o.shape == ObstacleSpec::Shape::Sphere) {
    lines = {circle3(o.center, o.radius, ex, ey), circle3(o.center, o.radius, ey, ez), circle3(o.center, o.radius, ez, ex)};
  } else if (o.shape == ObstacleSpec::Shape::Cylinder) {
    const auto [z0, z1] = o.z_range.value_or(std::pair<double, double>{o.center.z() - 1.0, o.center.z() + 1.0});
    const Eigen::Vector3d c0(o.center.x(), o.center.y(), z0), c1(o.center.x(), o.center.y(), z1);
    lines = {circle3(c0, o.radius, ex, ey), circle3(c1, o.radius, ex, ey)};
    for (const Eigen::Vector3d& d : {ex, ey, Eigen::Vector3d(-ex), Eigen::Vector3d(-ey)}) {
      Eigen::Matrix3Xd ruling(3, 2);
      ruling << c0 + o.radius * d, c1 + o.radius * d;
      lines.push_back(ruling);
    }
  } else {
    const Eigen::Vector3d h = o.half_extents;
    for (int axis = 0; axis < 3; ++axis) {
      for (int corner = 0; corner < 4; ++corner) {
        Eigen::Vector3d a = -h;
        const int i = (axis + 1) % 3, j = (axis + 2) % 3;
        a[i] = corner & 1 ? h[i] : -h[i];
        a[j] = corner & 2 ? h[j] : -h[j];
        Eigen::Vector3d b = a;
        b[axis] = h[axis];
        Eigen::Matrix3Xd edge(3, 2);
        edge << o.center + a, o.center + b;
        lines.push_back(edge);
      }
    }
  }
  return lines;
}

std::string polylinesData(const std::vector<Eigen::Matrix3Xd>& lines) {
  fmt::memory_buffer out;
  for (const Eigen::Matrix3Xd& line : lines) {
    for (Eigen::Index k = 0; k < line.cols(); ++k)
      fmt::format_to(std::back_inserter(out), "{:.10g} {:.10g} {:.10g}\n", line(0, k), line(1, k), line(2, k));
    out.push_back('\n');
  }
  return fmt::to_string(out);
}

std::string frameClauses(const RunRecord& record) {
  std::string clauses;
  const std::size_t count = record.frames.size();
  // Keep the legend readable: title at most about ten frames, always the first and the last.
  const std::size_t stride = std::max<std::size_t>(1, (count + 9) / 10);
  for (std::size_t i = 0; i < count; ++i) {
    const bool titled = i % stride == 0 || i + 1 == count;
    const double s = count > 1 ? static_cast<double>(i) / static_cast<double>(count - 1) : 0.0;
    clauses += fmt::format("{}\"frames.dat\" index {} with lines lw 2 lc rgb \"{}\" {}", i ? ", " : "", i,
                           gradientColour(s),
                           titled ? "title " + gpString(fmt::format("t = {:.3g} s", record.frames[i].t))
                                  : std::string("notitle"));
  }
  return clauses;
}

/// Planar drawings: obstacles as discs (a box as its x-y rectangle's outline), targets as dots.
std::string planarExtras(const fs::path& dir, const RunRecord& record) {
  std::string clauses;
  fmt::memory_buffer discs;
  std::vector<Eigen::Matrix3Xd> outlines;
  for (const ObstacleSpec& o : record.obstacles) {
    if (o.shape == ObstacleSpec::Shape::Box) {
      for (const Eigen::Matrix3Xd& edge : obstacleOutline(o)) outlines.push_back(edge);
    } else {
      fmt::format_to(std::back_inserter(discs), "{:.10g} {:.10g} {:.10g}\n", o.center.x(), o.center.y(), o.radius);
    }
  }
  if (discs.size() > 0) {
    writeFileAtomic(dir, "obstacles.dat", fmt::to_string(discs));
    clauses += ", \"obstacles.dat\" using 1:2:3 with circles fs transparent solid 0.3 border "
               "lc rgb \"#7f7f7f\" title \"obstacle\"";
  }
  if (!outlines.empty()) {
    writeFileAtomic(dir, "obstacle_outlines.dat", polylinesData(outlines));
    clauses += ", \"obstacle_outlines.dat\" using 1:2 with lines lc rgb \"#7f7f7f\" notitle";
  }
  if (!record.targets.empty()) {
    fmt::memory_buffer out;
    for (const Eigen::Vector3d& p : record.targets)
      fmt::format_to(std::back_inserter(out), "{:.10g} {:.10g}\n", p.x(), p.y());
    writeFileAtomic(dir, "targets.dat", fmt::to_string(out));
    clauses += ", \"targets.dat\" using 1:2 with points pt 7 ps 1.5 lc rgb \"#d62728\" title \"target\"";
  }
  return clauses;
}

/// 3-D drawings: obstacles as wire outlines, targets as dots.
std::string spatialExtras(const fs::path& dir, const RunRecord& record) {
  std::string clauses;
  std::vector<Eigen::Matrix3Xd> outlines;
  for (const ObstacleSpec& o : record.obstacles) {
    for (const Eigen::Matrix3Xd& line : obstacleOutline(o)) outlines.push_back(line);
  }
  if (!outlines.empty()) {
    writeFileAtomic(dir, "obstacles.dat", polylinesData(outlines));
    clauses += ", \"obstacles.dat\" using 1:2:3 with lines lc rgb \"#7f7f7f\" title \"obstacle\"";
  }
  if (!record.targets.empty()) {
    std::vector<Eigen::Matrix3Xd> points;
    for (const Eigen::Vector3d& p : record.targets) points.emplace_back(p);
    writeFileAtomic(dir, "targets.dat", polylinesData(points));
    clauses += ", \"targets.dat\" using 1:2:3 with points pt 7 ps 1.5 lc rgb \"#d62728\" title \"target\"";
  }
  return clauses;
}

}  // namespace

std::string framesDataText(const RunRecord& record) { return framesData(record); }

std::string drawingExtras(const fs::path& dir, const RunRecord& record) {
  return record.planar ? planarExtras(dir, record) : spatialExtras(dir, record);
}

namespace {

Figure framesFigure(const fs::path& dir, const RunRecord& record) {
  if (record.frames.empty()) return {};
  writeFileAtomic(dir, "frames.dat", framesData(record));
  if (record.planar) {
    return {"frames",
            "  set datafile separator whitespace\n  set size ratio -1\n  set grid\n  set key outside right top\n"
            "  set xlabel \"x [m]\"\n  set ylabel \"y [m]\"\n  set title \"Robot at several instants\"\n"
            "  plot " + frameClauses(record) + planarExtras(dir, record) + "\n",
            900, 700};
  }
  return {"frames",
          "  set datafile separator whitespace\n  set view equal xyz\n  set view 60, 30\n  set xyplane at 0\n  set grid\n"
          "  set key outside right top\n  set xlabel \"x [m]\"\n  set ylabel \"y [m]\"\n  set zlabel \"z [m]\"\n"
          "  set title \"Robot at several instants\"\n"
          "  splot " + frameClauses(record) + spatialExtras(dir, record) + "\n",
          900, 700};
}

bool allPositive(const std::vector<HistoryEntry>& history, double HistoryEntry::*field) {
  bool any = false;
  for (const HistoryEntry& h : history) {
    const double v = h.*field;
    if (!std::isfinite(v)) continue;
    if (v <= 0) return false;
    any = true;
  }
  return any;
}

bool anyFinite(const std::vector<HistoryEntry>& history, double HistoryEntry::*field) {
  return std::any_of(history.begin(), history.end(),
                     [&](const HistoryEntry& h) { return std::isfinite(h.*field); });
}

/// Best objective (left axis) and violation (right axis) against iterations and evaluations.
Figure convergenceFigure(const SolveResult& result) {
  const auto& h = result.history;
  if (h.empty() || !anyFinite(h, &HistoryEntry::objective)) return {};
  std::string s = "  set multiplot layout 2,1 title \"Convergence\"\n  set grid\n";
  s += "  set ylabel \"objective\"\n  set y2label \"violation\"\n  set ytics nomirror\n  set y2tics\n";
  if (allPositive(h, &HistoryEntry::objective)) s += "  set logscale y\n";
  if (allPositive(h, &HistoryEntry::violation)) s += "  set logscale y2\n";
  const bool violation = anyFinite(h, &HistoryEntry::violation);
  for (const auto& [column, label] : {std::pair{1, "iteration"}, std::pair{4, "evaluations"}}) {
    s += fmt::format("  set xlabel {}\n", gpString(label));
    s += fmt::format("  plot \"history.csv\" skip 1 using {0}:2 with linespoints pt 7 ps 0.5 lw 2 title \"objective\"", column);
    if (violation)
      s += fmt::format(", \"history.csv\" skip 1 using {0}:3 axes x1y2 with lines dt 2 lw 1.5 title \"violation\"", column);
    s += "\n";
  }
  s += "  unset multiplot\n";
  return {"convergence", s, 900, 800};
}

}  // namespace

PlotReport writePlots(const fs::path& dir, const RunRecord& record, const SolveResult* result) {
  PlotReport report;
  try {
    std::vector<Figure> figures;
    if (record.table.rows() > 0) {
      for (int j = 1; j <= jointCount(record); ++j) figures.push_back(jointFigure(record, j));
      figures.push_back(tipFigure(record));
    }
    figures.push_back(framesFigure(dir, record));
    if (result) figures.push_back(convergenceFigure(*result));
    report = drawGnuplotFigures(
        dir,
        {"plots.gp",
         "# flexplan plots; `gnuplot plots.gp` in this folder redraws them all,\n"
         "# `gnuplot -e \"figure='joint1'\" plots.gp` one of them (as <name>.png.tmp).\n",
         "  set datafile separator \",\"\n"},
        std::move(figures));
  } catch (const std::exception& e) {
    report.warnings.push_back(fmt::format("plots: {}", e.what()));
  }
  return report;
}

RunRecord recordAt(const PlanningProblem& problem, const Eigen::VectorXd& x) {
  try {
    return problem.record(x);
  } catch (const std::invalid_argument&) {
    throw;  // bad input (e.g. x out of shape) stays bad input
  } catch (const std::exception& e) {
    RunRecord failed;
    failed.ok = false;
    failed.message = e.what();
    return failed;
  }
}

RunRecord recordOfResult(const PlanningProblem& problem, const SolveResult& result) {
  if (result.x.size() == problem.numVariables()) return recordAt(problem, result.x);
  RunRecord record;
  record.ok = false;
  record.message = "the solver returned no point to simulate";
  return record;
}

PlotReport writeSolveRunFolder(const std::filesystem::path& dir, const ProblemSpec& spec,
                               const PlanningProblem& problem, const SolveResult& result,
                               const RunRecord& record, bool plots) {
  // Smallest and most important first, and on after a failure: a full disk that refuses the
  // large trajectory.csv must not also cost the summary and the history.
  std::vector<std::string> failures;
  const auto attempt = [&](const auto& write) {
    try {
      write();
    } catch (const std::runtime_error& e) {
      failures.emplace_back(e.what());
    }
  };
  attempt([&] { writeSummaryJson(dir, makeRunContext("solve", spec, problem.variableNames()), result, record); });
  attempt([&] { writeHistoryCsv(dir, result); });
  if (record.table.rows() > 0) attempt([&] { writeTrajectoryCsv(dir, record); });
  if (!failures.empty()) throw std::runtime_error("run folder incomplete: " + joined(failures, "; "));
  return plots ? writePlots(dir, record, &result) : PlotReport{};
}

}  // namespace flexplan
