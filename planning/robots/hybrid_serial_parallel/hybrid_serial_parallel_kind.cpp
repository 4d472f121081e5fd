#include "planning/kinds/inspection.hpp"
#include "planning/kinds/accuracy.hpp"
#include "planning/robots/hybrid_serial_parallel/hybrid_serial_parallel_kind.hpp"

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "planning/spec/schema.hpp"
#include "planning/robots/hybrid_serial_parallel/hybrid_accuracy_study.hpp"
#include "planning/robots/hybrid_serial_parallel/hybrid_redundancy_problem.hpp"
#include "planning/robots/dh_chain/dh_chain.hpp"
#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

using namespace schema;
using Eigen::Vector3d;

const MapSchema kCircle{{{"radius"}, {"angles"}, {"points"}}};
const MapSchema kGoughStewart{{{"base", true, Shape::Map, &kCircle},
                          {"platform", true, Shape::Map, &kCircle},
                          {"home"},
                          {"cardan_limit"},
                          {"spherical_limit"},
                          {"max_condition"}}};
const MapSchema kTool{{{"position"}}};
const MapSchema kCarriageErrors{{{"theta"}, {"d"}, {"a"}, {"alpha"}}};
const MapSchema kGoughStewartErrors{{{"legs"}, {"base_points"}, {"platform_points"}}};
const MapSchema kErrors{{{"carriage", false, Shape::Map, &kCarriageErrors},
                         {"hexapod", false, Shape::Map, &kGoughStewartErrors}}};
const MapSchema kAccuracy{
    {{"samples"}, {"seed"}, {"robots"}, {"platform_position"}, {"platform_angles"}}};
const MapSchema kRedundancy{{{"orientation_lever"}, {"motion_weight"}, {"knots"}}};
const MapSchema kSeam{{{"start", true},
                       {"direction"},
                       {"wall_normal"},
                       {"straight_length"},
                       {"arc_radius"},
                       {"arc_angle"},
                       {"work_angle"},
                       {"speed"},
                       {"samples"}}};

/// The robot section's table; built on first use because it embeds the serial_chain kind's.
const MapSchema& hybridSchema() {
  static const MapSchema schema{{{"type", true},
                                 {"carriage", true, Shape::Map, &dhChainSchema()},
                                 {"hexapod", true, Shape::Map, &kGoughStewart},
                                 {"tool", false, Shape::Map, &kTool},
                                 {"errors", false, Shape::Map, &kErrors},
                                 {"error_magnitudes", false, Shape::Map, &kErrors},
                                 {"accuracy", false, Shape::Map, &kAccuracy},
                                 {"redundancy", false, Shape::Map, &kRedundancy},
                                 {"seam", false, Shape::Map, &kSeam}}};
  return schema;
}

/// One number for all n entries, or a list of n.
std::vector<double> numbersOrOne(const At& at, int n, Bound bound) {
  if (at.node.IsScalar())
    return std::vector<double>(static_cast<std::size_t>(n), number(at, bound));
  return jointNumbers(at, n, bound);
}

std::array<Vector3d, 6> sixPoints(const At& at) {
  const std::vector<At> items = sequence(at, "a list of 6 points [x, y, z]");
  if (items.size() != 6) at.fail("expected 6 points, got " + std::to_string(items.size()));
  std::array<Vector3d, 6> points;
  for (std::size_t i = 0; i < 6; ++i) points[i] = vector3(items[i]);
  return points;
}

/// {radius, angles} on a circle in the plate's x–y plane, or {points}.
std::array<Vector3d, 6> plate(const MapReader& r) {
  if (auto p = r.optional("points")) {
    r.refuse({"radius", "angles"},
             "not allowed with points (give either points or radius and angles)");
    return sixPoints(*p);
  }
  const double radius = number(r.required("radius"), Bound::Positive);
  const std::vector<double> angles = jointNumbers(r.required("angles"), 6);
  std::array<Vector3d, 6> points;
  for (std::size_t i = 0; i < 6; ++i) {
    points[i] = radius * Vector3d(std::cos(angles[i]), std::sin(angles[i]), 0.0);
  }
  return points;
}

