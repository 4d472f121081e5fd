#include "planning/kinds/inspection.hpp"
#include "planning/robots/serial_chain/serial_chain_kind.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "planning/spec/schema.hpp"
#include "planning/kinds/environment.hpp"
#include "planning/robots/dh_chain/dh_chain.hpp"
#include "planning/robots/serial_chain/serial_chain_problem.hpp"
#include "planning/terms/goal_pose.hpp"
#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

using namespace schema;

Pose6 toolPose(const SerialChainData& data) {
  Pose6 pose;
  pose << data.tool_position, zyxFromRotation(data.tool_rotation);
  return pose;
}

InspectionReport chainKinematics(const ProblemSpec& spec, const KinematicsQuery& query) {
  const SerialChainModel model(serialChainParams(spec));
  InspectionReport report;
  Eigen::VectorXd q;
  if (query.pose) {
    const SerialChainIkResult ik = serialChainInverseKinematics(model, *query.pose, spec.start_q);
    if (!ik.converged) {
      throw std::invalid_argument(
          "--pose: inverse kinematics did not converge from start.q (position error " +
          formatNumber(ik.position_error) + " m, orientation error " +
          formatNumber(ik.orientation_error) + " rad)");
    }
    q = ik.q;
    report.scalar("ik_iterations", ik.iterations);
  } else {
    q = *query.q;
  }
  SerialChainData data(model);
  Eigen::MatrixXd J(6, model.joints());
  toolJacobian(model, data, q, J);
  report.vector("q", q);
  addPoseAndJacobian(report, toolPose(data), data.tool_rotation, J);
  report.scalar("jacobian_condition", conditionNumber(J));
  Eigen::Matrix3Xd origins(3, model.joints());
  for (int i = 0; i < model.joints(); ++i)
    origins.col(i) = data.links[static_cast<std::size_t>(i)].origin;
  report.matrix("link_origins", origins, "m");
  Eigen::MatrixXd M(model.joints(), model.joints());
  massMatrix(model, data, q, M);
  report.matrix("mass_matrix", M);
  return report;
}

InspectionReport chainDynamics(const ProblemSpec& spec, const DynamicsQuery& query) {
  if (!query.q || !query.qd || !query.qdd)
    throw std::invalid_argument(
        "dynamics: serial_chain needs the joint motion q, qd and qdd (--q, --qd, --qdd)");
  const SerialChainModel model(serialChainParams(spec));
  SerialChainData data(model);
  const int n = model.joints();
  Eigen::VectorXd tau(n), inertial(n), gravity(n), friction(n);
  inverseDynamics(model, data, *query.q, *query.qd, *query.qdd, tau);
  inertialTorque(model, data, *query.q, *query.qd, *query.qdd, inertial);
  gravityTorque(model, data, *query.q, gravity);
  frictionTorque(model, *query.qd, friction);
  InspectionReport report;
  report.vector("tau", tau);
  report.vector("inertial", inertial);
  report.vector("gravity", gravity);
  report.vector("friction", friction);
  return report;
}

/// Refuses a goal pose beyond the reach bound and a start or goal tool point inside an obstacle
/// (the clearance constraints keep the tool point's ball of environment.robot_radius clear).
void validateChainTask(const ProblemSpec& spec) {
  const SerialChainParams& params = serialChainParams(spec);
  if (spec.goal.kind == GoalSpec::Kind::Pose) {
    const double distance = spec.goal.pose.head<3>().norm();
    const double reach = serialChainReachBound(params, spec.limits.q);
    if (distance > reach) {
      throw std::invalid_argument(
          "goal.pose: out of reach: the tool point is " + formatNumber(distance) +
          " m from the base, the chain reaches at most " + formatNumber(reach) +
          " m (the sum of its links' DH offsets and the tool offset)");
    }
  }
  if (spec.environment.obstacles.empty()) return;
  const SerialChainModel model(params);
  SerialChainData data(model);
  const double radius = spec.environment.robot_radius.value_or(0.0);
  if (spec.start_q.size() == model.joints()) {
    forwardKinematics(model, data, spec.start_q);
    requireClearOfObstacles(spec.environment, data.tool_position, radius, "start.q");
  }
  if (spec.goal.kind == GoalSpec::Kind::Pose) {
    requireClearOfObstacles(spec.environment, spec.goal.pose.head<3>(), radius, "goal.pose");
  } else if (spec.goal.kind == GoalSpec::Kind::Joint && spec.goal.q.size() == model.joints()) {
    forwardKinematics(model, data, spec.goal.q);
    requireClearOfObstacles(spec.environment, data.tool_position, radius, "goal.q");
  }
}

