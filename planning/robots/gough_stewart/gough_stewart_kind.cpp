#include "planning/kinds/inspection.hpp"
#include "planning/robots/gough_stewart/gough_stewart_kind.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "planning/spec/schema.hpp"
#include "planning/robots/gough_stewart/gough_stewart_control.hpp"
#include "planning/robots/gough_stewart/gough_stewart_problem.hpp"
#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

using namespace schema;

const MapSchema kPoints{{{"radius"}, {"angles"}, {"points"}}};
const MapSchema kPlatform{{{"radius"}, {"angles"}, {"points"}, {"mass"}, {"com"}, {"inertia"}}};
const MapSchema kStrutBody{{{"mass"}, {"com"}, {"inertia"}}};
const MapSchema kRing{{{"mass"}, {"inertia"}}};
const MapSchema kStrutFriction{{{"length_dry"}, {"length_viscous"}, {"alpha_dry"}, {"beta_dry"}}};
const MapSchema kPath{{{"center", true}, {"radius", true}, {"inclination"}, {"orientation"}}};
const MapSchema kGoughStewart{{{"type", true},
                               {"gravity"},
                               {"base", true, Shape::Map, &kPoints},
                               {"platform", true, Shape::Map, &kPlatform},
                               {"leg_frames"},
                               {"ring", false, Shape::Map, &kRing},
                               {"stator", false, Shape::Map, &kStrutBody},
                               {"slider", false, Shape::Map, &kStrutBody},
                               {"friction", false, Shape::Map, &kStrutFriction},
                               {"coulomb_smoothing"},
                               {"cardan_limit"},
                               {"max_platform_speed"},
                               {"max_condition"},
                               {"path", false, Shape::Map, &kPath}}};

/// Six points: {radius, angles} (in the x–y plane) or {points: [[x, y, z], ...]}.
std::array<Eigen::Vector3d, 6> parsePoints(const MapReader& r) {
  std::array<Eigen::Vector3d, 6> points;
  if (auto v = r.optional("points")) {
    r.refuse({"radius", "angles"}, "not allowed together with points");
    const std::vector<At> items = sequence(*v, "6 points [x, y, z]");
    requireSize(*v, 6, items.size(), "one point per leg");
    for (std::size_t j = 0; j < 6; ++j) points[j] = vector3(items[j]);
    return points;
  }
  const double radius = number(r.required("radius"), Bound::Positive);
  const At angles_at = r.required("angles");
  const std::vector<double> angles = numbers(angles_at);
  requireSize(angles_at, 6, angles.size(), "one angle per leg, rad");
  for (std::size_t j = 0; j < 6; ++j) {
    points[j] = radius * Eigen::Vector3d(std::cos(angles[j]), std::sin(angles[j]), 0.0);
  }
  return points;
}

/// [transverse, axial] moments of inertia about the COM: (ixx, iyy, izz) with the axial one on
/// the body's axis (ring: z₁, stator: y₂, slider: z₃).
std::array<double, 6> axisymmetricInertia(const At& at, int axial_axis) {
  const std::vector<double> values = numbers(at, Bound::NonNegative);
  requireSize(at, 2, values.size(), "[transverse, axial], kg m^2");
  std::array<double, 6> inertia{values[0], values[0], values[0], 0.0, 0.0, 0.0};
  inertia[static_cast<std::size_t>(axial_axis)] = values[1];
  return inertia;
}

void parseBodies(const MapReader& r, GoughStewartParams& p) {
  GoughStewartBodyParams ring, stator, slider;
  if (auto b = r.map("ring")) {
    if (auto v = b->optional("mass")) ring.mass = number(*v, Bound::NonNegative);
    if (auto v = b->optional("inertia")) ring.inertia = axisymmetricInertia(*v, 2);
  }
  if (auto b = r.map("stator")) {
    if (auto v = b->optional("mass")) stator.mass = number(*v, Bound::NonNegative);
    if (auto v = b->optional("com")) stator.com = Eigen::Vector3d(0.0, number(*v), 0.0);
    if (auto v = b->optional("inertia")) stator.inertia = axisymmetricInertia(*v, 1);
  }
  if (auto b = r.map("slider")) {
    if (auto v = b->optional("mass")) slider.mass = number(*v, Bound::NonNegative);
    if (auto v = b->optional("com")) slider.com = Eigen::Vector3d(0.0, 0.0, -number(*v));
    if (auto v = b->optional("inertia")) slider.inertia = axisymmetricInertia(*v, 2);
  }
  GoughStewartStrutFriction friction;
  if (auto f = r.map("friction")) {
    if (auto v = f->optional("length_dry")) friction.length_dry = number(*v, Bound::NonNegative);
    if (auto v = f->optional("length_viscous")) {
      friction.length_viscous = number(*v, Bound::NonNegative);
    }
    if (auto v = f->optional("alpha_dry")) friction.alpha_dry = number(*v, Bound::NonNegative);
    if (auto v = f->optional("beta_dry")) friction.beta_dry = number(*v, Bound::NonNegative);
  }
  for (GoughStewartLegParams& leg : p.legs) {
    leg.ring = ring;
    leg.stator = stator;
    leg.slider = slider;
    leg.friction = friction;
  }
}

