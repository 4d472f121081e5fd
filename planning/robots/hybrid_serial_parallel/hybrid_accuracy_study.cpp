#include "planning/robots/hybrid_serial_parallel/hybrid_accuracy_study.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "planning/output/gnuplot.hpp"
#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

using Eigen::VectorXd;
using json = nlohmann::ordered_json;

constexpr std::array<double, 4> kScales{1.0, 10.0, 100.0, 300.0};
constexpr std::array<const char*, 6> kAxes{"x", "y", "z", "rx", "ry", "rz"};
constexpr std::array<const char*, 4> kParts{"carriage", "hexapod", "tool", "exact_tool"};
constexpr std::array<const char*, 4> kStdParts{"carriage", "hexapod", "carriage_at_tool", "tool"};

struct Configuration {
  VectorXd carriage_q;
  RigidPose platform;
};

std::pair<double, double> limitOrAll(const ProblemSpec& spec, int joint) {
  if (spec.limits.q.empty()) return {-kInfinity, kInfinity};
  return spec.limits.q[static_cast<std::size_t>(joint)];
}

double uniform(std::mt19937_64& rng, std::pair<double, double> range) {
  return std::uniform_real_distribution<double>(range.first, range.second)(rng);
}

/// A random workspace pose whose legs are within their strokes (limits.q), 1000 tries at most.
Configuration randomConfiguration(const ProblemSpec& spec, const HybridRobotSpec& robot,
                                  const HybridModel& model, HybridData& data,
                                  std::mt19937_64& rng) {
  const int n = robot.carriageJoints();
  for (int attempt = 0; attempt < 1000; ++attempt) {
    Configuration c;
    c.carriage_q.resize(n);
    for (int i = 0; i < n; ++i)
      c.carriage_q(i) = uniform(rng, spec.limits.q[static_cast<std::size_t>(i)]);
    Eigen::Vector3d abg;
    for (int i = 0; i < 3; ++i) {
      c.platform.position(i) =
          uniform(rng, robot.accuracy.platform_position[static_cast<std::size_t>(i)]);
      abg(i) = uniform(rng, robot.accuracy.platform_angles[static_cast<std::size_t>(i)]);
    }
    c.platform.rotation = rotationFromZYX(abg);
    const Vector6d legs = hybridLegLengths(model, data, c.platform);
    bool inside = true;
    for (int i = 0; i < 6; ++i) {
      const auto [lo, hi] = limitOrAll(spec, n + i);
      inside = inside && legs(i) >= lo && legs(i) <= hi;
    }
    if (inside) return c;
  }
  throw std::invalid_argument(
      "robot.accuracy.platform_position: no platform pose of the boxes keeps the legs in limits.q");
}

HybridErrors drawErrors(const HybridErrors& sigma, double scale, std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  HybridErrors e = sigma;
  for (auto& v : e.dh) v *= scale * n01(rng);
  for (auto& v : e.legs) v *= scale * n01(rng);
  for (auto& v : e.joints) v *= scale * n01(rng);
  return e;
}

Vector6d stdDev(const Matrix6d& cov) { return cov.diagonal().cwiseMax(0.0).cwiseSqrt(); }

HybridAccuracySample sampleAt(const HybridModel& model, const HybridRobotSpec& robot,
                              const Configuration& c, HybridErrorMaps& maps) {
  HybridData data(model);
  hybridErrorMaps(model, data, c.carriage_q, c.platform, maps);
  HybridAccuracySample s;
  s.q.resize(model.joints());
  s.q << c.carriage_q, hybridLegLengths(model, data, c.platform);
  s.first_order = firstOrderErrors(maps, robot.errors);
  s.exact = exactErrors(model, c.carriage_q, c.platform, robot.errors);
  const HybridCovariance cov = propagateCovariance(maps, robot.magnitudes);
  s.carriage_std = stdDev(cov.carriage);
  s.hexapod_std = stdDev(cov.hexapod);
  const Eigen::Matrix3d R_C = hybridPoses(model, data, c.carriage_q, c.platform).carriage.rotation;
  Matrix6d to_own = Matrix6d::Zero();
  to_own.topLeftCorner<3, 3>() = R_C.transpose();
  to_own.bottomRightCorner<3, 3>() = R_C.transpose();
  s.hexapod_own_frame_std = stdDev(to_own * cov.hexapod * to_own.transpose());
  s.carriage_at_tool_std = stdDev(cov.carriage_at_tool);
  s.tool_std = stdDev(cov.tool);
  return s;
}

