#pragma once
// How a planning problem is posed for the chosen solver: the solver registry derives it from the
// solver's abilities (solvers/solver_registry.hpp), the robot kinds' problems read it. Problems
// never read optimizer.name, and solvers never see a robot.

namespace flexplan {

/// How the chosen solver would like the problem posed (from the solver registry's abilities,
/// solver_registry.hpp). Problems read this, never optimizer.name.
struct Formulation {
  /// objective.form auto poses peak objectives in the smooth epigraph form.
  bool smooth_peaks = false;
};

}  // namespace flexplan