/// Point errors: one number for every coordinate, or 6 points.
std::array<Vector3d, 6> pointErrors(const At& at, Bound bound) {
  if (at.node.IsScalar()) {
    std::array<Vector3d, 6> points;
    points.fill(Vector3d::Constant(number(at, bound)));
    return points;
  }
  return sixPoints(at);
}

HybridErrors parseErrors(const std::optional<MapReader>& r, int n, Bound bound) {
  HybridErrors e;
  e.dh = Eigen::VectorXd::Zero(4 * n);
  if (!r) return e;
  if (auto c = r->map("carriage")) {
    const char* keys[] = {"theta", "d", "a", "alpha"};
    for (int k = 0; k < 4; ++k) {
      if (auto v = c->optional(keys[k])) {
        const std::vector<double> values = numbersOrOne(*v, n, bound);
        for (int i = 0; i < n; ++i) e.dh(k * n + i) = values[static_cast<std::size_t>(i)];
      }
    }
  }
  if (auto h = r->map("hexapod")) {
    if (auto v = h->optional("legs")) {
      const std::vector<double> legs = numbersOrOne(*v, 6, bound);
      for (int i = 0; i < 6; ++i) e.legs(i) = legs[static_cast<std::size_t>(i)];
    }
    std::array<Vector3d, 6> base, platform;
    base.fill(Vector3d::Zero());
    platform.fill(Vector3d::Zero());
    if (auto v = h->optional("base_points")) base = pointErrors(*v, bound);
    if (auto v = h->optional("platform_points")) platform = pointErrors(*v, bound);
    for (int i = 0; i < 6; ++i) {
      e.joints.segment<3>(6 * i) = base[static_cast<std::size_t>(i)];
      e.joints.segment<3>(6 * i + 3) = platform[static_cast<std::size_t>(i)];
    }
  }
  return e;
}

void parseGoughStewart(const MapReader& r, HybridRobotSpec& robot) {
  setGoughStewartJoints(robot.params.hexapod, plate(*r.map("base")), plate(*r.map("platform")));
  if (auto v = r.optional("home")) {
    const std::vector<double> home = jointNumbers(*v, 6);
    robot.params.hexapod_home = rigidPose(Pose6(Eigen::Map<const Pose6>(home.data())));
  } else {
    robot.params.hexapod_home.position = Vector3d(0.0, 0.0, 0.5);
  }
  HybridGoughStewartLimits& limits = robot.hexapod_limits;
  if (auto v = r.optional("cardan_limit")) limits.cardan_limit = number(*v, Bound::Positive);
  if (auto v = r.optional("spherical_limit")) limits.spherical_limit = number(*v, Bound::Positive);
  if (auto v = r.optional("max_condition")) {
    limits.max_condition = number(*v, Bound::Positive);
    if (limits.max_condition < 1.0)
      v->fail("expected >= 1, got " + formatNumber(limits.max_condition));
  }
}

std::array<std::pair<double, double>, 3> threeIntervals(const At& at) {
  const std::vector<At> items = sequence(at, "a list of 3 intervals [lo, hi]");
  if (items.size() != 3) at.fail("expected 3 intervals, got " + std::to_string(items.size()));
  return {interval(items[0]), interval(items[1]), interval(items[2])};
}

void parseAccuracy(const MapReader& r, HybridAccuracySettings& a) {
  if (auto v = r.optional("samples")) a.samples = static_cast<int>(integer(*v, 1, 1000000));
  if (auto v = r.optional("seed")) a.seed = static_cast<unsigned long>(integer(*v, 0));
  if (auto v = r.optional("robots")) a.robots = static_cast<int>(integer(*v, 1, 1000000));
  if (auto v = r.optional("platform_position")) a.platform_position = threeIntervals(*v);
  if (auto v = r.optional("platform_angles")) a.platform_angles = threeIntervals(*v);
}

