#pragma once
// Sampling grids shared by every planning problem: the output grid of a simulated motion.
#include <vector>

namespace flexplan {

/// Uniform grid 0, dt, 2dt, ..., with `end` always included as the last sample.
std::vector<double> uniformTimes(double end, double dt);

}  // namespace flexplan
