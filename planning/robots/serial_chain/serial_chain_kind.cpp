#include "planning/robots/serial_chain/serial_chain_kind.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "planning/io/schema.hpp"
#include "planning/robots/environment.hpp"
#include "planning/robots/serial_chain/serial_chain_problem.hpp"
#include "planning/terms/goal_pose.hpp"
#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

using namespace schema;

const MapSchema kFriction{{{"viscous"}, {"coulomb"}}};
const MapSchema kJoint{{{"type"},
                        {"a"},
                        {"alpha"},
                        {"d"},
                        {"theta"},
                        {"mass"},
                        {"com"},
                        {"inertia"},
                        {"friction", false, schema::Shape::Map, &kFriction}}};
const MapSchema kTool{{{"position"}}};
const MapSchema kSerialChain{{{"type", true},
                              {"convention"},
                              {"gravity"},
                              {"joints", true, schema::Shape::MapList, &kJoint},
                              {"tool", false, schema::Shape::Map, &kTool},
                              {"coulomb_smoothing"}}};

SerialJointParams parseJoint(const MapReader& r) {
  SerialJointParams j;
  if (auto v = r.optional("type")) {
    j.type = choice(*v, {"revolute", "prismatic"}) == "prismatic"
                 ? SerialJointParams::Type::Prismatic
                 : SerialJointParams::Type::Revolute;
  }
  if (auto v = r.optional("a")) j.a = number(*v);
  if (auto v = r.optional("alpha")) j.alpha = number(*v);
  if (auto v = r.optional("d")) j.d = number(*v);
  if (auto v = r.optional("theta")) j.theta = number(*v);
  if (auto v = r.optional("mass")) j.mass = number(*v, Bound::NonNegative);
  if (auto v = r.optional("com")) j.com = vector3(*v);
  if (auto v = r.optional("inertia")) {
    const std::vector<double> I = numbers(*v);
    requireSize(*v, 6, I.size(), "ixx, iyy, izz, ixy, ixz, iyz");
    for (std::size_t i = 0; i < 6; ++i) j.inertia[i] = I[i];
  }
  if (auto f = r.map("friction")) {
    if (auto v = f->optional("viscous")) j.viscous = number(*v, Bound::NonNegative);
    if (auto v = f->optional("coulomb")) j.coulomb = number(*v, Bound::NonNegative);
  }
  return j;
}

std::shared_ptr<const RobotSpec> parseSerialChain(const MapReader& r) {
  auto robot = std::make_shared<SerialChainRobotSpec>();
  SerialChainParams& p = robot->params;
  if (auto v = r.optional("convention")) {
    p.convention = choice(*v, {"standard", "modified"}) == "modified"
                       ? SerialChainParams::Convention::Modified
                       : SerialChainParams::Convention::Standard;
  }
  if (auto v = r.optional("gravity")) p.gravity = vector3(*v, "gx, gy, gz");
  for (const MapReader& joint : r.list("joints")) p.joints.push_back(parseJoint(joint));
  if (p.joints.empty()) r.required("joints").fail("expected at least 1 joint, got 0");
  if (auto t = r.map("tool")) {
    if (auto v = t->optional("position")) p.tool_position = vector3(*v);
  }
  if (auto v = r.optional("coulomb_smoothing"))
    p.coulomb_smoothing = number(*v, Bound::NonNegative);
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    failValidation(r.at(), e.what(), "serial chain: ");
  }
  return robot;
}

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
}

}  // namespace

double serialChainReachBound(const SerialChainParams& params,
                             const std::vector<std::pair<double, double>>& q_limits) {
  double reach = params.tool_position.norm();
  for (std::size_t j = 0; j < params.joints.size(); ++j) {
    const SerialJointParams& joint = params.joints[j];
    double d = std::abs(joint.d);
    if (joint.type == SerialJointParams::Type::Prismatic) {
      if (j >= q_limits.size()) return std::numeric_limits<double>::infinity();
      const auto [lo, hi] = q_limits[j];
      d = std::max(std::abs(joint.d + lo), std::abs(joint.d + hi));
    }
    reach += std::hypot(joint.a, d);
  }
  return reach;
}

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

SerialChainIkResult serialChainInverseKinematics(const SerialChainModel& model, const Pose6& pose,
                                                 const Eigen::VectorXd& q_guess,
                                                 int max_iterations) {
  const Eigen::Vector3d target_position = pose.head<3>();
  const Eigen::Matrix3d target_rotation = rotationFromZYX(pose.tail<3>());
  SerialChainData data(model);
  const int n = model.joints();
  Eigen::MatrixXd J(6, n);
  SerialChainIkResult result;
  result.q = q_guess;
  Eigen::Matrix<double, 6, 1> error;
  // Damping keeps the steps bounded near singular postures; it fades as the error shrinks.
  for (result.iterations = 0; result.iterations < max_iterations; ++result.iterations) {
    toolJacobian(model, data, result.q, J);
    error << target_position - data.tool_position,
        rotationLog(target_rotation * data.tool_rotation.transpose());
    result.position_error = error.head<3>().norm();
    result.orientation_error = error.tail<3>().norm();
    if (result.position_error < 1e-10 && result.orientation_error < 1e-10) {
      result.converged = true;
      return result;
    }
    const double lambda2 = std::min(1e-2, error.squaredNorm());
    const Eigen::MatrixXd A = J * J.transpose() + lambda2 * Eigen::MatrixXd::Identity(6, 6);
    result.q += J.transpose() * A.ldlt().solve(error);
  }
  return result;
}

RobotKind serialChainKind() {
  RobotKind kind;
  kind.name = "serial_chain";
  kind.summary =
      "rigid spatial serial robot from a DH table (standard or modified; revolute and prismatic "
      "joints)";
  kind.schema = &kSerialChain;
  kind.parse = &parseSerialChain;
  kind.rules.goals = {"q", "pose"};
  kind.rules.trajectory_forms = {"quartic_quintic", "task_space"};
  kind.rules.environment = true;
  kind.rules.objectives = {"energy", "duration", "peak_torque"};
  kind.rules.gradients = {"finite_difference"};
  kind.rules.unused_keys = {"objective.window",       "objective.settle_time",
                            "simulation.sensitivity", "simulation.max_order", "simulation.method",
                            "environment.workspace",  "goal.tolerance",
                            "objective.terms",        "simulation.residual_window"};
  kind.validate = &validateChainProblem;
  kind.makeProblem = [](const ProblemSpec& spec,
                        const Formulation& formulation) -> std::unique_ptr<PlanningProblem> {
    return std::make_unique<SerialChainProblem>(spec, formulation);
  };
  kind.recordColumns = [](const ProblemSpec& spec) {
    return serialChainRecordColumns(spec.robot->joints());
  };
  kind.kinematics = &chainKinematics;
  kind.dynamics = &chainDynamics;
  return kind;
}

}  // namespace flexplan