Vector3d unitVector(const At& at) {
  const Vector3d v = vector3(at);
  if (!(v.norm() > 1e-12)) at.fail("expected a non-zero direction, got [0, 0, 0]");
  return v.normalized();
}

HybridSeam parseSeam(const MapReader& r) {
  HybridSeam seam;
  seam.start = vector3(r.required("start"));
  if (auto v = r.optional("direction")) seam.direction = unitVector(*v);
  if (auto v = r.optional("wall_normal")) seam.wall_normal = unitVector(*v);
  if (std::abs(seam.direction.dot(seam.wall_normal)) > 1e-9) {
    (r.has("wall_normal") ? *r.optional("wall_normal") : r.at())
        .fail("expected wall_normal perpendicular to direction (the seam lies on the wall)");
  }
  if (auto v = r.optional("straight_length")) seam.straight_length = number(*v, Bound::NonNegative);
  if (auto v = r.optional("arc_radius")) seam.arc_radius = number(*v, Bound::Positive);
  if (auto v = r.optional("arc_angle")) seam.arc_angle = number(*v);
  if (auto v = r.optional("work_angle")) seam.work_angle = number(*v);
  if (auto v = r.optional("speed")) seam.speed = number(*v, Bound::Positive);
  if (auto v = r.optional("samples")) seam.samples = static_cast<int>(integer(*v, 2, 10000));
  if (!(seam.length() > 0.0))
    r.at().fail("expected a seam of positive length (straight_length or arc_angle)");
  return seam;
}

std::shared_ptr<const RobotSpec> parseHybrid(const MapReader& r) {
  auto robot = std::make_shared<HybridRobotSpec>();
  const MapReader carriage = *r.map("carriage");
  if (text(carriage.required("type")) != "serial_chain") {
    carriage.required("type").fail(
        "expected serial_chain (the carriage is a serial_chain section)");
  }
  const auto chain = parseDhChain(carriage);
  robot->params.carriage = static_cast<const SerialChainRobotSpec&>(*chain).params;
  parseGoughStewart(*r.map("hexapod"), *robot);
  if (auto t = r.map("tool")) {
    if (auto v = t->optional("position")) robot->params.tool_point = vector3(*v);
  }
  const int n = robot->carriageJoints();
  robot->errors = parseErrors(r.map("errors"), n, Bound::Any);
  robot->magnitudes = parseErrors(r.map("error_magnitudes"), n, Bound::NonNegative);
  if (auto a = r.map("accuracy")) parseAccuracy(*a, robot->accuracy);
  if (auto d = r.map("redundancy")) {
    if (auto v = d->optional("orientation_lever")) {
      robot->redundancy.orientation_lever = number(*v, Bound::NonNegative);
    }
    if (auto v = d->optional("motion_weight"))
      robot->redundancy.motion_weight = number(*v, Bound::NonNegative);
    if (auto v = d->optional("knots"))
      robot->redundancy.knots = static_cast<int>(integer(*v, 2, 1000));
  }
  if (auto s = r.map("seam")) {
    robot->has_seam = true;
    robot->seam = parseSeam(*s);
  }
  try {
    robot->params.validate();
  } catch (const std::invalid_argument& e) {
    failValidation(r.at(), e.what(), "");
  }
  return robot;
}

