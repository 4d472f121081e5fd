#include "planning/robots/hybrid_serial_parallel/hybrid_redundancy_problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "planning/kinds/inspection.hpp"
#include "planning/robots/dh_chain/dh_chain.hpp"

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr int kRows = 19;

double angleBetween(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0));
}

/// The carriage end pose that puts the platform at `platform` under the tool pose `tool`.
RigidPose carriageUnder(const RigidPose& tool, const RigidPose& platform,
                        const Vector3d& tool_point) {
  RigidPose c;
  c.rotation = tool.rotation * platform.rotation.transpose();
  c.position = tool.position - c.rotation * (platform.position + platform.rotation * tool_point);
  return c;
}

/// Hermite–Catmull–Rom weights of the knots j−1..j+2 around a parameter τ ∈ [0, 1] of segment j.
std::array<double, 4> hermite(double tau) {
  const double t2 = tau * tau, t3 = t2 * tau;
  return {2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + tau, -2 * t3 + 3 * t2, t3 - t2};
}

Eigen::Matrix3Xd polyline(const std::vector<Vector3d>& points) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = points[i];
  return m;
}

/// The robot at a few seam samples: carriage links, base and platform hexagons, legs, torch;
/// the seam itself in the last frame.
void drawSeamFrames(const HybridModel& model, const std::vector<HybridSeamSample>& samples,
                    double speed, RunRecord& rec) {
  HybridData data(model);
  const int n = model.carriageJoints();
  const std::size_t K = samples.size();
  for (std::size_t f = 0; f < 5; ++f) {
    const HybridSeamSample& k = samples[(K - 1) * f / 4];
    const HybridPoses poses = hybridPoses(model, data, k.q.head(n), k.platform);
    RobotFrame frame;
    frame.t = k.s / speed;
    std::vector<Vector3d> arm{Vector3d::Zero()};
    for (const SerialLinkState& link : data.carriage.links) arm.push_back(link.origin);
    arm.push_back(poses.carriage.position);
    frame.polylines.push_back(polyline(arm));
    std::vector<Vector3d> base, top;
    for (std::size_t i = 0; i < 7; ++i) {
      const GoughStewartLegConstants& leg = model.hexapod().leg(static_cast<int>(i % 6));
      const Vector3d a = poses.carriage.position + poses.carriage.rotation * leg.base_point;
      const Vector3d b = poses.carriage.position +
                         poses.carriage.rotation *
                             (k.platform.position + k.platform.rotation * leg.platform_point);
      base.push_back(a);
      top.push_back(b);
      if (i < 6) frame.polylines.push_back(polyline({a, b}));
    }
    frame.polylines.push_back(polyline(base));
    frame.polylines.push_back(polyline(top));
    const Vector3d platform_origin =
        poses.carriage.position + poses.carriage.rotation * k.platform.position;
    frame.polylines.push_back(polyline({platform_origin, poses.tool.position}));
    rec.frames.push_back(frame);
  }
  std::vector<Vector3d> seam;
  for (const HybridSeamSample& k : samples) seam.push_back(k.tool.position);
  rec.frames.back().polylines.push_back(polyline(seam));
  rec.targets = {seam.front(), seam.back()};
}

double positionStd(const HybridSeamSample& k) {
  return std::sqrt(k.covariance.tool.topLeftCorner<3, 3>().trace());
}

/// Error-only figures of one resolution along the seam, as record metrics prefixed by `name`:
/// mean_pose_variance (mm², the objective without the motion term), rms_tool_position_std and
/// max_tool_position_std (m, √tr Σ_P over the samples).
void addErrorMetrics(const std::string& name, const std::vector<HybridSeamSample>& samples,
                     RunRecord& rec) {
  double variance = 0.0, squares = 0.0, worst = 0.0;
  for (const HybridSeamSample& k : samples) {
    variance += k.pose_variance;
    squares += k.covariance.tool.topLeftCorner<3, 3>().trace();
    worst = std::max(worst, positionStd(k));
  }
  const double count = static_cast<double>(samples.size());
  rec.metrics[name + "mean_pose_variance"] = variance / count;
  rec.metrics[name + "rms_tool_position_std"] = std::sqrt(squares / count);
  rec.metrics[name + "max_tool_position_std"] = worst;
}

}  // namespace

