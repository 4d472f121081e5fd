#include "planning/robots/dh_chain/dh_chain.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "planning/spec/schema.hpp"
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
const MapSchema kDhChain{{{"type", true},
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

}  // namespace

std::shared_ptr<const SerialChainRobotSpec> parseDhChain(const schema::MapReader& r) {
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

const schema::MapSchema& dhChainSchema() { return kDhChain; }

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

}  // namespace flexplan