InspectionReport hybridKinematics(const ProblemSpec& spec, const KinematicsQuery& query) {
  const HybridRobotSpec& robot = hybridRobotSpec(spec);
  const HybridModel model(robot.params);
  HybridData data(model);
  const int n = model.carriageJoints();
  InspectionReport report;
  Eigen::VectorXd q(model.joints());
  if (query.pose) {
    Eigen::VectorXd carriage_q = spec.start_q.head(n);
    if (query.fixed_joints) {
      if (query.fixed_joints->size() != n) {
        throw std::invalid_argument("--carriage: expected " + std::to_string(n) +
                                    " values (the carriage joints), got " +
                                    std::to_string(query.fixed_joints->size()));
      }
      carriage_q = *query.fixed_joints;
    }
    const RigidPose platform = hybridPlatformPose(model, data, carriage_q, rigidPose(*query.pose));
    q << carriage_q, hybridLegLengths(model, data, platform);
  } else {
    q = *query.q;
  }
  const HybridPoses poses = hybridForwardKinematics(model, data, q, robot.params.hexapod_home);
  if (!poses.converged) {
    throw std::invalid_argument(
        "--q: the hexapod forward kinematics did not converge from robot.hexapod.home");
  }
  Eigen::MatrixXd J(6, model.joints());
  hybridToolJacobian(model, data, q.head(n), poses.platform, J);
  report.vector("q", q);
  addPoseAndJacobian(report, poseCoordinates(poses.tool), poses.tool.rotation, J);
  report.pose("carriage_pose", poseCoordinates(poses.carriage));
  report.matrix("carriage_rotation", poses.carriage.rotation);
  report.pose("platform_pose", poseCoordinates(poses.platform));
  report.vector("leg_lengths", q.tail<6>(), "m");
  hybridLegLengths(model, data, poses.platform);
  report.scalar("hexapod_condition", conditionNumber(data.hexapod));
  return report;
}

InspectionReport hybridDynamics(const ProblemSpec& spec, const DynamicsQuery& query) {
  if (!query.q || !query.qd || !query.qdd) {
    throw std::invalid_argument(
        "dynamics: hybrid_serial_parallel needs the joint motion q, qd and qdd (--q, --qd, --qdd)");
  }
  const HybridRobotSpec& robot = hybridRobotSpec(spec);
  const SerialChainModel carriage(robot.params.carriage);
  SerialChainData data(carriage);
  const int n = carriage.joints();
  Eigen::VectorXd tau(n), gravity(n);
  inverseDynamics(carriage, data, query.q->head(n), query.qd->head(n), query.qdd->head(n), tau);
  gravityTorque(carriage, data, query.q->head(n), gravity);
  InspectionReport report;
  // The hexapod of this kind is a kinematic model (no masses): its legs carry no load here.
  report.vector("carriage_tau", tau);
  report.vector("carriage_gravity", gravity);
  return report;
}

AccuracyReport hybridAccuracy(const ProblemSpec& spec, const AccuracyQuery& query) {
  AccuracyReport report;
  InspectionReport& v = report.values;
  if (query.q) {
    const HybridAccuracySample s = hybridAccuracyAt(spec, *query.q);
    v.vector("q", s.q);
    v.vector("carriage_error", s.first_order.carriage, "m, rad");
    v.vector("hexapod_error", s.first_order.hexapod, "m, rad");
    v.vector("carriage_error_at_tool", s.first_order.carriage_at_tool, "m, rad");
    v.vector("tool_error", s.first_order.tool, "m, rad");
    v.vector("exact_tool_error", s.exact.tool, "m, rad");
    v.vector("carriage_std", s.carriage_std, "m, rad");
    v.vector("hexapod_std", s.hexapod_std, "m, rad");
    v.vector("hexapod_own_frame_std", s.hexapod_own_frame_std, "m, rad");
    v.vector("carriage_at_tool_std", s.carriage_at_tool_std, "m, rad");
    v.vector("tool_std", s.tool_std, "m, rad");
    report.lines.push_back(
        "first-order errors of robot.errors and standard deviations of robot.error_magnitudes "
        "(base frame: x, y, z, rx, ry, rz)");
    return report;
  }
  const HybridRobotSpec& robot = hybridRobotSpec(spec);
  const int samples = query.samples > 0 ? query.samples : robot.accuracy.samples;
  const HybridAccuracyResult result =
      hybridAccuracyStudy(spec, samples, query.seed.value_or(robot.accuracy.seed),
                          query.robots.value_or(robot.accuracy.robots));
  report.warnings = writeHybridAccuracy(query.out_dir, result);
  report.files = {"samples.csv", "summary.json", "plots.gp"};
  report.lines = hybridAccuracySummary(result);
  v.scalar("samples", samples);
  v.scalar("carriage_share_position", result.carriage_share_position);
  v.scalar("carriage_share_orientation", result.carriage_share_orientation);
  v.scalar("largest_axis", result.largest_axis, "0 x, 1 y, 2 z");
  v.scalar("largest_axis_margin", result.largest_axis_margin);
  v.scalar("carriage_share_fixed_errors", result.carriage_share_fixed);
  v.scalar("largest_axis_fixed_errors", result.largest_axis_fixed, "0 x, 1 y, 2 z");
  v.vector("rms_std_carriage", result.rms_carriage_std, "m, rad");
  v.vector("rms_std_carriage_at_tool", result.rms_carriage_at_tool_std, "m, rad");
  v.vector("rms_std_hexapod", result.rms_hexapod_std, "m, rad");
  v.vector("rms_std_hexapod_own_frame", result.rms_hexapod_own_frame_std, "m, rad");
  v.vector("rms_std_tool", result.rms_tool_std, "m, rad");
  Eigen::MatrixXd mc(static_cast<Eigen::Index>(result.monte_carlo.size()), 4);
  for (std::size_t i = 0; i < result.monte_carlo.size(); ++i) {
    const HybridMonteCarloRow& row = result.monte_carlo[i];
    mc.row(static_cast<Eigen::Index>(i)) << row.scale, row.relative_deviation, row.rms_ratio,
        row.failures;
  }
  v.matrix("monte_carlo", mc, "scale, relative deviation, RMS ratio, not assembled");
  return report;
}

