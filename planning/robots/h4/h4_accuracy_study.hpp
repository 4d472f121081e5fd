#pragma once
// The H4's static accuracy study (the accuracy verb's hook): for each of N real robots (the
// nominal R-H4 geometry plus errors drawn uniformly in robot.accuracy.errors, seeded), the steady
// state of usual and of redundant-sensor joint control (dynamics/h4/h4_accuracy.hpp) at every
// pose of the grid (steps⁴ poses), of random poses, or of one configuration (its nominal pose).
// Per robot and dof: average, peak-to-peak, sum of squares and average absolute error; the
// table reports their mean over the robots. Combined error per pose (row rms, mm):
//   e = sqrt(Δx² + Δy² + Δz² + (ρ Δθ)²),  ρ = robot.accuracy.theta_lever;
// the quadratic error is Σ_poses e² (mm²), its fall 1 − redundant / usual.
#include "planning/kinds/accuracy.hpp"
#include "planning/robots/h4/h4_kind.hpp"

namespace flexplan {

/// The static accuracy study: Monte Carlo real robots, usual vs redundant joint control
/// (h4_accuracy.hpp) on the grid, random poses or one configuration; a table like Table 3 of
/// the redundant-sensor experiment (average, peak-to-peak, sum of squares, average absolute
/// error per robot, averaged over the robots; rows x, y, z [mm], θ [deg], rms [mm]).
AccuracyReport h4AccuracyStudy(const ProblemSpec& spec, const AccuracyQuery& query);

}  // namespace flexplan