void parsePlatformBody(const MapReader& r, GoughStewartBodyParams& body) {
  if (auto v = r.optional("mass")) body.mass = number(*v, Bound::NonNegative);
  if (auto v = r.optional("com")) body.com = vector3(*v);
  if (auto v = r.optional("inertia")) {
    const std::vector<double> values = numbers(*v, Bound::NonNegative);
    requireSize(*v, 3, values.size(), "[ixx, iyy, izz] about the COM, kg m^2");
    body.inertia = {values[0], values[1], values[2], 0.0, 0.0, 0.0};
  }
}

void parsePath(const MapReader& r, GoughStewartRobotSpec& robot) {
  robot.has_path = true;
  robot.path.center = vector3(r.required("center"));
  robot.path.radius = number(r.required("radius"), Bound::Positive);
  if (auto v = r.optional("inclination")) robot.path.inclination = number(*v);
  if (auto v = r.optional("orientation"))
    robot.path.orientation = vector3(*v, "alpha, beta, gamma");
}

std::shared_ptr<const RobotSpec> parseGoughStewart(const MapReader& r) {
  auto robot = std::make_shared<GoughStewartRobotSpec>();
  GoughStewartParams& p = robot->params;
  if (auto v = r.optional("gravity")) p.gravity = vector3(*v, "gx, gy, gz");
  const std::array<Eigen::Vector3d, 6> base = parsePoints(*r.map("base"));
  const MapReader platform = *r.map("platform");
  const std::array<Eigen::Vector3d, 6> top = parsePoints(platform);
  parsePlatformBody(platform, p.platform);
  bool radial = true;
  if (auto v = r.optional("leg_frames")) radial = choice(*v, {"radial", "global"}) == "radial";
  for (std::size_t j = 0; j < 6; ++j) {
    p.legs[j].base_point = base[j];
    p.legs[j].platform_point = top[j];
    p.legs[j].frame_angle = radial ? std::atan2(base[j].y(), base[j].x()) : 0.0;
  }
  parseBodies(r, p);
  if (auto v = r.optional("coulomb_smoothing"))
    p.coulomb_smoothing = number(*v, Bound::NonNegative);
  if (auto v = r.optional("cardan_limit")) robot->cardan_limit = number(*v, Bound::Positive);
  if (auto v = r.optional("max_platform_speed")) {
    robot->max_platform_speed = number(*v, Bound::Positive);
  }
  if (auto v = r.optional("max_condition")) {
    robot->max_condition = number(*v, Bound::Positive);
    if (robot->max_condition < 1.0) v->expected("a number >= 1 (a condition number)");
  }
  if (auto path = r.map("path")) parsePath(*path, *robot);
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    failValidation(r.at(), e.what(), "gough_stewart: ");
  }
  return robot;
}

Eigen::VectorXd legRow(const GoughStewartData& data, int coordinate) {
  Eigen::VectorXd v(6);
  for (int j = 0; j < 6; ++j) v(j) = data.legs[static_cast<std::size_t>(j)].q(coordinate);
  return v;
}

/// The pose of the query: --pose, or forward kinematics of --q (leg lengths) from start.pose.
Pose6 queryPose(const ProblemSpec& spec, const GoughStewartModel& model,
                const std::optional<Pose6>& pose, const std::optional<Eigen::VectorXd>& q,
                InspectionReport& report) {
  if (pose) return *pose;
  // No leg lengths (start.q is all zeros unless given): the problem's start pose.
  if (!q || q->isZero()) return spec.start_pose;
  GoughStewartData data(model);
  const GoughStewartFkResult fk = forwardKinematics(model, data, *q, spec.start_pose);
  if (fk.status != GoughStewartFkStatus::Converged) {
    throw std::invalid_argument(std::string("--q: forward kinematics from start.pose failed (") +
                                toString(fk.status) + ", leg-length residual " +
                                formatNumber(fk.residual) + " m)");
  }
  report.scalar("fk_iterations", fk.iterations);
  return fk.pose;
}

