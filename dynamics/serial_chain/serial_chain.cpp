#include "dynamics/serial_chain/serial_chain.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

[[noreturn]] void refuse(const std::string& field, const std::string& expectation,
                         const std::string& actual) {
  throw std::invalid_argument("serial chain: " + field + " must be " + expectation + ", got " +
                              actual);
}

std::string toText(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string toText(const Vector3d& value) {
  std::ostringstream out;
  out << "[" << value.x() << ", " << value.y() << ", " << value.z() << "]";
  return out.str();
}

void requireFinite(const std::string& field, double value) {
  if (!std::isfinite(value)) refuse(field, "a finite number", toText(value));
}

void requireFinite(const std::string& field, const Vector3d& value) {
  if (!value.allFinite()) refuse(field, "finite", toText(value));
}

void requireNonNegative(const std::string& field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    refuse(field, "a finite number >= 0", toText(value));
  }
}

Matrix3d inertiaTensor(const std::array<double, 6>& inertia) {
  const auto [ixx, iyy, izz, ixy, ixz, iyz] = inertia;
  Matrix3d tensor;
  tensor << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  return tensor;
}

void requireInertia(const std::string& field, const std::array<double, 6>& inertia) {
  for (std::size_t k = 0; k < inertia.size(); ++k) {
    requireFinite(field + "[" + std::to_string(k) + "]", inertia[k]);
  }
  const Matrix3d tensor = inertiaTensor(inertia);
  const double smallest = Eigen::SelfAdjointEigenSolver<Matrix3d>(tensor).eigenvalues().minCoeff();
  // Rounding in the eigensolver may push an exactly singular tensor (a point mass) slightly
  // below zero, hence a tolerance relative to the tensor's size.
  const double tolerance = 1e-12 * std::max(1.0, tensor.cwiseAbs().maxCoeff());
  if (smallest < -tolerance) {
    refuse(field, "positive semidefinite", "smallest eigenvalue " + toText(smallest));
  }
}

void validateJoint(const SerialJointParams& joint, const std::string& at) {
  if (joint.type != SerialJointParams::Type::Revolute &&
      joint.type != SerialJointParams::Type::Prismatic) {
    refuse(at + "type", "Revolute or Prismatic", std::to_string(static_cast<int>(joint.type)));
  }
  requireFinite(at + "a", joint.a);
  requireFinite(at + "alpha", joint.alpha);
  requireFinite(at + "d", joint.d);
  requireFinite(at + "theta", joint.theta);
  requireNonNegative(at + "mass", joint.mass);
  requireFinite(at + "com", joint.com);
  requireInertia(at + "inertia", joint.inertia);
  requireNonNegative(at + "viscous", joint.viscous);
  requireNonNegative(at + "coulomb", joint.coulomb);
}