HybridRedundancyProblem::HybridRedundancyProblem(const ProblemSpec& spec)
    : PlanningProblem(spec),
      robot_(hybridRobotSpec(spec)),
      model_(std::make_shared<const HybridModel>(robot_.params)) {
  if (!robot_.has_seam)
    throw std::invalid_argument("robot.seam: expected the weld seam (the planning task)");
  const int n = robot_.carriageJoints(), M = knots(), K = samples();
  const auto limit = [&](int j) { return limitOr(spec.limits.q, j, {-kInfinity, kInfinity}); };
  // The "carriage follows" start: each knot's carriage pose holds the platform at home.
  follows_.resize(n * M);
  VectorXd guess = spec.start_q.head(n);
  for (int j = 0; j < M; ++j) {
    const double s = robot_.seam.length() * j / (M - 1);
    const RigidPose target = carriageUnder(robot_.seam.toolPose(s), robot_.params.hexapod_home,
                                           robot_.params.tool_point);
    const SerialChainIkResult ik =
        serialChainInverseKinematics(model_->carriage(), poseCoordinates(target), guess);
    for (int i = 0; i < n; ++i) {
      const auto [lo, hi] = limit(i);
      follows_(j * n + i) = std::clamp(ik.q(i), lo, hi);
    }
    guess = follows_.segment(j * n, n);
  }
  for (int j = 0; j < M; ++j) {
    for (int i = 0; i < n; ++i) {
      const auto [lo, hi] = limit(i);
      const bool prismatic = robot_.params.carriage.joints[static_cast<std::size_t>(i)].type ==
                             SerialJointParams::Type::Prismatic;
      variables_.push_back({"knot" + std::to_string(j + 1) + ".q" + std::to_string(i + 1),
                            prismatic ? "m" : "rad", "carriage joint at a spline knot", lo, hi,
                            follows_(j * n + i)});
    }
  }
  lower_.resize(kRows * K);
  upper_.resize(kRows * K);
  const HybridGoughStewartLimits& h = robot_.hexapod_limits;
  for (int k = 0; k < K; ++k) {
    const std::string at = "s" + std::to_string(k + 1) + ".";
    for (int i = 0; i < 6; ++i) {
      const auto [lo, hi] = limit(n + i);
      lower_(kRows * k + i) = lo;
      upper_(kRows * k + i) = hi;
      names_.push_back(at + "leg" + std::to_string(i + 1));
    }
    for (int i = 0; i < 6; ++i) names_.push_back(at + "cardan" + std::to_string(i + 1));
    for (int i = 0; i < 6; ++i) names_.push_back(at + "spherical" + std::to_string(i + 1));
    names_.push_back(at + "condition");
    lower_.segment(kRows * k + 6, 13).setConstant(-kInfinity);
    upper_.segment(kRows * k + 6, 6).setConstant(h.cardan_limit);
    upper_.segment(kRows * k + 12, 6).setConstant(h.spherical_limit);
    upper_(kRows * k + 18) = h.max_condition;
  }
}

VectorXd HybridRedundancyProblem::carriageAt(const VectorXd& x, double s) const {
  const int n = robot_.carriageJoints(), M = knots();
  const double u = std::clamp(s / robot_.seam.length(), 0.0, 1.0) * (M - 1);
  const int j = std::min(static_cast<int>(u), M - 2);
  const auto knot = [&](int i) { return x.segment(std::clamp(i, 0, M - 1) * n, n); };
  const auto tangent = [&](int i) -> VectorXd {
    return (knot(i + 1) - knot(i - 1)) / ((i == 0 || i == M - 1) ? 1.0 : 2.0);
  };
  const std::array<double, 4> w = hermite(u - j);
  return w[0] * knot(j) + w[1] * tangent(j) + w[2] * knot(j + 1) + w[3] * tangent(j + 1);
}