InspectionReport goughStewartKinematics(const ProblemSpec& spec, const KinematicsQuery& query) {
  const GoughStewartModel model(goughStewartSpec(spec).params);
  GoughStewartData data(model);
  InspectionReport report;
  const std::optional<Eigen::VectorXd> lengths =
      query.q && !query.pose ? query.q : std::optional<Eigen::VectorXd>{};
  const Pose6 pose = queryPose(spec, model, query.pose, lengths, report);
  const Eigen::Matrix3d rotation = rotationFromZYX(pose.tail<3>());
  evaluateKinematics(model, data, pose.head<3>(), rotation);
  report.vector("leg_lengths", legRow(data, 2), "m");
  report.vector("alpha", legRow(data, 0), "rad");
  report.vector("beta", legRow(data, 1), "rad");
  report.matrix("inverse_jacobian", data.inverse_jacobian);
  report.scalar("condition_number", conditionNumber(data));
  const Eigen::MatrixXd jacobian = data.inverse_jacobian.inverse();
  addPoseAndJacobian(report, pose, rotation, jacobian);
  Matrix6d mass;
  massMatrix(model, data, pose.head<3>(), rotation, mass);
  report.matrix("mass_matrix", mass);
  return report;
}

Vector6d twistOf(const std::optional<Pose6>& v) { return v ? Vector6d(*v) : Vector6d::Zero(); }

InspectionReport goughStewartDynamics(const ProblemSpec& spec, const DynamicsQuery& query) {
  const GoughStewartModel model(goughStewartSpec(spec).params);
  GoughStewartData data(model);
  InspectionReport report;
  const Pose6 pose = queryPose(spec, model, query.pose, query.q, report);
  const Eigen::Matrix3d rotation = rotationFromZYX(pose.tail<3>());
  const Vector6d twist = twistOf(query.velocity), rate = twistOf(query.acceleration);
  const GoughStewartForceSplit split =
      inverseDynamicsSplit(model, data, pose.head<3>(), rotation, twist, rate);
  report.vector("forces", split.total, "N");
  report.vector("inertial", split.inertial, "N");
  report.vector("gravity", split.gravity, "N");
  report.vector("friction", split.friction, "N");
  report.vector("leg_rates", data.inverse_jacobian * twist, "m/s");
  if (query.regressor) {
    GoughStewartRegressor regressor;
    baseRegressor(model, data, regressor);
    report.matrix("regressor", regressor.actuator_rigid);
    report.vector("base_parameters", baseParameters(model));
    report.matrix("friction_regressor", regressor.actuator_friction);
    report.vector("friction_parameters", frictionParameters(model));
    const std::string assumptions = baseParameterAssumptions(model);
    report.scalar("base_parameters_exact", assumptions.empty() ? 1.0 : 0.0);
  }
  return report;
}

/// Refuses a pose whose inverse kinematics (closed form, always defined) needs a leg outside its
/// stroke limits.q: no motion from or to it is feasible, so `check` says so before a solve.
void requireWithinStrokes(const ProblemSpec& spec, const GoughStewartModel& model,
                          const Pose6& pose, const std::string& key) {
  GoughStewartData data(model);
  evaluateKinematics(model, data, pose.head<3>(), rotationFromZYX(pose.tail<3>()));
  for (std::size_t j = 0; j < spec.limits.q.size() && j < data.legs.size(); ++j) {
    const double length = data.legs[j].q(2);
    const auto [lo, hi] = spec.limits.q[j];
    if (length < lo || length > hi) {
      throw std::invalid_argument(key + ": out of reach: leg " + std::to_string(j + 1) +
                                  " would be " + formatNumber(length) +
                                  " m long, outside its stroke [" + formatNumber(lo) + ", " +
                                  formatNumber(hi) + "] m (limits.q[" + std::to_string(j) + "])");
    }
  }
}

