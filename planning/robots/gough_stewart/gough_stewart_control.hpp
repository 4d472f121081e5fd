#pragma once
// The gough_stewart kind's optional control and identification verbs, registered on its
// RobotKind in one call:
//   flexplan simulate PROBLEM --controller joint_pd | cfc_rigid | cfc_friction
//     computed-force control along the benchmark circle (cfc_simulation.hpp), trajectory.csv
//     with the columns of goughStewartCfcColumns(), summary items rms_error and peak_error (m, over
//     the six leg-length errors) and integrator_steps;
//   flexplan identify PROBLEM --data trajectory.csv [--weights w1,...,w6]
//     weighted least squares of the 10 base + 14 friction parameters (identification.hpp) from
//     the CSV columns x y z a b c (pose: m, rad, R = Rz(a) Ry(b) Rx(c)), vx vy vz wx wy wz
//     (twist, base frame), ax ay az dwx dwy dwz (twist rate) and Q1..Q6 (measured forces, N).
#include <functional>

#include "dynamics/gough_stewart/gough_stewart.hpp"
#include "planning/robots/gough_stewart/cfc_simulation.hpp"
#include "planning/robots/gough_stewart/identification.hpp"
#include "planning/kinds/control.hpp"
#include "planning/kinds/identification.hpp"
#include "planning/kinds/robot_kind.hpp"

namespace flexplan {

/// The model parameters of a problem of the kind.
using GoughStewartParamsOf = std::function<GoughStewartParams(const ProblemSpec&)>;
/// The control-run options of a problem (default: GoughStewartCfcOptions{} with its benchmark circle).
using GoughStewartCfcOptionsOf = std::function<GoughStewartCfcOptions(const ProblemSpec&)>;

/// The run options of a gough_stewart problem: its path section (centre, radius, inclination,
/// orientation) as the circle, robot.max_platform_speed (when finite) as the peak speed, the
/// other values GoughStewartCfcOptions' defaults; without a path section the defaults' circle.
GoughStewartCfcOptions goughStewartCfcOptions(const ProblemSpec& spec);

/// Sets kind.controllers, kind.simulateControlled and kind.identify.
void addGoughStewartControl(RobotKind& kind, GoughStewartParamsOf params,
                            GoughStewartCfcOptionsOf options = {});

/// The closed-loop run as a ControlledRun (table in goughStewartCfcColumns() order).
ControlledRun controlledRun(const GoughStewartCfcResult& result);

/// The measurements of a data table with the columns named above; throws std::invalid_argument
/// naming the file and a missing column.
std::vector<GoughStewartMeasurement> goughStewartMeasurements(const DataTable& table);

}  // namespace flexplan