void summarize(HybridAccuracyResult& r) {
  double carriage_p = 0, tool_p = 0, carriage_o = 0, tool_o = 0;
  Eigen::Vector3d mean_abs = Eigen::Vector3d::Zero();
  for (const HybridAccuracySample& s : r.samples) {
    const double c = s.first_order.carriage_at_tool.head<3>().norm(),
                 h = s.first_order.hexapod.head<3>().norm();
    r.carriage_share_fixed +=
        c + h > 0.0 ? c / (c + h) / static_cast<double>(r.samples.size()) : 0.0;
    mean_abs += s.first_order.tool.head<3>().cwiseAbs();
    r.rms_carriage_std += s.carriage_std.cwiseAbs2();
    r.rms_hexapod_std += s.hexapod_std.cwiseAbs2();
    r.rms_hexapod_own_frame_std += s.hexapod_own_frame_std.cwiseAbs2();
    r.rms_carriage_at_tool_std += s.carriage_at_tool_std.cwiseAbs2();
    r.rms_tool_std += s.tool_std.cwiseAbs2();
    carriage_p += s.carriage_at_tool_std.head<3>().squaredNorm();
    tool_p += s.tool_std.head<3>().squaredNorm();
    carriage_o += s.carriage_at_tool_std.tail<3>().squaredNorm();
    tool_o += s.tool_std.tail<3>().squaredNorm();
  }
  const double count = static_cast<double>(r.samples.size());
  for (Vector6d* v : {&r.rms_carriage_std, &r.rms_hexapod_std, &r.rms_carriage_at_tool_std,
                      &r.rms_tool_std, &r.rms_hexapod_own_frame_std}) {
    *v = (*v / count).cwiseSqrt();
  }
  r.carriage_share_position = carriage_p / tool_p;
  r.carriage_share_orientation = carriage_o / tool_o;
  const double largest = r.rms_tool_std.head<3>().maxCoeff(&r.largest_axis);
  r.largest_axis_margin = largest > 0.0 ? 1.0 - r.rms_tool_std.head<3>().minCoeff() / largest : 0.0;
  mean_abs.maxCoeff(&r.largest_axis_fixed);
}

}  // namespace

HybridAccuracyResult hybridAccuracyStudy(const ProblemSpec& spec, int samples, unsigned long seed,
                                         int robots) {
  if (samples < 1 || robots < 1) {
    throw std::invalid_argument(fmt::format(
        "accuracy: expected samples >= 1 and robots >= 1, got {} and {}", samples, robots));
  }
  const HybridRobotSpec& robot = hybridRobotSpec(spec);
  const HybridModel model(robot.params);
  std::mt19937_64 rng(seed);
  HybridAccuracyResult result;
  std::vector<Configuration> poses;
  HybridErrorMaps maps;
  HybridData draw_data(model);
  for (int k = 0; k < samples; ++k) {
    poses.push_back(randomConfiguration(spec, robot, model, draw_data, rng));
    result.samples.push_back(sampleAt(model, robot, poses.back(), maps));
  }
  summarize(result);
  for (double scale : kScales) {
    HybridMonteCarloRow row;
    row.scale = scale;
    double deviation = 0.0, exact2 = 0.0, predicted2 = 0.0;
    long count = 0;
    for (const Configuration& c : poses) {
      HybridData data(model);
      hybridErrorMaps(model, data, c.carriage_q, c.platform, maps);
      predicted2 += robots * scale * scale *
                    propagateCovariance(maps, robot.magnitudes).tool.topLeftCorner<3, 3>().trace();
      for (int m = 0; m < robots; ++m) {
        const HybridErrors e = drawErrors(robot.magnitudes, scale, rng);
        const Vector6d first = firstOrderErrors(maps, e).tool;
        try {
          const Vector6d exact = exactErrors(model, c.carriage_q, c.platform, e).tool;
          deviation += (exact.head<3>() - first.head<3>()).norm() / first.head<3>().norm();
          exact2 += exact.head<3>().squaredNorm();
          ++count;
        } catch (const std::runtime_error&) {
          ++row.failures;  // errors so large that the real hexapod cannot be assembled
        }
      }
    }
    row.relative_deviation = count > 0 ? deviation / static_cast<double>(count) : kInfinity;
    row.rms_ratio =
        std::sqrt(exact2 / count *
                  (static_cast<double>(robots) * static_cast<double>(poses.size())) / predicted2);
    result.monte_carlo.push_back(row);
  }
  return result;
}

HybridAccuracySample hybridAccuracyAt(const ProblemSpec& spec, const VectorXd& q) {
  const HybridRobotSpec& robot = hybridRobotSpec(spec);
  const HybridModel model(robot.params);
  if (q.size() != model.joints()) {
    throw std::invalid_argument(
        fmt::format("--q: expected {} values (carriage joints, then 6 legs), got {}",
                    model.joints(), q.size()));
  }
  HybridData data(model);
  const HybridPoses poses = hybridForwardKinematics(model, data, q, robot.params.hexapod_home);
  if (!poses.converged)
    throw std::invalid_argument("--q: the hexapod forward kinematics did not converge");
  HybridErrorMaps maps;
  HybridAccuracySample s =
      sampleAt(model, robot, {q.head(model.carriageJoints()), poses.platform}, maps);
  return s;
}