Matrix3d skew(const Vector3d& v) {
  Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// The 3 x 3 products of the recursions, written out and forced inline: left to itself g++ -O2
// calls Eigen's generic matrix-vector product (or a helper) out of line at these sizes, and the
// calls dominated the recursions.
[[gnu::always_inline]] inline Vector3d times(const Matrix3d& m, const Vector3d& v) {
  return Vector3d(m(0, 0) * v.x() + m(0, 1) * v.y() + m(0, 2) * v.z(),
                  m(1, 0) * v.x() + m(1, 1) * v.y() + m(1, 2) * v.z(),
                  m(2, 0) * v.x() + m(2, 1) * v.y() + m(2, 2) * v.z());
}

[[gnu::always_inline]] inline Vector3d transposeTimes(const Matrix3d& m, const Vector3d& v) {
  return Vector3d(m(0, 0) * v.x() + m(1, 0) * v.y() + m(2, 0) * v.z(),
                  m(0, 1) * v.x() + m(1, 1) * v.y() + m(2, 1) * v.z(),
                  m(0, 2) * v.x() + m(1, 2) * v.y() + m(2, 2) * v.z());
}

/// The joint's motion subspace in its own link frame. Standard DH moves link i about or along
/// z_{i-1}, which sits at the parent origin: in frame i that axis is u = Rx(−α) e_z through
/// the point −(a, d sin α, d cos α), so a rotation also moves the origin O_i with v = (0, a cos α,
/// −a sin α). Modified DH moves link i about or along its own z axis through O_i.
void setMotionSubspace(SerialLinkConstants& link, SerialChainParams::Convention convention) {
  const bool revolute = link.type == SerialJointParams::Type::Revolute;
  Vector3d axis = Vector3d::UnitZ();
  Vector3d origin_velocity = Vector3d::Zero();
  if (convention == SerialChainParams::Convention::Standard) {
    axis = Vector3d(0.0, link.sin_alpha, link.cos_alpha);
    origin_velocity = Vector3d(0.0, link.a * link.cos_alpha, -link.a * link.sin_alpha);
  }
  link.axis_angular = revolute ? axis : Vector3d::Zero();
  link.axis_linear = revolute ? origin_velocity : axis;
}

SerialLinkConstants linkConstants(const SerialJointParams& joint,
                                  SerialChainParams::Convention convention) {
  SerialLinkConstants link;
  link.type = joint.type;
  link.a = joint.a;
  link.cos_alpha = std::cos(joint.alpha);
  link.sin_alpha = std::sin(joint.alpha);
  link.d = joint.d;
  link.theta = joint.theta;
  setMotionSubspace(link, convention);
  link.mass = joint.mass;
  link.first_moment = joint.mass * joint.com;
  link.inertia_origin =
      inertiaTensor(joint.inertia) - joint.mass * skew(joint.com) * skew(joint.com);
  link.viscous = joint.viscous;
  link.coulomb = joint.coulomb;
  return link;
}

void requireSize(const char* argument, Eigen::Index expected, Eigen::Index actual) {
  if (expected != actual) {
    throw std::invalid_argument(std::string("serial chain: ") + argument + " must have " +
                                std::to_string(expected) + " entries, got " +
                                std::to_string(actual));
  }
}

void requireShape(const char* argument, Eigen::Index rows, Eigen::Index cols,
                  const Eigen::Ref<Eigen::MatrixXd>& matrix) {
  if (matrix.rows() != rows || matrix.cols() != cols) {
    throw std::invalid_argument(std::string("serial chain: ") + argument + " must be " +
                                std::to_string(rows) + " x " + std::to_string(cols) + ", got " +
                                std::to_string(matrix.rows()) + " x " +
                                std::to_string(matrix.cols()));
  }
}

void requireData(const SerialChainModel& model, const SerialChainData& data) {
  if (data.joints() != model.joints()) {
    throw std::invalid_argument("serial chain: data must be made for the model's " +
                                std::to_string(model.joints()) + " joints, got " +
                                std::to_string(data.joints()));
  }
}

double coulombSign(double velocity, double smoothing) {
  if (smoothing > 0.0) return std::tanh(velocity / smoothing);
  return static_cast<double>((velocity > 0.0) - (velocity < 0.0));
}

double jointFriction(const SerialLinkConstants& link, double velocity, double smoothing) {
  const double viscous = link.viscous * velocity;
  // Frictionless joints are common (and KDL comparisons use them): skip the tanh.
  if (link.coulomb == 0.0) return viscous;
  return viscous + link.coulomb * coulombSign(velocity, smoothing);
}

/// ^{i-1}T_i of every joint at q (closed forms of the two DH products).
void updateJointTransforms(const SerialChainModel& model, SerialChainData& data,
                           const VectorRef& q) {
  const bool standard = model.params().convention == SerialChainParams::Convention::Standard;
  for (int i = 0; i < model.joints(); ++i) {
    const SerialLinkConstants& link = model.link(i);
    SerialLinkState& state = data.links[static_cast<std::size_t>(i)];
    const bool revolute = link.type == SerialJointParams::Type::Revolute;
    const double theta = revolute ? link.theta + q[i] : link.theta;
    const double d = revolute ? link.d : link.d + q[i];
    const double ct = std::cos(theta), st = std::sin(theta);
    const double ca = link.cos_alpha, sa = link.sin_alpha;
    if (standard) {  // Rz(θ) Tz(d) Tx(a) Rx(α)
      state.rotation_from_parent << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca;
      state.origin_in_parent << link.a * ct, link.a * st, d;
    } else {  // Rx(α) Tx(a) Rz(θ) Tz(d)
      state.rotation_from_parent << ct, -st, 0.0, ca * st, ca * ct, -sa, sa * st, sa * ct, ca;
      state.origin_in_parent << link.a, -sa * d, ca * d;
    }
  }
}

/// ^0T_i from the joint transforms, and the tool pose.
void composeLinkFrames(const SerialChainModel& model, SerialChainData& data) {
  Matrix3d rotation = Matrix3d::Identity();
  Vector3d origin = Vector3d::Zero();
  for (SerialLinkState& state : data.links) {
    origin += times(rotation, state.origin_in_parent);
    rotation = rotation * state.rotation_from_parent;
    state.rotation = rotation;
    state.origin = origin;
  }
  data.tool_rotation = rotation;
  data.tool_position = origin + times(rotation, model.params().tool_position);
}

/// Forward Newton–Euler pass: every link's spatial velocity and acceleration, from the base's
/// (at rest, linear acceleration base_acceleration).
void propagateMotion(const SerialChainModel& model, SerialChainData& data, const VectorRef& qd,
                     const VectorRef& qdd, const Vector3d& base_acceleration) {
  Vector3d w = Vector3d::Zero(), v = Vector3d::Zero();
  Vector3d dw = Vector3d::Zero(), dv = base_acceleration;
  for (int i = 0; i < model.joints(); ++i) {
    const SerialLinkConstants& link = model.link(i);
    SerialLinkState& state = data.links[static_cast<std::size_t>(i)];
    const Matrix3d& rotation = state.rotation_from_parent;
    const Vector3d& p = state.origin_in_parent;
    // The parent's motion seen at O_i, plus the joint's own rates and the transport term
    // (parent velocity × joint velocity) of the spatial acceleration.
    const Vector3d w_parent = transposeTimes(rotation, w);
    const Vector3d v_parent = transposeTimes(rotation, v + w.cross(p));
    const Vector3d dw_parent = transposeTimes(rotation, dw);
    const Vector3d dv_parent = transposeTimes(rotation, dv + dw.cross(p));
    const Vector3d joint_w = link.axis_angular * qd[i];
    const Vector3d joint_v = link.axis_linear * qd[i];
    w = w_parent + joint_w;
    v = v_parent + joint_v;
    dw = dw_parent + link.axis_angular * qdd[i] + w_parent.cross(joint_w);
    dv = dv_parent + link.axis_linear * qdd[i] + w_parent.cross(joint_v) + v_parent.cross(joint_w);
    state.angular_velocity = w;
    state.linear_velocity = v;
    state.angular_acceleration = dw;
    state.linear_acceleration = dv;
  }
}

/// Backward Newton–Euler pass: the wrench each joint transmits (the link's rate of momentum
/// plus everything outboard), projected on the joint's motion subspace.
void propagateWrenches(const SerialChainModel& model, SerialChainData& data,
                       Eigen::Ref<Eigen::VectorXd> tau) {
  Vector3d outboard_moment = Vector3d::Zero(), outboard_force = Vector3d::Zero();
  const SerialLinkState* outboard = nullptr;
  for (int i = model.joints() - 1; i >= 0; --i) {
    const SerialLinkConstants& link = model.link(i);
    SerialLinkState& state = data.links[static_cast<std::size_t>(i)];
    const Vector3d& w = state.angular_velocity;
    const Vector3d& v = state.linear_velocity;
    const Vector3d& h = link.first_moment;
    const Vector3d linear_momentum = link.mass * v + w.cross(h);
    const Vector3d angular_momentum = times(link.inertia_origin, w) + h.cross(v);
    Vector3d force = link.mass * state.linear_acceleration + state.angular_acceleration.cross(h) +
                     w.cross(linear_momentum);
    Vector3d moment = times(link.inertia_origin, state.angular_acceleration) +
                      h.cross(state.linear_acceleration) + w.cross(angular_momentum) +
                      v.cross(linear_momentum);
    if (outboard != nullptr) {
      const Vector3d child_force = times(outboard->rotation_from_parent, outboard_force);
      force += child_force;
      moment += times(outboard->rotation_from_parent, outboard_moment) +
                outboard->origin_in_parent.cross(child_force);
    }
    state.force = force;
    state.moment = moment;
    tau[i] = link.axis_angular.dot(moment) + link.axis_linear.dot(force);
    outboard_force = force;
    outboard_moment = moment;
    outboard = &state;
  }
}

void addFriction(const SerialChainModel& model, const VectorRef& qd,
                 Eigen::Ref<Eigen::VectorXd> tau) {
  const double smoothing = model.params().coulomb_smoothing;
  for (int i = 0; i < model.joints(); ++i) tau[i] += jointFriction(model.link(i), qd[i], smoothing);
}

/// Newton–Euler with the joint transforms already at q.
void newtonEuler(const SerialChainModel& model, SerialChainData& data, const VectorRef& qd,
                 const VectorRef& qdd, const Vector3d& base_acceleration,
                 Eigen::Ref<Eigen::VectorXd> tau) {
  propagateMotion(model, data, qd, qdd, base_acceleration);
  propagateWrenches(model, data, tau);
}

void requireState(const SerialChainModel& model, const SerialChainData& data, const VectorRef& q) {
  requireData(model, data);
  requireSize("q", model.joints(), q.size());
}

/// Adds the composite body of links i+1..n (given in frame i+1) to link i's, in frame i:
/// mass m, first moment h' = R h + m p, inertia about O_i
/// I' = R I Rᵀ − [Rh]×[p]× − [p]×[Rh]× − m [p]×² (parallel axis theorem on I_O).
void accumulateComposite(SerialLinkState& state, const SerialLinkState& outboard) {
  const Matrix3d& rotation = outboard.rotation_from_parent;
  const Vector3d& p = outboard.origin_in_parent;
  const double mass = outboard.composite_mass;
  const Vector3d rotated_moment = times(rotation, outboard.composite_first_moment);
  const Matrix3d p_cross = skew(p);
  const Matrix3d moment_cross = skew(rotated_moment);
  state.composite_mass += mass;
  state.composite_first_moment += rotated_moment + mass * p;
  state.composite_inertia += rotation * outboard.composite_inertia * rotation.transpose() -
                             moment_cross * p_cross - p_cross * moment_cross -
                             mass * p_cross * p_cross;
}

void computeComposites(const SerialChainModel& model, SerialChainData& data) {
  for (int i = model.joints() - 1; i >= 0; --i) {
    const SerialLinkConstants& link = model.link(i);
    SerialLinkState& state = data.links[static_cast<std::size_t>(i)];
    state.composite_mass = link.mass;
    state.composite_first_moment = link.first_moment;
    state.composite_inertia = link.inertia_origin;
    if (i + 1 < model.joints()) {
      accumulateComposite(state, data.links[static_cast<std::size_t>(i + 1)]);
    }
  }
}

/// Column i of M: the wrench the composite body i..n needs for a unit q̈_i, carried inward and
/// projected on every inboard joint's subspace.
void fillMassColumn(const SerialChainModel& model, const SerialChainData& data, int i,
                    Eigen::Ref<Eigen::MatrixXd> mass) {
  const SerialLinkConstants& link = model.link(i);
  const SerialLinkState& state = data.links[static_cast<std::size_t>(i)];
  const Vector3d& h = state.composite_first_moment;
  Vector3d force = state.composite_mass * link.axis_linear + link.axis_angular.cross(h);
  Vector3d moment = times(state.composite_inertia, link.axis_angular) + h.cross(link.axis_linear);
  mass(i, i) = link.axis_angular.dot(moment) + link.axis_linear.dot(force);
  for (int j = i - 1; j >= 0; --j) {
    const SerialLinkState& child = data.links[static_cast<std::size_t>(j + 1)];
    force = times(child.rotation_from_parent, force);
    moment = times(child.rotation_from_parent, moment) + child.origin_in_parent.cross(force);
    const SerialLinkConstants& inboard = model.link(j);
    mass(j, i) = inboard.axis_angular.dot(moment) + inboard.axis_linear.dot(force);
    mass(i, j) = mass(j, i);
  }
}

void compositeRigidBody(const SerialChainModel& model, SerialChainData& data,
                        Eigen::Ref<Eigen::MatrixXd> mass) {
  computeComposites(model, data);
  for (int i = 0; i < model.joints(); ++i) fillMassColumn(model, data, i, mass);
}

}  // namespace