void validateChainProblem(const ProblemSpec& spec) {
  const double rounded = spec.simulation.constraint_dt / spec.simulation.output_dt;
  if (rounded < 0.5) {
    throw std::invalid_argument(
        "simulation.constraint_dt: expected >= simulation.output_dt (the grid is a subset of the "
        "output samples)");
  }
  validateChainTask(spec);
  if (spec.simulation.gradient == "sensitivity" && spec.trajectory.form == "task_space") {
    throw std::invalid_argument(
        "trajectory.form: task_space has no exact gradients (its joints come from the inverse "
        "kinematics at every sample, whose derivatives are not implemented): expected "
        "quartic_quintic with simulation.gradient: sensitivity, or simulation.gradient: "
        "finite_difference with task_space");
  }
}


/// The shared sections' keys this kind takes.
const schema::SectionTables& serialChainSectionTables() {
  static const schema::MapSchema environment = schema::only(schema::environmentTable(), {"obstacles", "clearance", "robot_radius"});
  static const schema::SectionTables tables = [] {
    schema::SectionTables t;
    t.trajectory = &schema::piecewiseTrajectoryTable();
    t.goal = &schema::exactGoalTable();
    t.environment = &environment;
    return t;
  }();
  return tables;
}

}  // namespace


const SerialChainParams& serialChainParams(const ProblemSpec& spec) {
  return robotSpecAs<SerialChainRobotSpec>(spec, "serial_chain").params;
}

std::vector<std::string> serialChainRecordColumns(int joints) {
  std::vector<std::string> columns{"t"};
  for (const char* prefix : {"q", "qd", "qdd", "tau"}) {
    for (int j = 0; j < joints; ++j) columns.push_back(prefix + std::to_string(j + 1));
  }
  for (const char* c : {"tool_x", "tool_y", "tool_z"}) columns.push_back(c);
  return columns;
}


RobotKind serialChainKind() {
  RobotKind kind;
  kind.name = "serial_chain";
  kind.summary =
      "rigid spatial serial robot from a DH table (standard or modified; revolute and prismatic "
      "joints)";
  kind.schema = &dhChainSchema();
  kind.parse = [](const schema::MapReader& r) -> std::shared_ptr<const RobotSpec> { return parseDhChain(r); };
  kind.rules.goals = {"q", "pose"};
  kind.rules.trajectory_forms = {"quartic_quintic", "task_space"};
  kind.rules.environment = true;
  kind.rules.objectives = {"energy", "duration", "peak_torque"};
  // finite_difference stays the default: the task-space form has no exact gradients.
  kind.rules.gradients = {"finite_difference", "sensitivity"};
  kind.sections = serialChainSectionTables();
  kind.validate = &validateChainProblem;
  kind.makeProblem = [](const ProblemSpec& spec,
                        const Formulation& formulation) -> std::unique_ptr<PlanningProblem> {
    return std::make_unique<SerialChainProblem>(spec, formulation);
  };
  // The planning model is algebraic (no integration behind a value): checked as it stands.
  kind.gradientCheckOverrides = [](const ProblemSpec&) { return std::vector<std::string>{}; };
  kind.recordColumns = [](const ProblemSpec& spec) {
    return serialChainRecordColumns(spec.robot->joints());
  };
  kind.provide(KinematicsCapability{&chainKinematics});
  kind.provide(DynamicsCapability{&chainDynamics});
  return kind;
}

}  // namespace flexplan
