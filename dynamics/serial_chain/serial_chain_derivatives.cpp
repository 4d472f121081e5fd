#include "dynamics/serial_chain/serial_chain_derivatives.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

// The names below differ from serial_chain.cpp's file-local helpers on purpose: the unity build
// compiles both files as one translation unit.

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Spatial = SerialSpatialVector;
using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;

[[gnu::always_inline]] inline Spatial operator+(const Spatial& a, const Spatial& b) {
  return {a.angular + b.angular, a.linear + b.linear};
}

[[gnu::always_inline]] inline Spatial operator-(const Spatial& a, const Spatial& b) {
  return {a.angular - b.angular, a.linear - b.linear};
}

[[gnu::always_inline]] inline Spatial operator*(double s, const Spatial& a) {
  return {s * a.angular, s * a.linear};
}

/// Motion × motion: (ω × ω', ω × v' + v × ω').
[[gnu::always_inline]] inline Spatial motionCross(const Spatial& m, const Spatial& x) {
  return {m.angular.cross(x.angular), m.angular.cross(x.linear) + m.linear.cross(x.angular)};
}

/// Motion ×* force: (ω × n + v × f, ω × f).
[[gnu::always_inline]] inline Spatial forceCross(const Spatial& m, const Spatial& f) {
  return {m.angular.cross(f.angular) + m.linear.cross(f.linear), m.angular.cross(f.linear)};
}

/// The power of a force on a motion: n·ω + f·v.
[[gnu::always_inline]] inline double power(const Spatial& f, const Spatial& m) {
  return f.angular.dot(m.angular) + f.linear.dot(m.linear);
}

// Matrix-vector products written out: g++ would otherwise call Eigen's generic product out of
// line at this size (as serial_chain.cpp notes for its recursions).
[[gnu::always_inline]] inline Vector3d rotate(const Matrix3d& m, const Vector3d& v) {
  return Vector3d(m(0, 0) * v.x() + m(0, 1) * v.y() + m(0, 2) * v.z(),
                  m(1, 0) * v.x() + m(1, 1) * v.y() + m(1, 2) * v.z(),
                  m(2, 0) * v.x() + m(2, 1) * v.y() + m(2, 2) * v.z());
}

/// Spatial inertia (mass, first moment h, inertia about O) times a motion: the momentum
/// (I_O ω + h × v, m v + ω × h).
[[gnu::always_inline]] inline Spatial inertiaTimes(double mass, const Vector3d& h,
                                                   const Matrix3d& inertia, const Spatial& m) {
  return {rotate(inertia, m.angular) + h.cross(m.linear), mass * m.linear + m.angular.cross(h)};
}

/// Σ x for Σ = [block, [σ]×; −[σ]×, 0].
[[gnu::always_inline]] inline Spatial sigmaTimes(const Matrix3d& block, const Vector3d& sigma,
                                                 const Spatial& m) {
  return {rotate(block, m.angular) + sigma.cross(m.linear), m.angular.cross(sigma)};
}