void SerialChainParams::validate() const {
  if (joints.empty()) refuse("joints", "at least 1 entry", "0");
  for (std::size_t i = 0; i < joints.size(); ++i) {
    validateJoint(joints[i], "joints[" + std::to_string(i) + "].");
  }
  requireFinite("gravity", gravity);
  requireFinite("tool_position", tool_position);
  requireNonNegative("coulomb_smoothing", coulomb_smoothing);
  if (convention != Convention::Standard && convention != Convention::Modified) {
    refuse("convention", "Standard or Modified", std::to_string(static_cast<int>(convention)));
  }
}

SerialChainParams SerialChainParams::puma560() {
  using std::numbers::pi;
  struct Row {
    double a, alpha, d, mass;
    Eigen::Vector3d com;
    std::array<double, 6> inertia;
  };
  const Row rows[] = {
      {0.0, pi / 2, 0.0, 0.0, {0.0, 0.0, 0.0}, {0.0, 0.35, 0.0, 0.0, 0.0, 0.0}},
      {0.4318, 0.0, 0.0, 17.4, {-0.3638, 0.006, 0.2275}, {0.13, 0.524, 0.539, 0.0, 0.0, 0.0}},
      {0.0203,
       -pi / 2,
       0.15005,
       4.8,
       {-0.0203, -0.0141, 0.070},
       {0.066, 0.086, 0.0125, 0.0, 0.0, 0.0}},
      {0.0, pi / 2, 0.4318, 0.82, {0.0, 0.019, 0.0}, {1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0}},
      {0.0, -pi / 2, 0.0, 0.34, {0.0, 0.0, 0.0}, {0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0}},
      {0.0, 0.0, 0.0, 0.09, {0.0, 0.0, 0.032}, {0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0}},
  };
  SerialChainParams params;
  for (const Row& row : rows) {
    SerialJointParams joint;
    joint.a = row.a;
    joint.alpha = row.alpha;
    joint.d = row.d;
    joint.mass = row.mass;
    joint.com = row.com;
    joint.inertia = row.inertia;
    params.joints.push_back(joint);
  }
  return params;
}

