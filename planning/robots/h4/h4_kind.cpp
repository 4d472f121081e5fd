#include "planning/kinds/inspection.hpp"
#include "planning/kinds/accuracy.hpp"
#include "planning/robots/h4/h4_kind.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "planning/spec/schema.hpp"
#include "planning/robots/h4/h4_accuracy_study.hpp"
#include "planning/robots/h4/h4_problem.hpp"

namespace flexplan {
namespace {

using namespace schema;

const MapSchema kArm{
    {{"motor_position", true}, {"angle", true}, {"arm", true}, {"forearm", true}, {"branch"}}};
const MapSchema kNacelle{{{"half_spacing"}, {"bar_offset"}, {"mass"}, {"inertia"}}};
const MapSchema kSensor{{{"gear"}, {"counts_per_rev"}}};
const MapSchema kBounds{{{"det_jx"}, {"det_jq"}, {"gripper"}}};
const MapSchema kControl{{{"kp"}, {"kd"}, {"settle"}}};
const MapSchema kGrid{{{"x"}, {"y"}, {"z"}, {"theta"}, {"steps"}}};
const MapSchema kErrors{{{"arm"}, {"forearm"}, {"radius"}, {"spacing"}}};
const MapSchema kAccuracy{{{"robots"},
                           {"seed"},
                           {"theta_lever"},
                           {"grid", false, Shape::Map, &kGrid},
                           {"errors", false, Shape::Map, &kErrors}}};
const MapSchema kH4{{{"type", true},
                     {"gravity"},
                     {"arms", true, Shape::MapList, &kArm},
                     {"nacelle", false, Shape::Map, &kNacelle},
                     {"arm_inertia"},
                     {"arm_mass"},
                     {"arm_com"},
                     {"forearm_mass"},
                     {"sensor", false, Shape::Map, &kSensor},
                     {"bounds", false, Shape::Map, &kBounds},
                     {"control", false, Shape::Map, &kControl},
                     {"accuracy", false, Shape::Map, &kAccuracy}}};

void parseArms(const MapReader& r, H4Params& p) {
  const std::vector<MapReader> arms = r.list("arms");
  if (arms.size() != 4)
    r.required("arms").fail("expected 4 arms, got " + std::to_string(arms.size()));
  for (std::size_t i = 0; i < 4; ++i) {
    const MapReader& a = arms[i];
    p.motor_position[i] = vector3(a.required("motor_position"));
    p.motor_angle[i] = number(a.required("angle"));
    p.arm_length[i] = number(a.required("arm"), Bound::Positive);
    p.forearm_length[i] = number(a.required("forearm"), Bound::Positive);
    if (auto v = a.optional("branch")) {
      p.branch[i] = static_cast<int>(integer(*v, -1, 1));
      if (p.branch[i] == 0) v->fail("expected 1 or -1, got 0");
    }
  }
}

void parseNacelle(const MapReader& r, H4Params& p) {
  if (auto n = r.map("nacelle")) {
    if (auto v = n->optional("half_spacing")) p.half_spacing = number(*v, Bound::Positive);
    if (auto v = n->optional("bar_offset")) p.bar_offset = number(*v, Bound::Positive);
    if (auto v = n->optional("mass")) p.nacelle_mass = number(*v, Bound::NonNegative);
    if (auto v = n->optional("inertia")) p.nacelle_inertia = number(*v, Bound::Positive);
  }
  if (auto v = r.optional("arm_inertia")) p.arm_inertia = number(*v, Bound::NonNegative);
  if (auto v = r.optional("arm_mass")) p.arm_mass = number(*v, Bound::NonNegative);
  if (auto v = r.optional("arm_com")) {
    p.arm_com = number(*v, Bound::NonNegative);
    if (p.arm_com > 1.0)
      v->fail("expected a fraction of the arm length in [0, 1], got " + formatNumber(p.arm_com));
  }
  if (auto v = r.optional("forearm_mass")) p.forearm_mass = number(*v, Bound::NonNegative);
  if (auto v = r.optional("gravity")) p.gravity = vector3(*v, "gx, gy, gz");
}

void parseSensorAndBounds(const MapReader& r, H4RobotSpec& robot) {
  if (auto s = r.map("sensor")) {
    if (auto v = s->optional("gear")) robot.sensor.gear = number(*v, Bound::Positive);
    if (auto v = s->optional("counts_per_rev"))
      robot.sensor.counts_per_rev = number(*v, Bound::NonNegative);
  }
  if (auto b = r.map("bounds")) {
    if (auto v = b->optional("det_jx")) robot.bounds.det_jx = number(*v, Bound::NonNegative);
    if (auto v = b->optional("det_jq")) robot.bounds.det_jq = number(*v, Bound::NonNegative);
    if (auto v = b->optional("gripper")) robot.bounds.gripper = number(*v, Bound::Positive);
  }
  if (auto c = r.map("control")) {
    if (auto v = c->optional("kp")) robot.control.kp = number(*v, Bound::Positive);
    if (auto v = c->optional("kd")) robot.control.kd = number(*v, Bound::NonNegative);
    if (auto v = c->optional("settle")) robot.settle = number(*v, Bound::NonNegative);
  }
}

std::pair<double, double> orderedInterval(const At& at) {
  const auto range = interval(at);
  if (range.first > range.second) at.fail("expected [lo, hi] with lo <= hi");
  return range;
}

void parseAccuracy(const MapReader& r, H4AccuracySettings& a) {
  const auto acc = r.map("accuracy");
  if (!acc) return;
  if (auto v = acc->optional("robots")) a.robots = static_cast<int>(integer(*v, 1, 100000));
  if (auto v = acc->optional("seed")) a.seed = static_cast<unsigned long>(integer(*v, 0));
  if (auto v = acc->optional("theta_lever")) a.theta_lever = number(*v, Bound::Positive);
  if (auto g = acc->map("grid")) {
    const char* names[4] = {"x", "y", "z", "theta"};
    for (std::size_t i = 0; i < 4; ++i) {
      if (auto v = g->optional(names[i])) a.grid[i] = orderedInterval(*v);
    }
    if (auto v = g->optional("steps")) a.steps = static_cast<int>(integer(*v, 2, 50));
  }
  if (auto e = acc->map("errors")) {
    if (auto v = e->optional("arm")) a.errors.arm = orderedInterval(*v);
    if (auto v = e->optional("forearm")) a.errors.forearm = orderedInterval(*v);
    if (auto v = e->optional("radius")) a.errors.radius = orderedInterval(*v);
    if (auto v = e->optional("spacing")) a.errors.spacing = orderedInterval(*v);
  }
}

std::shared_ptr<const RobotSpec> parseH4(const MapReader& r) {
  auto robot = std::make_shared<H4RobotSpec>();
  H4Params& p = robot->params;
  parseArms(r, p);
  parseNacelle(r, p);
  parseSensorAndBounds(r, *robot);
  parseAccuracy(r, robot->accuracy);
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    failValidation(r.at(), e.what(), "h4: ");
  }
  return robot;
}

Pose6 pose6Of(const H4Vector& X) {
  Pose6 pose;
  pose << X, 0.0, 0.0;
  return pose;
}

// The items both directions print: q, branch, J, J_x, J_q, the singularity measures.
void addJacobianItems(InspectionReport& report, const H4Model& model, const H4Data& data) {
  const H4Params& p = model.params();
  report.vector("q", data.q, "rad");
  report.vector("branch", Eigen::Vector4d(p.branch[0], p.branch[1], p.branch[2], p.branch[3]));
  report.scalar("r", gripperAngle(data.X[3]), "rad");
  report.matrix("jacobian", data.J);
  report.matrix("jx", data.Jx);
  report.matrix("jq", data.Jq);
  const H4Singularity s = singularityMeasures(data);
  report.scalar("condition_number", s.condition);
  report.scalar("det_jx", s.det_jx);
  report.scalar("det_jq", s.det_jq);
  report.scalar("theta_bias_factor", 1.0 / (1.0 + data.J.row(3).squaredNorm()));
}

InspectionReport h4Kinematics(const ProblemSpec& spec, const KinematicsQuery& query) {
  const H4RobotSpec& robot = h4Spec(spec);
  const H4Model model(robot.params);
  H4Data data;
  InspectionReport report;
  H4Vector q, X;
  if (query.pose) {
    X = h4Pose(*query.pose, "--pose");
    const H4Status status = model.inverseKinematics(X, q);
    if (status != H4Status::Ok)
      throw std::invalid_argument(std::string("--pose: inverse kinematics: ") + toString(status));
    model.jacobians(q, X, data);
  } else {
    q = *query.q;
    X = h4Pose(spec.start_pose, "start.pose");
    const H4Status status = model.forwardKinematics(q, X, data);
    if (status != H4Status::Ok) {
      throw std::invalid_argument(std::string("--q: forward kinematics from start.pose: ") +
                                  toString(status));
    }
    report.scalar("fk_iterations", data.fk_iterations);
  }
  report.pose("pose", pose6Of(X));
  addJacobianItems(report, model, data);
  return report;
}

// q, q̇, q̈ of a pose motion (X, Ẋ, Ẍ): q̇ = J_q⁻¹ J_x Ẋ, q̈ = J_q⁻¹ (J_x Ẍ + c).
void jointMotionOfPose(const H4Model& model, const DynamicsQuery& query, H4Vector& q, H4Vector& X,
                       H4Vector& qd, H4Vector& qdd, H4Data& data) {
  X = h4Pose(*query.pose, "--pose");
  const H4Status status = model.inverseKinematics(X, q);
  if (status != H4Status::Ok)
    throw std::invalid_argument(std::string("--pose: inverse kinematics: ") + toString(status));
  const H4Vector Xd = query.velocity ? h4Pose(*query.velocity, "--velocity") : H4Vector::Zero();
  const H4Vector Xdd =
      query.acceleration ? h4Pose(*query.acceleration, "--acceleration") : H4Vector::Zero();
  model.jacobians(q, X, data);
  const Eigen::Vector4d jq = data.Jq.diagonal();
  qd = (data.Jx * Xd).cwiseQuotient(jq);
  qdd = (data.Jx * Xdd + model.convective(data, qd, Xd)).cwiseQuotient(jq);
}

InspectionReport h4Dynamics(const ProblemSpec& spec, const DynamicsQuery& query) {
  const H4Model model(h4Spec(spec).params);
  H4Data data;
  H4Vector q, X, qd, qdd;
  if (query.pose) {
    jointMotionOfPose(model, query, q, X, qd, qdd, data);
  } else {
    if (!query.q || !query.qd || !query.qdd) {
      throw std::invalid_argument(
          "dynamics: h4 needs the joint motion --q, --qd, --qdd or the pose motion --pose "
          "(--velocity, --acceleration)");
    }
    q = *query.q;
    qd = *query.qd;
    qdd = *query.qdd;
    X = h4Pose(spec.start_pose, "start.pose");
    const H4Status status = model.forwardKinematics(q, X, data);
    if (status != H4Status::Ok)
      throw std::invalid_argument(std::string("--q: forward kinematics: ") + toString(status));
  }
  H4Vector tau, gravity;
  model.inverseDynamics(q, X, qd, qdd, data, tau);
  model.inverseDynamics(q, X, H4Vector::Zero(), H4Vector::Zero(), data, gravity);
  InspectionReport report;
  report.pose("pose", pose6Of(X));
  report.vector("q", q, "rad");
  report.vector("qd", qd, "rad/s");
  report.vector("qdd", qdd, "rad/s^2");
  report.vector("tau", tau, "N m");
  report.vector("inertial", tau - gravity, "N m");
  report.vector("gravity", gravity, "N m");
  return report;
}

void validateH4Problem(const ProblemSpec& spec) {
  const H4RobotSpec& robot = h4Spec(spec);
  const H4Model model(robot.params);
  H4Vector q;
  const H4Vector start = h4Pose(spec.start_pose, "start.pose");
  if (model.inverseKinematics(start, q) != H4Status::Ok)
    throw std::invalid_argument("start.pose: outside the workspace");
  if (spec.goal.kind == GoalSpec::Kind::Pose) {
    if (model.inverseKinematics(h4Pose(spec.goal.pose, "goal.pose"), q) != H4Status::Ok) {
      throw std::invalid_argument("goal.pose: outside the workspace");
    }
  }
  if (!spec.limits.tau.empty() && spec.limits.tau.size() != 4) {
    throw std::invalid_argument("limits.tau: expected 4 entries, got " +
                                std::to_string(spec.limits.tau.size()));
  }
  robot.accuracy.errors.validate();
}


/// The shared sections' keys this kind takes.
const schema::SectionTables& h4SectionTables() {
  static const schema::MapSchema limits = schema::only(schema::limitsTable(), {"tau"});
  static const schema::SectionTables tables = [] {
    schema::SectionTables t;
    t.trajectory = &schema::piecewiseTrajectoryTable();
    t.goal = &schema::exactGoalTable();
    t.limits = &limits;
    return t;
  }();
  return tables;
}

}  // namespace

