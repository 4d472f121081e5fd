#include "planning/kinds/planning_problem.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>


namespace flexplan {

Eigen::VectorXd PlanningProblem::lowerBounds() const {
  const auto& vars = variables();
  Eigen::VectorXd lo(static_cast<Eigen::Index>(vars.size()));
  for (std::size_t i = 0; i < vars.size(); ++i) lo[static_cast<Eigen::Index>(i)] = vars[i].lower;
  return lo;
}

Eigen::VectorXd PlanningProblem::upperBounds() const {
  const auto& vars = variables();
  Eigen::VectorXd hi(static_cast<Eigen::Index>(vars.size()));
  for (std::size_t i = 0; i < vars.size(); ++i) hi[static_cast<Eigen::Index>(i)] = vars[i].upper;
  return hi;
}

std::vector<std::string> PlanningProblem::variableNames() const {
  std::vector<std::string> names;
  for (const auto& v : variables()) names.push_back(v.name);
  return names;
}

Eigen::VectorXd PlanningProblem::startPoint() const {
  const auto& vars = variables();
  Eigen::VectorXd x(static_cast<Eigen::Index>(vars.size()));
  for (std::size_t i = 0; i < vars.size(); ++i) x[static_cast<Eigen::Index>(i)] = vars[i].start;
  for (const auto& [name, value] : spec_.initial_guess) {
    std::size_t i = 0;
    while (i < vars.size() && vars[i].name != name) ++i;
    if (i == vars.size()) {
      std::string valid;
      for (const auto& v : vars) valid += (valid.empty() ? "" : ", ") + v.name;
      throw std::invalid_argument("initial_guess." + name + ": no decision variable of that name; " +
                                  "the variables are: " + (valid.empty() ? "(none)" : valid));
    }
    x[static_cast<Eigen::Index>(i)] = value;
  }
  return x;
}

void DrawingOptions::validate() const {
  if (!(frame_rate >= 0.0) || !std::isfinite(frame_rate)) {
    throw std::invalid_argument("drawing: expected a frame rate >= 0 Hz, got " + std::to_string(frame_rate));
  }
  if (!(deflection_scale > 0.0) || !std::isfinite(deflection_scale)) {
    throw std::invalid_argument("drawing: expected a deflection scale > 0, got " + std::to_string(deflection_scale));
  }
}

void PlanningProblem::setDrawing(const DrawingOptions& drawing) {
  drawing.validate();
  drawing_ = drawing;
}

std::vector<double> PlanningProblem::frameTimes(int snapshots, double motion_end, double record_end) const {
  std::vector<double> times;
  if (drawing_.frame_rate > 0.0) {
    const double dt = 1.0 / drawing_.frame_rate;
    for (long k = 0; k * dt < record_end - 1e-9; ++k) times.push_back(static_cast<double>(k) * dt);
    times.push_back(record_end);
    return times;
  }
  for (int f = 0; f < snapshots; ++f) times.push_back(snapshots > 1 ? motion_end * f / (snapshots - 1) : 0.0);
  return times;
}

std::string jointName(const char* prefix, int j) { return prefix + std::to_string(j + 1); }

std::pair<double, double> limitOr(const std::vector<std::pair<double, double>>& limits, int j,
                                  std::pair<double, double> fallback) {
  return limits.empty() ? fallback : limits[static_cast<std::size_t>(j)];
}

void addJointColumnLimits(const JointLimits& limits, int n, RunRecord& record) {
  for (int j = 0; j < n; ++j) {
    const auto add = [&](const std::vector<std::pair<double, double>>& v, const char* prefix) {
      if (!v.empty()) record.column_limits[jointName(prefix, j)] = v[static_cast<std::size_t>(j)];
    };
    add(limits.q, "q");
    add(limits.qd, "qd");
    add(limits.qdd, "qdd");
    if (!limits.tau.empty()) {
      const double t = limits.tau[static_cast<std::size_t>(j)];
      record.column_limits[jointName("tau", j)] = {-t, t};
    }
  }
}

Eigen::Matrix3Xd planarPolyline(const Eigen::Matrix2Xd& xy) {
  Eigen::Matrix3Xd out = Eigen::Matrix3Xd::Zero(3, xy.cols());
  out.topRows<2>() = xy;
  return out;
}

}  // namespace flexplan
