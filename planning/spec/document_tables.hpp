#pragma once
// The key tables of the document sections every robot kind shares: goal, trajectory, limits,
// environment, objective and simulation, each with the keys generic code reads. A robot kind
// declares its own table per section (SectionTables): a subset of these (only()) plus keys of its
// own (with(), e.g. the flexible arm's objective window) that the kind itself parses. The loader
// reads each section with its kind's table; a key that only other kinds take is refused with the
// kinds that take it named.
// Light on purpose (robot_kind.hpp includes it): the tables' contents and the composition
// helpers only() and with() are in schema.hpp.
#include <string_view>

namespace flexplan::schema {

struct MapSchema;

/// goal: q | position (+ redundancy, elbow) | pose (+ tolerance {position, heading}).
const MapSchema& goalTable();
/// trajectory: form, via_points, segment_durations, free_durations, duration_bounds, degree,
/// control_points (the last two: form bspline, planar_flexible_chain only).
const MapSchema& trajectoryTable();
/// The goal keys without the pose goal's tolerances (kinds whose pose goals are reached exactly).
const MapSchema& exactGoalTable();
/// The trajectory keys without the B-spline form's (kinds that take the piecewise forms only).
const MapSchema& piecewiseTrajectoryTable();
/// limits: q, qd, qdd, tau.
const MapSchema& limitsTable();
/// environment: obstacles[] {shape, center, radius, size, z_range}, workspace, clearance, robot_radius.
const MapSchema& environmentTable();
/// objective: type, scale, form.
const MapSchema& objectiveTable();
/// simulation: rtol, atol, max_steps, output_dt, constraint_dt, gradient.
const MapSchema& simulationTable();

/// One table per shared section: the keys a robot kind takes there. The defaults take every
/// shared key and nothing of the kind's own.
struct SectionTables {
  const MapSchema* goal = &goalTable();
  const MapSchema* trajectory = &trajectoryTable();
  const MapSchema* limits = &limitsTable();
  const MapSchema* environment = &environmentTable();
  const MapSchema* objective = &objectiveTable();
  const MapSchema* simulation = &simulationTable();

  /// The section names, in document order.
  static constexpr std::string_view kSections[] = {"goal",        "trajectory", "limits",
                                                   "environment", "objective",  "simulation"};
  /// The table of a section named in kSections; throws std::logic_error for another name.
  const MapSchema& of(std::string_view section) const;
};

}  // namespace flexplan::schema