std::vector<std::string> hybridAccuracySummary(const HybridAccuracyResult& r) {
  const auto mm = [](const Vector6d& v) {
    return fmt::format("x {:.4f} y {:.4f} z {:.4f} mm, rx {:.4f} ry {:.4f} rz {:.4f} mrad",
                       1e3 * v(0), 1e3 * v(1), 1e3 * v(2), 1e3 * v(3), 1e3 * v(4), 1e3 * v(5));
  };
  std::vector<std::string> lines{
      fmt::format("{} random workspace poses; standard deviations (RMS over poses):",
                  r.samples.size()),
      "  carriage end frame:  " + mm(r.rms_carriage_std),
      "  carriage at tool:    " + mm(r.rms_carriage_at_tool_std),
      "  hexapod at tool:     " + mm(r.rms_hexapod_std),
      "  whole robot (tool):  " + mm(r.rms_tool_std),
      fmt::format(
          "carriage share of the tool error variance: position {:.1f} %, orientation {:.1f} %",
          100 * r.carriage_share_position, 100 * r.carriage_share_orientation),
      fmt::format(
          "  as a ratio of standard deviations (sqrt of the variance share): position {:.1f} "
          "%, orientation {:.1f} %",
          100 * std::sqrt(r.carriage_share_position),
          100 * std::sqrt(r.carriage_share_orientation)),
      fmt::format("largest tool position error along {}, by a margin of {:.1f} % (largest - "
                  "smallest RMS standard deviation, relative){}",
                  kAxes[static_cast<std::size_t>(r.largest_axis)], 100 * r.largest_axis_margin,
                  r.largest_axis_margin < 0.1 ? ": no axis dominates" : ""),
      "  hexapod in its own base frame (carriage end frame): " + mm(r.rms_hexapod_own_frame_std),
      fmt::format("  (the carriage turns that frame with its revolute joints, so the hexapod's "
                  "own axes {} mixed into the base axes)",
                  r.largest_axis_margin < 0.1 ? "are" : "are partly"),
      fmt::format("robot.errors (one real robot): carriage share of |tool position error| {:.1f} "
                  "%, largest along {}",
                  100 * r.carriage_share_fixed,
                  kAxes[static_cast<std::size_t>(r.largest_axis_fixed)]),
      "Monte Carlo on the exact kinematics (errors scaled):"};
  for (const HybridMonteCarloRow& row : r.monte_carlo) {
    lines.push_back(
        fmt::format("  scale {:>5g}: mean |exact - first order| / |first order| = {:.3g}, "
                    "RMS exact / predicted = {:.4f}, not assembled: {}",
                    row.scale, row.relative_deviation, row.rms_ratio, row.failures));
  }
  return lines;
}

namespace {

std::vector<std::string> sampleColumns(int joints) {
  std::vector<std::string> c{"sample"};
  for (int j = 0; j < joints; ++j) c.push_back("q" + std::to_string(j + 1));
  for (const char* part : kParts) {
    for (const char* axis : kAxes) c.push_back(fmt::format("{}_err_{}", part, axis));
  }
  for (const char* part : kStdParts) {
    for (const char* axis : kAxes) c.push_back(fmt::format("{}_std_{}", part, axis));
  }
  return c;
}

void writeSamplesCsv(const std::filesystem::path& file, const HybridAccuracyResult& r) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  const int joints = r.samples.empty() ? 0 : static_cast<int>(r.samples.front().q.size());
  const std::vector<std::string> columns = sampleColumns(joints);
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const HybridAccuracySample& s = r.samples[k];
    out << k + 1;
    const auto put = [&](const auto& v) {
      for (Eigen::Index i = 0; i < v.size(); ++i) out << "," << fmt::format("{:.17g}", v(i));
    };
    put(s.q);
    for (const Vector6d* v :
         {&s.first_order.carriage, &s.first_order.hexapod, &s.first_order.tool, &s.exact.tool})
      put(*v);
    for (const Vector6d* v :
         {&s.carriage_std, &s.hexapod_std, &s.carriage_at_tool_std, &s.tool_std})
      put(*v);
    out << "\n";
  }
}

json vectorJson(const Vector6d& v) { return json::array({v(0), v(1), v(2), v(3), v(4), v(5)}); }