void validateGoughStewartProblem(const ProblemSpec& spec) {
  const GoughStewartRobotSpec& robot = goughStewartSpec(spec);
  const GoughStewartModel model(robot.params);
  requireWithinStrokes(spec, model, spec.start_pose, "start.pose");
  if (spec.goal.kind == GoalSpec::Kind::Pose)
    requireWithinStrokes(spec, model, spec.goal.pose, "goal.pose");
  if (spec.trajectory.form == "path" && !robot.has_path) {
    throw std::invalid_argument("robot.path: trajectory.form path needs the circle (robot.path)");
  }
  if (spec.trajectory.form == "path") {
    const GoughStewartCirclePath& c = robot.path;
    Pose6 first;
    first << c.center + c.radius * Eigen::Vector3d::UnitX(), c.orientation;
    if ((first - spec.start_pose).cwiseAbs().maxCoeff() > 1e-9) {
      throw std::invalid_argument(
          "start.pose: expected the circle's start point (center + radius e_x, "
          "robot.path.orientation) for trajectory.form path");
    }
    if (spec.goal.kind != GoalSpec::Kind::None) {
      throw std::invalid_argument("goal: trajectory.form path returns to its start; no goal");
    }
  } else if (spec.goal.kind != GoalSpec::Kind::Pose) {
    throw std::invalid_argument("goal.pose: a point-to-point hexapod problem needs a goal pose");
  }
  if (spec.simulation.constraint_dt < 0.5 * spec.simulation.output_dt) {
    throw std::invalid_argument("simulation.constraint_dt: expected >= simulation.output_dt");
  }
}


/// The shared sections' keys this kind takes.
const schema::SectionTables& goughStewartSectionTables() {
  static const schema::MapSchema environment = schema::only(schema::environmentTable(), {"obstacles", "clearance", "robot_radius"});
  static const schema::MapSchema limits = schema::only(schema::limitsTable(), {"q", "qd", "tau"});
  static const schema::SectionTables tables = [] {
    schema::SectionTables t;
    t.trajectory = &schema::piecewiseTrajectoryTable();
    t.goal = &schema::exactGoalTable();
    t.environment = &environment;
    t.limits = &limits;
    return t;
  }();
  return tables;
}

}  // namespace

const GoughStewartRobotSpec& goughStewartSpec(const ProblemSpec& spec) {
  return robotSpecAs<GoughStewartRobotSpec>(spec, "gough_stewart");
}

std::vector<std::string> goughStewartRecordColumns() {
  std::vector<std::string> columns{"t",  "x",  "y",  "z",  "alpha", "beta", "gamma",
                                   "vx", "vy", "vz", "wx", "wy",    "wz"};
  for (const char* prefix :
       {"q", "qd", "alpha", "beta", "tau", "Q_inertial", "Q_gravity", "Q_friction"}) {
    for (int j = 0; j < 6; ++j) columns.push_back(prefix + std::to_string(j + 1));
  }
  columns.push_back("speed");
  columns.push_back("condition");
  return columns;
}

RobotKind goughStewartKind() {
  RobotKind kind;
  kind.name = "gough_stewart";
  kind.summary =
      "6-UPS Gough-Stewart hexapod: 19 bodies, friction in all strut joints, planned in task space";
  kind.schema = &kGoughStewart;
  kind.parse = &parseGoughStewart;
  kind.rules.goals = {"pose"};
  kind.rules.trajectory_forms = {"task_space", "path"};
  kind.rules.start_q_required = false;
  kind.rules.start_pose = true;
  kind.rules.objectives = {"peak_torque", "duration", "energy"};
  kind.rules.gradients = {"finite_difference"};
  kind.sections = goughStewartSectionTables();
  kind.validate = &validateGoughStewartProblem;
  kind.makeProblem = [](const ProblemSpec& spec,
                        const Formulation& formulation) -> std::unique_ptr<PlanningProblem> {
    return std::make_unique<GoughStewartProblem>(spec, formulation);
  };
  kind.recordColumns = [](const ProblemSpec&) { return goughStewartRecordColumns(); };
  kind.provide(KinematicsCapability{&goughStewartKinematics});
  kind.provide(DynamicsCapability{&goughStewartDynamics, /*regressor=*/true});
  addGoughStewartControl(
      kind, [](const ProblemSpec& s) { return goughStewartSpec(s).params; },
      &goughStewartCfcOptions);
  return kind;
}

}  // namespace flexplan