Matrix3d crossMatrix(const Vector3d& v) {
  Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

[[noreturn]] void refuseShape(const std::string& argument, const std::string& expected,
                              const std::string& actual) {
  throw std::invalid_argument("serial chain derivatives: " + argument + " must " + expected +
                              ", got " + actual);
}

void requireEntries(const char* argument, Eigen::Index expected, Eigen::Index actual) {
  if (expected != actual) {
    refuseShape(argument, "have " + std::to_string(expected) + " entries", std::to_string(actual));
  }
}

void requireSquare(const char* argument, Eigen::Index n, const Eigen::Ref<Eigen::MatrixXd>& m) {
  if (m.rows() != n || m.cols() != n) {
    refuseShape(argument, "be " + std::to_string(n) + " x " + std::to_string(n),
                std::to_string(m.rows()) + " x " + std::to_string(m.cols()));
  }
}

void requireArguments(const SerialChainModel& model, const SerialChainDerivativeData& data,
                      const ConstVectorRef& q, const ConstVectorRef& qd, const ConstVectorRef& qdd,
                      const Eigen::Ref<Eigen::VectorXd>& tau,
                      const Eigen::Ref<Eigen::MatrixXd>& dtau_dq,
                      const Eigen::Ref<Eigen::MatrixXd>& dtau_dqd,
                      const Eigen::Ref<Eigen::MatrixXd>& dtau_dqdd) {
  const int n = model.joints();
  if (data.joints() != n || data.chain.joints() != n) {
    refuseShape("data", "be made for the model's " + std::to_string(n) + " joints",
                std::to_string(data.joints()));
  }
  requireEntries("q", n, q.size());
  requireEntries("qd", n, qd.size());
  requireEntries("qdd", n, qdd.size());
  requireEntries("tau", n, tau.size());
  requireSquare("dtau_dq", n, dtau_dq);
  requireSquare("dtau_dqd", n, dtau_dqd);
  requireSquare("dtau_dqdd", n, dtau_dqdd);
}

/// ∂f_i/∂q̇_i of the friction law of serial_chain.hpp.
double frictionSlope(const SerialLinkConstants& link, double velocity, double smoothing) {
  if (link.coulomb == 0.0 || smoothing == 0.0) return link.viscous;
  const double sign = std::tanh(velocity / smoothing);
  return link.viscous + link.coulomb * (1.0 - sign * sign) / smoothing;
}

/// Link i's own spatial inertia in the base frame about the base origin, as the start of its
/// composite: h = R h_i + m p, I_O = R I_i Rᵀ − [R h_i]×[p]× − [p]×[R h_i]× − m [p]×² (parallel
/// axes from the link origin p to the base origin).
void setLinkInertia(const SerialLinkConstants& link, const SerialLinkState& frame,
                    SerialLinkDerivativeState& state) {
  const Matrix3d& rotation = frame.rotation;
  const Vector3d& p = frame.origin;
  const Vector3d turned_moment = rotate(rotation, link.first_moment);
  const Matrix3d p_cross = crossMatrix(p);
  const Matrix3d moment_cross = crossMatrix(turned_moment);
  state.composite_mass = link.mass;
  state.composite_first_moment = turned_moment + link.mass * p;
  state.composite_inertia = rotation * link.inertia_origin * rotation.transpose() -
                            moment_cross * p_cross - p_cross * moment_cross -
                            link.mass * p_cross * p_cross;
}

/// P + Pᵀ for P = I (V ×), V = (ω, v): upper-left block I_O[ω]× − [ω]×I_O + [h]×[v]× + [v]×[h]×
/// (symmetric), off-diagonal [σ]× with σ = h × ω − m v, lower-right block 0.
void setLinkSigma(SerialLinkDerivativeState& state) {
  const Vector3d& w = state.velocity.angular;
  const Vector3d& v = state.velocity.linear;
  const Vector3d& h = state.composite_first_moment;
  const Matrix3d half = state.composite_inertia * crossMatrix(w) + v * h.transpose() -
                        h.dot(v) * Matrix3d::Identity();
  state.sigma_block = half + half.transpose();
  state.sigma = h.cross(w) - state.composite_mass * v;
}

/// Forward pass: S_i, V_i, U_i, B_i, A_i and link i's own inertia, momentum, force and Σ.
void forwardPass(const SerialChainModel& model, SerialChainDerivativeData& data,
                 const ConstVectorRef& qd, const ConstVectorRef& qdd) {
  Spatial velocity;
  Spatial acceleration{Vector3d::Zero(), -model.params().gravity};
  for (int i = 0; i < model.joints(); ++i) {
    const SerialLinkConstants& link = model.link(i);
    const SerialLinkState& frame = data.chain.links[static_cast<std::size_t>(i)];
    SerialLinkDerivativeState& state = data.links[static_cast<std::size_t>(i)];
    state.axis.angular = rotate(frame.rotation, link.axis_angular);
    state.axis.linear =
        rotate(frame.rotation, link.axis_linear) + frame.origin.cross(state.axis.angular);
    state.axis_rate = motionCross(velocity, state.axis);
    state.q_shift =
        motionCross(acceleration, state.axis) - motionCross(state.axis_rate, velocity);
    velocity = velocity + qd[i] * state.axis;
    acceleration = acceleration + qdd[i] * state.axis + qd[i] * state.axis_rate;
    state.velocity = velocity;
    state.acceleration = acceleration;
    setLinkInertia(link, frame, state);
    const double m = state.composite_mass;
    const Vector3d& h = state.composite_first_moment;
    const Matrix3d& inertia = state.composite_inertia;
    state.composite_momentum = inertiaTimes(m, h, inertia, velocity);
    state.composite_force = inertiaTimes(m, h, inertia, acceleration) +
                            forceCross(velocity, state.composite_momentum);
    setLinkSigma(state);
  }
}

/// Adds the composite of links i+1.. to link i's own quantities: in one frame a plain sum.
void addOutboard(SerialLinkDerivativeState& state, const SerialLinkDerivativeState& outboard) {
  state.composite_mass += outboard.composite_mass;
  state.composite_first_moment += outboard.composite_first_moment;
  state.composite_inertia += outboard.composite_inertia;
  state.composite_momentum = state.composite_momentum + outboard.composite_momentum;
  state.composite_force = state.composite_force + outboard.composite_force;
  state.sigma_block += outboard.sigma_block;
  state.sigma += outboard.sigma;
}

/// Y_i, Z_i, W_i and W'_i of the header comment from link i's composites.
void setRowsAndColumns(SerialLinkDerivativeState& state) {
  const double m = state.composite_mass;
  const Vector3d& h = state.composite_first_moment;
  const Matrix3d& inertia = state.composite_inertia;
  const Spatial& s = state.axis;
  const Spatial& u = state.axis_rate;
  const Spatial& momentum = state.composite_momentum;
  const Spatial sigma_s = sigmaTimes(state.sigma_block, state.sigma, s);
  const Spatial s_cross_momentum = forceCross(s, momentum);
  state.row_inertia = inertiaTimes(m, h, inertia, s);
  state.row_coupling = Spatial{} - sigma_s - s_cross_momentum;
  state.column_q = inertiaTimes(m, h, inertia, state.q_shift) -
                   sigmaTimes(state.sigma_block, state.sigma, u) + forceCross(u, momentum) +
                   forceCross(s, state.composite_force);
  state.column_qd = 2.0 * inertiaTimes(m, h, inertia, u) - sigma_s + s_cross_momentum;
}

/// Backward pass: composites, τ without friction, and the rows and columns of every link.
void backwardPass(SerialChainDerivativeData& data, Eigen::Ref<Eigen::VectorXd> tau) {
  for (int i = data.joints() - 1; i >= 0; --i) {
    SerialLinkDerivativeState& state = data.links[static_cast<std::size_t>(i)];
    if (i + 1 < data.joints()) addOutboard(state, data.links[static_cast<std::size_t>(i + 1)]);
    tau[i] = power(state.composite_force, state.axis);
    setRowsAndColumns(state);
  }
}

/// Column j of ∂τ/∂q and ∂τ/∂q̇: above the diagonal the joint's turning of everything outboard
/// seen by the inboard axes, from the diagonal down the rows of the outboard links. M from the
/// same composites, M_ij = Y_i·S_j (i ≥ j): the composite-rigid-body formula, at no extra pass.
void fillColumns(const SerialChainDerivativeData& data, Eigen::Ref<Eigen::MatrixXd> dtau_dq,
                 Eigen::Ref<Eigen::MatrixXd> dtau_dqd, Eigen::Ref<Eigen::MatrixXd> mass) {
  const int n = data.joints();
  for (int j = 0; j < n; ++j) {
    const SerialLinkDerivativeState& column = data.links[static_cast<std::size_t>(j)];
    for (int i = 0; i < j; ++i) {
      const Spatial& axis = data.links[static_cast<std::size_t>(i)].axis;
      dtau_dq(i, j) = power(column.column_q, axis);
      dtau_dqd(i, j) = power(column.column_qd, axis);
    }
    for (int i = j; i < n; ++i) {
      const SerialLinkDerivativeState& row = data.links[static_cast<std::size_t>(i)];
      dtau_dq(i, j) = power(row.row_inertia, column.q_shift) +
                      power(row.row_coupling, column.axis_rate);
      dtau_dqd(i, j) = 2.0 * power(row.row_inertia, column.axis_rate) +
                       power(row.row_coupling, column.axis);
      mass(i, j) = power(row.row_inertia, column.axis);
      mass(j, i) = mass(i, j);
    }
  }
}

/// Friction: its values by the model's own law (frictionTorque, one definition of it), its slopes
/// on the diagonal of ∂τ/∂q̇.
void addFrictionTerms(const SerialChainModel& model, SerialChainDerivativeData& data,
                      const ConstVectorRef& qd, Eigen::Ref<Eigen::VectorXd> tau,
                      Eigen::Ref<Eigen::MatrixXd> dtau_dqd) {
  frictionTorque(model, qd, data.friction);
  tau += data.friction;
  const double smoothing = model.params().coulomb_smoothing;
  for (int i = 0; i < model.joints(); ++i) {
    dtau_dqd(i, i) += frictionSlope(model.link(i), qd[i], smoothing);
  }
}

}  // namespace

SerialChainDerivativeData::SerialChainDerivativeData(const SerialChainModel& model)
    : chain(model),
      links(static_cast<std::size_t>(model.joints())),
      friction(Eigen::VectorXd::Zero(model.joints())) {}

void inverseDynamicsDerivatives(const SerialChainModel& model, SerialChainDerivativeData& data,
                                const ConstVectorRef& q, const ConstVectorRef& qd,
                                const ConstVectorRef& qdd, Eigen::Ref<Eigen::VectorXd> tau,
                                Eigen::Ref<Eigen::MatrixXd> dtau_dq,
                                Eigen::Ref<Eigen::MatrixXd> dtau_dqd,
                                Eigen::Ref<Eigen::MatrixXd> dtau_dqdd) {
  requireArguments(model, data, q, qd, qdd, tau, dtau_dq, dtau_dqd, dtau_dqdd);
  forwardKinematics(model, data.chain, q);
  forwardPass(model, data, qd, qdd);
  backwardPass(data, tau);
  fillColumns(data, dtau_dq, dtau_dqd, dtau_dqdd);
  addFrictionTerms(model, data, qd, tau, dtau_dqd);
}

}  // namespace flexplan