const H4RobotSpec& h4Spec(const ProblemSpec& spec) { return robotSpecAs<H4RobotSpec>(spec, "h4"); }

H4Vector h4Pose(const Pose6& pose, const std::string& key) {
  if (pose[4] != 0.0 || pose[5] != 0.0) {
    throw std::invalid_argument(
        key + ": expected [x, y, z, theta, 0, 0] (the H4 only turns about z), got beta = " +
        formatNumber(pose[4]) + ", gamma = " + formatNumber(pose[5]));
  }
  return pose.head<4>();
}

std::vector<std::string> h4RecordColumns() {
  std::vector<std::string> columns{"t", "x", "y", "z", "theta"};
  for (const char* prefix : {"q", "qd", "qdd", "tau"}) {
    for (int j = 0; j < 4; ++j) columns.push_back(prefix + std::to_string(j + 1));
  }
  for (const char* c : {"r", "det_jx", "det_jq", "condition"}) columns.push_back(c);
  for (const char* c : {"ideal", "errors", "redundant"}) {
    for (const char* e : {"_ex", "_ey", "_ez", "_etheta"}) columns.push_back(std::string(c) + e);
  }
  return columns;
}

RobotKind h4Kind() {
  RobotKind kind;
  kind.name = "h4";
  kind.summary =
      "H4 four-dof (x, y, z, theta) parallel robot with an articulated nacelle and a redundant "
      "theta encoder";
  kind.schema = &kH4;
  kind.parse = &parseH4;
  kind.rules.goals = {"pose"};
  kind.rules.trajectory_forms = {"task_space"};
  kind.rules.start_q_required = false;
  kind.rules.start_pose = true;
  kind.rules.short_pose = {0, 1, 2, 3};
  kind.rules.objectives = {"duration", "peak_torque"};
  kind.rules.gradients = {"finite_difference"};
  kind.sections = h4SectionTables();
  kind.validate = &validateH4Problem;
  kind.makeProblem = [](const ProblemSpec& spec,
                        const Formulation& formulation) -> std::unique_ptr<PlanningProblem> {
    return std::make_unique<H4Problem>(spec, formulation);
  };
  kind.recordColumns = [](const ProblemSpec&) { return h4RecordColumns(); };
  kind.provide(KinematicsCapability{&h4Kinematics});
  kind.provide(DynamicsCapability{&h4Dynamics});
  kind.provide(AccuracyCapability{&h4AccuracyStudy});
  return kind;
}

}  // namespace flexplan