/// An upper bound of the tool point's distance from the carriage's end frame, m: through any
/// leg i the tool is at A_i + (leg of length l_i <= its stroke's upper end) − R b_i + R t, so
/// |A_i| + l_i,max + |b_i| + |t|; the smallest over the legs. Infinite without finite strokes.
double goughStewartReachBound(const HybridRobotSpec& robot,
                         const std::vector<std::pair<double, double>>& q_limits) {
  const int n = robot.carriageJoints();
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 6; ++i) {
    const std::size_t j = static_cast<std::size_t>(n + i);
    if (j >= q_limits.size()) continue;
    const GoughStewartLegParams& leg = robot.params.hexapod.legs[static_cast<std::size_t>(i)];
    best = std::min(best, leg.base_point.norm() + std::abs(q_limits[j].second) +
                              leg.platform_point.norm() + robot.params.tool_point.norm());
  }
  return best;
}

/// Refuses a seam with a point no carriage pose and leg strokes can reach (a sufficient test:
/// farther from the base than the carriage's and the hexapod's reach bounds together), at the
/// seam's ends and its spline knots.
void requireSeamWithinReach(const ProblemSpec& spec, const HybridRobotSpec& robot) {
  const double reach = serialChainReachBound(robot.params.carriage, spec.limits.q) +
                       goughStewartReachBound(robot, spec.limits.q);
  const int points = std::max(robot.redundancy.knots, 2);
  for (int k = 0; k < points; ++k) {
    const double s = robot.seam.length() * k / (points - 1);
    const double distance = robot.seam.toolPose(s).position.norm();
    if (distance > reach) {
      throw std::invalid_argument(
          "robot.seam: out of reach: the seam point at arc length " + formatNumber(s) + " m is " +
          formatNumber(distance) + " m from the base, the robot reaches at most " +
          formatNumber(reach) + " m (carriage links, hexapod joints and leg strokes limits.q)");
    }
  }
}

void validateHybridProblem(const ProblemSpec& spec) {
  const HybridRobotSpec& robot = hybridRobotSpec(spec);
  if (!robot.has_seam)
    throw std::invalid_argument("robot.seam: expected the weld seam (the planning task)");
  if (spec.limits.q.empty()) {
    throw std::invalid_argument("limits.q: expected the carriage ranges and leg strokes (" +
                                std::to_string(robot.joints()) + " intervals)");
  }
  for (int j = 0; j < robot.carriageJoints(); ++j) {
    const auto [lo, hi] = spec.limits.q[static_cast<std::size_t>(j)];
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      throw std::invalid_argument("limits.q: expected finite carriage ranges, joint " +
                                  std::to_string(j + 1) + " is unbounded");
    }
  }
  requireSeamWithinReach(spec, robot);
}