SerialChainModel::SerialChainModel(SerialChainParams params) : params_(std::move(params)) {
  params_.validate();
  links_.reserve(params_.joints.size());
  for (const SerialJointParams& joint : params_.joints) {
    links_.push_back(linkConstants(joint, params_.convention));
  }
}

SerialChainData::SerialChainData(const SerialChainModel& model)
    : links(static_cast<std::size_t>(model.joints())),
      mass_matrix(Eigen::MatrixXd::Zero(model.joints(), model.joints())),
      bias(Eigen::VectorXd::Zero(model.joints())),
      zero(Eigen::VectorXd::Zero(model.joints())),
      mass_ldlt(model.joints()) {}

void forwardKinematics(const SerialChainModel& model, SerialChainData& data, const VectorRef& q) {
  requireState(model, data, q);
  updateJointTransforms(model, data, q);
  composeLinkFrames(model, data);
}

void toolJacobian(const SerialChainModel& model, SerialChainData& data, const VectorRef& q,
                  Eigen::Ref<Eigen::MatrixXd> jacobian) {
  requireShape("jacobian", 6, model.joints(), jacobian);
  forwardKinematics(model, data, q);
  for (int i = 0; i < model.joints(); ++i) {
    const SerialLinkConstants& link = model.link(i);
    const SerialLinkState& state = data.links[static_cast<std::size_t>(i)];
    const Vector3d angular = times(state.rotation, link.axis_angular);
    const Vector3d origin_velocity = times(state.rotation, link.axis_linear);
    jacobian.col(i).head<3>() = origin_velocity + angular.cross(data.tool_position - state.origin);
    jacobian.col(i).tail<3>() = angular;
  }
}

