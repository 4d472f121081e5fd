#include "planning/io/animation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planning/output/gnuplot.hpp"

namespace flexplan {
namespace {

namespace fs = std::filesystem;

std::string stem(const AnimationOptions& o) { return o.file.substr(0, o.file.size() - 4); }

/// [lo, hi] per axis over every frame point, obstacle and target, widened by 8 % (and to at
/// least 1 cm) so nothing touches the border.
Eigen::Matrix<double, 3, 2> drawingRanges(const RunRecord& record) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInfinity), hi = -lo;
  const auto add = [&](const Eigen::Vector3d& p, double r) {
    lo = lo.cwiseMin(p - Eigen::Vector3d::Constant(r));
    hi = hi.cwiseMax(p + Eigen::Vector3d::Constant(r));
  };
  for (const RobotFrame& f : record.frames) {
    for (const Eigen::Matrix3Xd& line : f.polylines) {
      for (Eigen::Index k = 0; k < line.cols(); ++k) add(line.col(k), 0.0);
    }
  }
  for (const Eigen::Vector3d& t : record.targets) add(t, 0.0);
  for (const ObstacleSpec& o : record.obstacles) {
    add(o.center, o.shape == ObstacleSpec::Shape::Box ? o.half_extents.maxCoeff() : o.radius);
  }
  Eigen::Matrix<double, 3, 2> out;
  for (int a = 0; a < 3; ++a) {
    const double pad = std::max(0.08 * (hi[a] - lo[a]), 0.01);
    out(a, 0) = lo[a] - pad;
    out(a, 1) = hi[a] + pad;
  }
  return out;
}

}  // namespace

void AnimationOptions::validate() const {
  if (!(fps > 0.0 && fps <= 100.0))
    throw std::invalid_argument("animation: expected 0 < fps <= 100, got " + std::to_string(fps));
  if (file.find('/') != std::string::npos || file.size() < 5 ||
      file.substr(file.size() - 4) != ".gif") {
    throw std::invalid_argument("animation: expected a file name NAME.gif in the folder, got \"" +
                                file + "\"");
  }
  if (width < 100 || height < 100)
    throw std::invalid_argument("animation: expected at least 100 x 100 pixels");
}

std::string animationScript(const fs::path& dir, const RunRecord& record,
                            const AnimationOptions& o) {
  const Eigen::Matrix<double, 3, 2> r = drawingRanges(record);
  const int delay = std::max(1, static_cast<int>(std::lround(100.0 / o.fps)));  // 1/100 s
  std::string times;
  for (const RobotFrame& f : record.frames)
    times += fmt::format("{}{:.3f}", times.empty() ? "" : " ", f.t);
  std::string title = o.title;
  if (o.deflection_scale != 1.0)
    title += fmt::format("{}deflection x{:g}", title.empty() ? "" : ", ", o.deflection_scale);
  std::string s = fmt::format("# flexplan animation: gnuplot {}.gp redraws {}\n", stem(o), o.file);
  s += fmt::format("set term gif animate delay {} size {},{} optimize\nset output {}\n", delay,
                   o.width, o.height, gpString(o.file + ".tmp"));
  s += fmt::format("times = {}\nset grid\nset key off\n", gpString(times));
  s += fmt::format("set xrange [{:.6g}:{:.6g}]\nset yrange [{:.6g}:{:.6g}]\n", r(0, 0), r(0, 1),
                   r(1, 0), r(1, 1));
  s += "set xlabel \"x [m]\"\nset ylabel \"y [m]\"\n";
  const std::string extras = drawingExtras(dir, record);
  const std::string data = gpString(stem(o) + ".dat");
  if (record.planar) {
    s += "set size ratio -1\n";
    s += fmt::format(
        "do for [i = 0:{}] {{\n  set title sprintf(\"%s  t = %s s\", {}, word(times, i + 1))\n"
        "  plot {} index i with lines lw 3 lc rgb \"#1f77b4\"{}\n}}\n",
        record.frames.size() - 1, gpString(title), data, extras);
  } else {
    s += fmt::format(
        "set zrange [{:.6g}:{:.6g}]\nset zlabel \"z [m]\"\nset view equal xyz\nset view 60, 30\n"
        "set xyplane at {:.6g}\n",
        r(2, 0), r(2, 1), r(2, 0));
    s += fmt::format(
        "do for [i = 0:{}] {{\n  set title sprintf(\"%s  t = %s s\", {}, word(times, i + 1))\n"
        "  splot {} index i with lines lw 3 lc rgb \"#1f77b4\"{}\n}}\n",
        record.frames.size() - 1, gpString(title), data, extras);
  }
  return s + "unset output\n";
}

PlotReport writeAnimation(const fs::path& dir, const RunRecord& record, const AnimationOptions& o) {
  o.validate();
  PlotReport report;
  if (record.frames.empty()) {
    report.warnings.push_back("animation: the record has no drawings");
    return report;
  }
  writeFileAtomic(dir, stem(o) + ".dat", framesDataText(record));
  writeFileAtomic(dir, stem(o) + ".gp", animationScript(dir, record, o));
  const std::string gnuplot = gnuplotCommand();
  if (!gnuplotFound(gnuplot)) {
    report.warnings.push_back(gnuplot + " not found: no animation written");
    return report;
  }
  if (auto failure = renderGnuplotPng(dir, gnuplot, stem(o) + ".gp", o.file, "")) {
    report.warnings.push_back("gnuplot failed on " + o.file + ": " + *failure);
  } else {
    report.files.push_back(o.file);
  }
  return report;
}

}  // namespace flexplan