/// The shared sections' keys this kind takes.
const schema::SectionTables& hybridSectionTables() {
  static const schema::MapSchema trajectory = schema::only(schema::trajectoryTable(), {"form"});
  static const schema::SectionTables tables = [] {
    schema::SectionTables t;
    t.goal = &schema::exactGoalTable();
    t.trajectory = &trajectory;
    return t;
  }();
  return tables;
}

}  // namespace

double HybridSeam::length() const { return straight_length + arc_radius * std::abs(arc_angle); }

RigidPose HybridSeam::toolPose(double s) const {
  const Vector3d n = wall_normal;
  const Vector3d t0 = direction;
  const Vector3d b = n.cross(t0);  // in the wall plane, ⟂ t0: the side a positive arc turns to
  Vector3d p, t;
  if (s <= straight_length) {
    p = start + s * t0;
    t = t0;
  } else {
    const double phi = (s - straight_length) / arc_radius * (arc_angle >= 0.0 ? 1.0 : -1.0);
    const Vector3d centre = start + straight_length * t0 + arc_radius * (arc_angle >= 0 ? b : -b);
    const Vector3d from_centre = (arc_angle >= 0 ? -b : b) * arc_radius;
    const Eigen::AngleAxisd turn(phi, n);
    p = centre + turn * from_centre;
    t = turn * t0;
  }
  const Vector3d z = Eigen::AngleAxisd(work_angle, t) * (-n);
  RigidPose pose;
  pose.position = p;
  pose.rotation.col(0) = t.cross(z);
  pose.rotation.col(1) = t;
  pose.rotation.col(2) = z;
  return pose;
}

RigidPose rigidPose(const Pose6& pose) { return {pose.head<3>(), rotationFromZYX(pose.tail<3>())}; }

Pose6 poseCoordinates(const RigidPose& pose) {
  Pose6 out;
  out << pose.position, zyxFromRotation(pose.rotation);
  return out;
}

const HybridRobotSpec& hybridRobotSpec(const ProblemSpec& spec) {
  return robotSpecAs<HybridRobotSpec>(spec, "hybrid_serial_parallel");
}

std::vector<std::string> hybridRecordColumns(int carriage_joints) {
  std::vector<std::string> columns{"t"};
  for (int j = 0; j < carriage_joints + 6; ++j) columns.push_back(fmt::format("q{}", j + 1));
  for (const char* c : {"tool_x", "tool_y", "tool_z", "sigma_x", "sigma_y", "sigma_z", "sigma_rx",
                        "sigma_ry", "sigma_rz", "carriage_share", "condition", "sigma_p",
                        "follows_sigma_p", "parked_sigma_p"}) {
    columns.push_back(c);
  }
  return columns;
}

RobotKind hybridSerialParallelKind() {
  RobotKind kind;
  kind.name = "hybrid_serial_parallel";
  kind.summary = "serial chain (carriage) carrying a 6-UPS hexapod; composed kinematic error model";
  kind.schema = &hybridSchema();
  kind.parse = &parseHybrid;
  kind.rules.objectives = {"pose_error"};
  kind.rules.gradients = {"finite_difference"};
  kind.sections = hybridSectionTables();
  kind.validate = &validateHybridProblem;
  kind.makeProblem = [](const ProblemSpec& spec,
                        const Formulation&) -> std::unique_ptr<PlanningProblem> {
    return std::make_unique<HybridRedundancyProblem>(spec);
  };
  kind.recordColumns = [](const ProblemSpec& spec) {
    return hybridRecordColumns(hybridRobotSpec(spec).carriageJoints());
  };
  kind.provide(KinematicsCapability{&hybridKinematics});
  kind.provide(DynamicsCapability{&hybridDynamics});
  kind.provide(AccuracyCapability{&hybridAccuracy});
  return kind;
}

}  // namespace flexplan