Eigen::Matrix<double, 6, 1> toolAccelerationBias(const SerialChainModel& model,
                                                 SerialChainData& data, const VectorRef& q,
                                                 const VectorRef& qd) {
  requireSize("qd", model.joints(), qd.size());
  forwardKinematics(model, data, q);
  propagateMotion(model, data, qd, data.zero, Vector3d::Zero());
  // Classical acceleration of the body point t from the spatial acceleration at O_n.
  const SerialLinkState& last = data.links.back();
  const Vector3d& t = model.params().tool_position;
  const Vector3d& w = last.angular_velocity;
  const Vector3d point_velocity = last.linear_velocity + w.cross(t);
  const Vector3d point_acceleration =
      last.linear_acceleration + last.angular_acceleration.cross(t) + w.cross(point_velocity);
  Eigen::Matrix<double, 6, 1> bias;
  bias.head<3>() = last.rotation * point_acceleration;
  bias.tail<3>() = last.rotation * last.angular_acceleration;
  return bias;
}

void inverseDynamics(const SerialChainModel& model, SerialChainData& data, const VectorRef& q,
                     const VectorRef& qd, const VectorRef& qdd, Eigen::Ref<Eigen::VectorXd> tau) {
  requireState(model, data, q);
  requireSize("qd", model.joints(), qd.size());
  requireSize("qdd", model.joints(), qdd.size());
  requireSize("tau", model.joints(), tau.size());
  updateJointTransforms(model, data, q);
  newtonEuler(model, data, qd, qdd, -model.params().gravity, tau);
  addFriction(model, qd, tau);
}