HybridSeamSample HybridRedundancyProblem::sampleAt(const HybridModel& model, HybridData& data,
                                                   HybridErrorMaps& maps, const VectorXd& q_C,
                                                   double s) const {
  HybridSeamSample out;
  out.s = s;
  out.tool = robot_.seam.toolPose(s);
  out.platform = hybridPlatformPose(model, data, q_C, out.tool);
  hybridErrorMaps(model, data, q_C, out.platform, maps);  // leaves data.hexapod at the platform
  out.q.resize(model.joints());
  out.q.head(q_C.size()) = q_C;
  out.covariance = propagateCovariance(maps, robot_.magnitudes);
  const double rho = robot_.redundancy.orientation_lever;
  const double position = out.covariance.tool.topLeftCorner<3, 3>().trace();
  out.pose_variance =
      1e6 * (position + rho * rho * out.covariance.tool.bottomRightCorner<3, 3>().trace());
  out.carriage_share =
      position > 0.0 ? out.covariance.carriage_at_tool.topLeftCorner<3, 3>().trace() / position
                     : 0.0;
  out.condition = conditionNumber(data.hexapod);
  const Vector3d platform_normal = out.platform.rotation.col(2);
  for (std::size_t i = 0; i < 6; ++i) {
    const Vector3d& u = data.hexapod.legs[i].strut;
    const auto r = static_cast<Eigen::Index>(i);
    out.q(q_C.size() + r) = data.hexapod.legs[i].q(2);
    out.constraints(r) = out.q(q_C.size() + r);
    out.constraints(6 + r) = angleBetween(u, Vector3d::UnitZ());
    out.constraints(12 + r) = angleBetween(u, platform_normal);
  }
  out.constraints(18) = out.condition;
  return out;
}

std::vector<HybridSeamSample> HybridRedundancyProblem::seamSamples(const VectorXd& x) const {
  HybridData data(*model_);
  HybridErrorMaps maps;
  maps.G.resize(6, model_->dhErrors());
  std::vector<HybridSeamSample> out;
  const int K = samples();
  out.reserve(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) {
    const double s = robot_.seam.length() * k / (K - 1);
    out.push_back(sampleAt(*model_, data, maps, carriageAt(x, s), s));
  }
  return out;
}

double HybridRedundancyProblem::objective(const std::vector<HybridSeamSample>& samples,
                                          const VectorXd& x) const {
  double error = 0.0;
  for (const HybridSeamSample& s : samples) error += s.pose_variance;
  const int n = robot_.carriageJoints();
  double motion = 0.0;
  for (int j = 0; j + 1 < knots(); ++j) {
    motion += (x.segment((j + 1) * n, n) - x.segment(j * n, n)).squaredNorm();
  }
  return error / static_cast<double>(samples.size()) + robot_.redundancy.motion_weight * motion;
}

VectorXd HybridRedundancyProblem::carriageParked() const {
  const int n = robot_.carriageJoints();
  VectorXd x(n * knots());
  for (int j = 0; j < knots(); ++j) x.segment(j * n, n) = spec().start_q.head(n);
  return x;
}

double HybridRedundancyProblem::violation(const std::vector<HybridSeamSample>& samples) const {
  double worst = 0.0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    for (int r = 0; r < kRows; ++r) {
      const auto row = static_cast<Eigen::Index>(kRows * k + static_cast<std::size_t>(r));
      const double g = samples[k].constraints(r);
      worst = std::max({worst, lower_(row) - g, g - upper_(row)});
    }
  }
  return worst;
}