void writeSummaryJson(const std::filesystem::path& file, const HybridAccuracyResult& r) {
  json j;
  j["samples"] = r.samples.size();
  j["rms_std_carriage"] = vectorJson(r.rms_carriage_std);
  j["rms_std_carriage_at_tool"] = vectorJson(r.rms_carriage_at_tool_std);
  j["rms_std_hexapod"] = vectorJson(r.rms_hexapod_std);
  j["rms_std_tool"] = vectorJson(r.rms_tool_std);
  j["carriage_share_position"] = r.carriage_share_position;
  j["carriage_share_orientation"] = r.carriage_share_orientation;
  j["rms_std_hexapod_own_frame"] = vectorJson(r.rms_hexapod_own_frame_std);
  j["largest_axis"] = kAxes[static_cast<std::size_t>(r.largest_axis)];
  j["largest_axis_margin"] = r.largest_axis_margin;
  j["carriage_share_fixed_errors"] = r.carriage_share_fixed;
  j["largest_axis_fixed_errors"] = kAxes[static_cast<std::size_t>(r.largest_axis_fixed)];
  json mc = json::array();
  for (const HybridMonteCarloRow& row : r.monte_carlo) {
    mc.push_back(
        {{"scale", row.scale},
         {"relative_deviation",
          std::isfinite(row.relative_deviation) ? json(row.relative_deviation) : json(nullptr)},
         {"rms_ratio", std::isfinite(row.rms_ratio) ? json(row.rms_ratio) : json(nullptr)},
         {"not_assembled", row.failures}});
  }
  j["monte_carlo"] = mc;
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  out << j.dump(2) << "\n";
}

/// gnuplot column of a samples.csv name.
int column(const std::vector<std::string>& columns, const std::string& name) {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<int>(i) + 1;
  }
  throw std::logic_error("no column " + name);
}

std::string axisFigure(const std::vector<std::string>& columns, const std::string& part,
                       bool orientation) {
  const char* unit = orientation ? "mrad" : "mm";
  std::string plot = "  plot ";
  for (int a = 0; a < 3; ++a) {
    const std::string axis = kAxes[static_cast<std::size_t>(orientation ? a + 3 : a)];
    plot +=
        fmt::format("{}'samples.csv' using 1:(1000*${}) with linespoints pt 7 ps 0.4 title '{}'",
                    a ? ", " : "", column(columns, part + "_err_" + axis), axis);
  }
  return fmt::format(
      "  set datafile separator ','\n  set key autotitle columnhead\n  set grid\n"
      "  set title '{} {} error per workspace pose (first order, robot.errors)'\n"
      "  set xlabel 'pose'\n  set ylabel '{}'\n{}\n",
      part, orientation ? "orientation" : "position", unit, plot);
}

std::string comparisonFigure(const std::vector<std::string>& columns, bool orientation) {
  std::string plot = "  plot ";
  int i = 0;
  for (const char* part : {"carriage_at_tool", "hexapod", "tool"}) {
    const int c = column(columns, std::string(part) + "_std_" + (orientation ? "rx" : "x"));
    plot += fmt::format(
        "{}'samples.csv' using 1:(1000*sqrt(${}**2+${}**2+${}**2)) with linespoints pt 7 ps 0.4 "
        "title '{}'",
        i++ ? ", " : "", c, c + 1, c + 2, part);
  }
  return fmt::format(
      "  set datafile separator ','\n  set grid\n"
      "  set title 'absolute {} error (standard deviation, error_magnitudes)'\n"
      "  set xlabel 'pose'\n  set ylabel '{}'\n{}\n",
      orientation ? "orientation" : "position", orientation ? "mrad" : "mm", plot);
}

}  // namespace

std::vector<std::string> writeHybridAccuracy(const std::filesystem::path& dir,
                                             const HybridAccuracyResult& r) {
  std::filesystem::create_directories(dir);
  writeSamplesCsv(dir / "samples.csv", r);
  writeSummaryJson(dir / "summary.json", r);
  const int joints = r.samples.empty() ? 0 : static_cast<int>(r.samples.front().q.size());
  const std::vector<std::string> columns = sampleColumns(joints);
  std::vector<GnuplotFigure> figures;
  for (const char* part : {"carriage", "hexapod", "tool"}) {
    figures.push_back({std::string(part) + "_position", axisFigure(columns, part, false)});
    figures.push_back({std::string(part) + "_orientation", axisFigure(columns, part, true)});
  }
  figures.push_back({"comparison_position", comparisonFigure(columns, false)});
  figures.push_back({"comparison_orientation", comparisonFigure(columns, true)});
  GnuplotScriptOptions options;
  options.file = "plots.gp";
  options.header = "# Accuracy study plots (flexplan accuracy); reads samples.csv.\n";
  return drawGnuplotFigures(dir, options, figures).warnings;
}

}  // namespace flexplan