void inertialTorque(const SerialChainModel& model, SerialChainData& data, const VectorRef& q,
                    const VectorRef& qd, const VectorRef& qdd, Eigen::Ref<Eigen::VectorXd> tau) {
  requireState(model, data, q);
  requireSize("qd", model.joints(), qd.size());
  requireSize("qdd", model.joints(), qdd.size());
  requireSize("tau", model.joints(), tau.size());
  updateJointTransforms(model, data, q);
  newtonEuler(model, data, qd, qdd, Vector3d::Zero(), tau);
}

void gravityTorque(const SerialChainModel& model, SerialChainData& data, const VectorRef& q,
                   Eigen::Ref<Eigen::VectorXd> tau) {
  requireState(model, data, q);
  requireSize("tau", model.joints(), tau.size());
  updateJointTransforms(model, data, q);
  newtonEuler(model, data, data.zero, data.zero, -model.params().gravity, tau);
}

void frictionTorque(const SerialChainModel& model, const VectorRef& qd,
                    Eigen::Ref<Eigen::VectorXd> tau) {
  requireSize("qd", model.joints(), qd.size());
  requireSize("tau", model.joints(), tau.size());
  tau.setZero();
  addFriction(model, qd, tau);
}

void massMatrix(const SerialChainModel& model, SerialChainData& data, const VectorRef& q,
                Eigen::Ref<Eigen::MatrixXd> mass) {
  requireState(model, data, q);
  requireShape("mass", model.joints(), model.joints(), mass);
  updateJointTransforms(model, data, q);
  compositeRigidBody(model, data, mass);
}

void forwardDynamics(const SerialChainModel& model, SerialChainData& data, const VectorRef& q,
                     const VectorRef& qd, const VectorRef& tau, Eigen::Ref<Eigen::VectorXd> qdd) {
  requireState(model, data, q);
  requireSize("qd", model.joints(), qd.size());
  requireSize("tau", model.joints(), tau.size());
  requireSize("qdd", model.joints(), qdd.size());
  updateJointTransforms(model, data, q);
  compositeRigidBody(model, data, data.mass_matrix);
  newtonEuler(model, data, qd, data.zero, -model.params().gravity, data.bias);
  addFriction(model, qd, data.bias);
  data.mass_ldlt.compute(data.mass_matrix);
  const double smallest_pivot = data.mass_ldlt.vectorD().minCoeff();
  if (data.mass_ldlt.info() != Eigen::Success || !(smallest_pivot > 0.0)) {
    throw std::runtime_error(
        "serial chain: the mass matrix M(q) must be positive definite, got smallest LDLT pivot " +
        toText(smallest_pivot));
  }
  data.bias = tau - data.bias;
  qdd = data.mass_ldlt.solve(data.bias);
}

double kineticEnergy(const SerialChainModel& model, SerialChainData& data, const VectorRef& q,
                     const VectorRef& qd) {
  requireState(model, data, q);
  requireSize("qd", model.joints(), qd.size());
  updateJointTransforms(model, data, q);
  propagateMotion(model, data, qd, data.zero, Vector3d::Zero());
  double twice_energy = 0.0;
  for (int i = 0; i < model.joints(); ++i) {
    const SerialLinkConstants& link = model.link(i);
    const SerialLinkState& state = data.links[static_cast<std::size_t>(i)];
    const Vector3d& w = state.angular_velocity;
    const Vector3d& v = state.linear_velocity;
    // ½ (ω·L_O + v·p) with the body's momenta about its frame origin.
    twice_energy += w.dot(times(link.inertia_origin, w) + link.first_moment.cross(v)) +
                    v.dot(link.mass * v + w.cross(link.first_moment));
  }
  return 0.5 * twice_energy;
}

double potentialEnergy(const SerialChainModel& model, SerialChainData& data, const VectorRef& q) {
  forwardKinematics(model, data, q);
  Vector3d weighted_com = Vector3d::Zero();  // Σ m_i r_ci in the base frame
  for (int i = 0; i < model.joints(); ++i) {
    const SerialLinkState& state = data.links[static_cast<std::size_t>(i)];
    weighted_com += model.link(i).mass * state.origin + state.rotation * model.link(i).first_moment;
  }
  return -model.params().gravity.dot(weighted_com);
}

}  // namespace flexplan
