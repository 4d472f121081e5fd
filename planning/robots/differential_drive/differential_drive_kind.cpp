#include "planning/kinds/inspection.hpp"
#include "planning/robots/differential_drive/differential_drive_kind.hpp"

#include <algorithm>
#include <stdexcept>

#include "planning/spec/schema.hpp"
#include "planning/kinds/environment.hpp"
#include "planning/robots/differential_drive/differential_drive_problem.hpp"
#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

using namespace schema;

const MapSchema kDifferentialDrive{{{"type", true},
                            {"body_mass", true},
                            {"body_radius", true},
                            {"wheel_mass", true},
                            {"wheel_radius", true},
                            {"wheel_separation", true},
                            {"viscous_friction"},
                            {"rolling_resistance"},
                            {"rolling_smoothing"},
                            {"decoupled"}}};

std::shared_ptr<const RobotSpec> parseDifferentialDrive(const MapReader& r) {
  auto robot = std::make_shared<DifferentialDriveRobotSpec>();
  DifferentialDriveParams& p = robot->params;
  p.body_mass = number(r.required("body_mass"), Bound::Positive);
  p.body_radius = number(r.required("body_radius"), Bound::NonNegative);
  p.wheel_mass = number(r.required("wheel_mass"), Bound::NonNegative);
  p.wheel_radius = number(r.required("wheel_radius"), Bound::Positive);
  p.wheel_separation = number(r.required("wheel_separation"), Bound::Positive);
  if (auto v = r.optional("viscous_friction")) p.viscous_friction = number(*v, Bound::NonNegative);
  if (auto v = r.optional("rolling_resistance")) p.rolling_resistance = number(*v, Bound::NonNegative);
  if (auto v = r.optional("rolling_smoothing")) p.rolling_smoothing = number(*v, Bound::NonNegative);
  if (auto v = r.optional("decoupled")) p.decoupled = boolean(*v);
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    std::string detail = e.what();
    const std::string prefix = "diff drive: ";
    if (detail.rfind(prefix, 0) == 0) detail.erase(0, prefix.size());
    r.at().fail(detail);
  }
  return robot;
}

bool isPlanar(const Pose6& pose) { return pose[2] == 0.0 && pose[4] == 0.0 && pose[5] == 0.0; }

void validateDifferentialDriveProblem(const ProblemSpec& spec) {
  if (spec.objective.form == "epigraph") {
    throw std::invalid_argument("objective.form: epigraph is only available for peak objectives (expected auto or direct)");
  }
  if (!isPlanar(spec.start_pose)) throw std::invalid_argument("start.pose: expected a planar pose [x, y, heading]");
  if (spec.goal.kind == GoalSpec::Kind::Pose && !isPlanar(spec.goal.pose)) {
    throw std::invalid_argument("goal.pose: expected a planar pose [x, y, heading]");
  }
  for (std::size_t i = 0; i < spec.environment.obstacles.size(); ++i) {
    if (spec.environment.obstacles[i].shape != ObstacleSpec::Shape::Cylinder) {
      throw std::invalid_argument("environment.obstacles: obstacle " + std::to_string(i + 1) +
                                  " is a " + toString(spec.environment.obstacles[i].shape) +
                                  "; a mobile robot in the plane avoids circles (cylinders) only");
    }
  }
  const DifferentialDriveParams& p = robotSpecAs<DifferentialDriveRobotSpec>(spec, "differential_drive").params;
  const double radius = spec.environment.robot_radius.value_or(std::max(p.body_radius, p.wheel_separation / 2));
  const auto centre = [](const Pose6& pose) { return Eigen::Vector3d(pose[0], pose[1], 0.0); };
  requireClearOfObstacles(spec.environment, centre(spec.start_pose), radius, "start.pose");
  if (spec.goal.kind == GoalSpec::Kind::Pose) requireClearOfObstacles(spec.environment, centre(spec.goal.pose), radius, "goal.pose");
}

const DifferentialDriveParams& params(const ProblemSpec& spec) {
  return robotSpecAs<DifferentialDriveRobotSpec>(spec, "differential_drive").params;
}

std::vector<std::string> driveColumns(const ProblemSpec&) {
  return {"t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau1", "tau2", "x", "y", "heading"};
}

/// The wheels do not determine the pose (the base is non-holonomic): the report gives the start
/// pose and the pose-rate Jacobian ∂ṗ/∂q̇ there.
InspectionReport driveKinematics(const ProblemSpec& spec, const KinematicsQuery& query) {
  if (query.pose) throw std::invalid_argument("--pose: a differential drive has no inverse kinematics (non-holonomic)");
  const DifferentialDriveModel model(params(spec));
  const Eigen::Vector3d planar = planarPose(spec.start_pose);
  InspectionReport report;
  report.vector("q", *query.q, "rad");
  const auto rates = model.poseRateJacobianWheelRates(planar);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, 2);
  J.topRows<2>() = rates.topRows<2>();
  J.row(5) = rates.row(2);
  addPoseAndJacobian(report, spec.start_pose, rotationFromZYX(spec.start_pose.tail<3>()), J);
  report.scalar("jacobian_condition", conditionNumber(model.bodyVelocityJacobian()));
  report.matrix("mass_matrix", model.inertia());
  return report;
}

InspectionReport driveDynamics(const ProblemSpec& spec, const DynamicsQuery& query) {
  if (!query.qd || !query.qdd) throw std::invalid_argument("dynamics: differential_drive needs the wheel rates qd and accelerations qdd (--qd, --qdd)");
  const DifferentialDriveModel model(params(spec));
  const DifferentialDriveModel::Vector2 qd = *query.qd, qdd = *query.qdd;
  InspectionReport report;
  report.vector("tau", model.inverseDynamics(qd, qdd), "N m");
  report.vector("inertial", model.inertia() * qdd, "N m");
  report.vector("gravity", Eigen::Vector2d::Zero(), "N m");
  report.vector("friction", model.loadTorque(qd), "N m");
  return report;
}

/// The shared sections' keys this kind takes.
const schema::SectionTables& differentialDriveSectionTables() {
  static const schema::SectionTables tables = [] {
    schema::SectionTables t;
    t.trajectory = &schema::piecewiseTrajectoryTable();
    return t;
  }();
  return tables;
}

}  // namespace

RobotKind differentialDriveKind() {
  RobotKind kind;
  kind.name = "differential_drive";
  kind.summary = "two-wheeled differential-drive mobile robot, Lagrangian dynamics in the wheel frame";
  kind.schema = &kDifferentialDrive;
  kind.parse = &parseDifferentialDrive;
  kind.rules.goals = {"pose"};
  kind.rules.start_q_required = false;
  kind.rules.start_pose = true;
  kind.rules.environment = true;
  kind.rules.objectives = {"energy", "duration", "path_length", "peak_torque"};
  kind.rules.gradients = {"finite_difference"};
  kind.rules.planar = true;
  kind.sections = differentialDriveSectionTables();
  kind.validate = &validateDifferentialDriveProblem;
  kind.makeProblem = [](const ProblemSpec& spec, const Formulation& formulation) -> std::unique_ptr<PlanningProblem> {
    return std::make_unique<DifferentialDriveProblem>(spec, formulation);
  };
  kind.recordColumns = &driveColumns;
  kind.provide(KinematicsCapability{&driveKinematics});
  kind.provide(DynamicsCapability{&driveDynamics});
  return kind;
}

}  // namespace flexplan