void HybridRedundancyProblem::evaluate(const VectorXd& x, bool, NlpEvaluation& out) const {
  out.has_gradients = false;
  try {
    const std::vector<HybridSeamSample> s = seamSamples(x);
    out.objective = objective(s, x);
    out.constraints.resize(numConstraints());
    for (std::size_t k = 0; k < s.size(); ++k) {
      out.constraints.segment<kRows>(static_cast<Eigen::Index>(kRows * k)) = s[k].constraints;
    }
    out.ok = std::isfinite(out.objective) && out.constraints.allFinite();
    if (!out.ok) out.error = "hybrid robot: non-finite objective or constraint";
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
}

RunRecord HybridRedundancyProblem::record(const VectorXd& x) const {
  RunRecord rec;
  rec.planar = false;
  rec.columns = hybridRecordColumns(robot_.carriageJoints());
  std::vector<HybridSeamSample> s;
  try {
    s = seamSamples(x);
  } catch (const std::exception& e) {
    rec.ok = false;
    rec.message = e.what();
    return rec;
  }
  const int n = robot_.carriageJoints();
  rec.table.resize(static_cast<Eigen::Index>(s.size()),
                   static_cast<Eigen::Index>(rec.columns.size()));
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto row = static_cast<Eigen::Index>(k);
    rec.table(row, 0) = s[k].s / robot_.seam.speed;
    rec.table.row(row).segment(1, n + 6) = s[k].q.transpose();
    rec.table.row(row).segment(n + 7, 3) = s[k].tool.position.transpose();
    rec.table.row(row).segment(n + 10, 6) = s[k].covariance.tool.diagonal().cwiseSqrt().transpose();
    rec.table(row, n + 16) = s[k].carriage_share;
    rec.table(row, n + 17) = s[k].condition;
    rec.table(row, n + 18) = positionStd(s[k]);
    rec.table.row(row).segment(n + 19, 2).setConstant(std::nan(""));
  }
  addJointColumnLimits(spec().limits, n + 6, rec);
  rec.metrics["objective"] = objective(s, x);
  rec.metrics["max_violation"] = violation(s);
  double share = 0.0;
  for (const HybridSeamSample& k : s) share += k.carriage_share / static_cast<double>(s.size());
  rec.metrics["mean_carriage_share"] = share;
  addErrorMetrics("", s, rec);
  Eigen::Vector3d axis_variance = Eigen::Vector3d::Zero();
  for (const HybridSeamSample& k : s) axis_variance += k.covariance.tool.diagonal().head<3>();
  Eigen::Index largest = 0;
  axis_variance.maxCoeff(&largest);
  rec.metrics["largest_tool_position_axis"] = static_cast<double>(largest);  // 0 x, 1 y, 2 z
  int column = n + 19;
  for (const auto& [name, knots_x] : {std::pair{"carriage_follows", carriageFollows()},
                                      std::pair{"carriage_parked", carriageParked()}}) {
    const std::string prefix = std::string(name) + "_";
    try {
      const std::vector<HybridSeamSample> naive = seamSamples(knots_x);
      rec.metrics[prefix + "objective"] = objective(naive, knots_x);
      rec.metrics[prefix + "max_violation"] = violation(naive);
      addErrorMetrics(prefix, naive, rec);
      // Relative reduction of the predicted error by the optimized resolution (> 0: smaller).
      rec.metrics["error_reduction_vs_" + std::string(name)] =
          1.0 -
          rec.metrics["rms_tool_position_std"] / rec.metrics[prefix + "rms_tool_position_std"];
      rec.metrics["pose_variance_reduction_vs_" + std::string(name)] =
          1.0 - rec.metrics["mean_pose_variance"] / rec.metrics[prefix + "mean_pose_variance"];
      for (std::size_t k = 0; k < naive.size(); ++k)
        rec.table(static_cast<Eigen::Index>(k), column) = positionStd(naive[k]);
    } catch (const std::exception&) {
      // A naive resolution the hexapod cannot follow (singular): no comparison to report.
    }
    ++column;
  }
  drawSeamFrames(*model_, s, robot_.seam.speed, rec);
  return rec;
}

}  // namespace flexplan
