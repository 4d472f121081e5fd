#include "planning/robots/gough_stewart/gough_stewart_control.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "planning/kinds/control.hpp"
#include "planning/kinds/identification.hpp"

#include "planning/robots/gough_stewart/gough_stewart_kind.hpp"

namespace flexplan {
namespace {

Eigen::Index columnOf(const DataTable& table, const std::string& name) {
  return table.column(name);
}

/// Six consecutive named columns of row r, e.g. Q1..Q6.
Vector6d sixColumns(const DataTable& table, const std::array<Eigen::Index, 6>& index,
                    Eigen::Index r) {
  Vector6d v;
  for (int i = 0; i < 6; ++i) v(i) = table.values(r, index[static_cast<std::size_t>(i)]);
  return v;
}

std::array<Eigen::Index, 6> indices(const DataTable& table,
                                    const std::array<const char*, 6>& names) {
  std::array<Eigen::Index, 6> out{};
  for (std::size_t i = 0; i < 6; ++i) out[i] = columnOf(table, names[i]);
  return out;
}

IdentificationReport identificationReport(const GoughStewartIdentification& id) {
  IdentificationReport r;
  r.names = id.names;
  r.estimate = id.estimate;
  r.std_dev = id.std_dev;
  r.nominal = id.nominal;
  r.condition_number = id.condition_number;
  r.residual_rms = id.residual_rms;
  r.rows = id.rows;
  r.rank = id.rank;
  return r;
}

GoughStewartIdentificationOptions identificationOptions(const std::vector<double>& weights) {
  GoughStewartIdentificationOptions o;
  if (weights.empty()) return o;
  if (weights.size() != 6) {
    throw std::invalid_argument(
        fmt::format("--weights: expected 6 values (one per leg), got {}", weights.size()));
  }
  for (int j = 0; j < 6; ++j) o.leg_weights(j) = weights[static_cast<std::size_t>(j)];
  o.validate();
  return o;
}

}  // namespace

std::vector<GoughStewartMeasurement> goughStewartMeasurements(const DataTable& table) {
  const auto pose = indices(table, {"x", "y", "z", "a", "b", "c"});
  const auto twist = indices(table, {"vx", "vy", "vz", "wx", "wy", "wz"});
  const auto rate = indices(table, {"ax", "ay", "az", "dwx", "dwy", "dwz"});
  const auto forces = indices(table, {"Q1", "Q2", "Q3", "Q4", "Q5", "Q6"});
  std::vector<GoughStewartMeasurement> out(static_cast<std::size_t>(table.values.rows()));
  for (Eigen::Index r = 0; r < table.values.rows(); ++r) {
    GoughStewartMeasurement& m = out[static_cast<std::size_t>(r)];
    m.pose = sixColumns(table, pose, r);
    m.twist = sixColumns(table, twist, r);
    m.twist_rate = sixColumns(table, rate, r);
    m.forces = sixColumns(table, forces, r);
  }
  return out;
}

GoughStewartCfcOptions goughStewartCfcOptions(const ProblemSpec& spec) {
  const GoughStewartRobotSpec& robot = goughStewartSpec(spec);
  GoughStewartCfcOptions o;
  if (robot.has_path) {
    o.circle.centre = robot.path.center;
    o.circle.radius = robot.path.radius;
    o.circle.inclination = robot.path.inclination;
    o.circle.orientation = robot.path.orientation;
  }
  if (std::isfinite(robot.max_platform_speed)) o.circle.peak_speed = robot.max_platform_speed;
  return o;
}

ControlledRun controlledRun(const GoughStewartCfcResult& result) {
  ControlledRun run;
  run.ok = result.ok;
  run.message = result.message;
  run.columns = goughStewartCfcColumns();
  run.table.resize(static_cast<Eigen::Index>(result.t.size()),
                   static_cast<Eigen::Index>(run.columns.size()));
  for (std::size_t k = 0; k < result.t.size(); ++k) {
    const auto r = static_cast<Eigen::Index>(k);
    run.table(r, 0) = result.t[k];
    Eigen::Index c = 1;
    for (const Vector6d* v :
         {&result.pose[k], &result.twist[k], &result.twist_rate[k], &result.lengths[k],
          &result.errors[k], &result.forces[k], &result.rigid[k], &result.friction[k]}) {
      run.table.row(r).segment<6>(c) = v->transpose();
      c += 6;
    }
  }
  run.summary.scalar("rms_error", result.rms_error, "m");
  run.summary.scalar("peak_error", result.peak_error, "m");
  run.summary.scalar("integrator_steps", static_cast<double>(result.integrator_steps));
  return run;
}

void addGoughStewartControl(RobotKind& kind, GoughStewartParamsOf params,
                            GoughStewartCfcOptionsOf options) {
  ControlCapability control;
  control.controllers = goughStewartControllerNames();
  control.simulate = [params, options](const ProblemSpec& spec, const std::string& controller) {
    GoughStewartCfcOptions o = options ? options(spec) : GoughStewartCfcOptions{};
    o.controller = goughStewartControllerFromString(controller);
    return controlledRun(simulateGoughStewartCfc(params(spec), o));
  };
  kind.provide(std::move(control));
  kind.provide(IdentificationCapability{[params](const ProblemSpec& spec, const IdentifyQuery& query) {
    const GoughStewartModel model(params(spec));
    return identificationReport(identifyGoughStewart(model, goughStewartMeasurements(query.data),
                                                     identificationOptions(query.weights)));
  }});
}

}  // namespace flexplan
