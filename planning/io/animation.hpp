#pragma once
// An animated GIF of a run (gnuplot's `gif animate` terminal): record.frames drawn one image
// each, in the plane for planar records (plot) and in 3-D otherwise (splot, fixed view), with
// the record's obstacles and targets, on axes fixed over the whole animation so that only the
// robot moves. Each image is titled with its time; the delay between images is 1/fps.
// The record's frames come from PlanningProblem::setDrawing({frame_rate, deflection_scale}).
#include <filesystem>
#include <string>

#include "planning/io/run_output.hpp"

namespace flexplan {

struct AnimationOptions {
  double fps = 20.0;                   ///< images per second of the GIF (0 < fps <= 100)
  std::string file = "animation.gif";  ///< in the folder; the script is <stem>.gp
  std::string title;                   ///< above the time, e.g. the problem's name
  double deflection_scale = 1.0;       ///< shown in the title when != 1
  int width = 800, height = 700;       ///< pixels
  /// Throws std::invalid_argument: fps outside (0, 100], a file name with '/' or not *.gif.
  void validate() const;
};

/// <stem>.dat and <stem>.gp (gnuplot <stem>.gp redraws it) and the GIF into dir. The report
/// lists the GIF when drawn, or why not (no frames, gnuplot missing or failing): never throws
/// for gnuplot, std::invalid_argument for bad options.
PlotReport writeAnimation(const std::filesystem::path& dir, const RunRecord& record,
                          const AnimationOptions& options);

/// The gnuplot script of the animation (for tests): terminal, fixed ranges, one image per frame.
std::string animationScript(const std::filesystem::path& dir, const RunRecord& record,
                            const AnimationOptions& options);

}  // namespace flexplan
