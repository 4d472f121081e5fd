#include "planning/robots/h4/h4_simulation.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

#include "integrators/ode_system.hpp"

namespace flexplan {
namespace {

class H4ClosedLoopOde final : public OdeSystem {
 public:
  H4ClosedLoopOde(const H4Model& nominal, const H4Model& plant, const H4Reference& reference,
                  bool redundant, const H4PdGains& gains, const H4Vector& X0)
      : nominal_(nominal),
        plant_(plant),
        reference_(reference),
        redundant_(redundant),
        gains_(gains),
        X_(X0) {}

  int size() const override { return 8; }

  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    const H4Vector q = y.head<4>(), qd = y.tail<4>();
    H4Vector tau, qdd;
    torque(t, q, qd, tau);
    plant_.forwardDynamics(q, X_, qd, tau, data_, qdd);
    ydot.head<4>() = qd;
    ydot.tail<4>() = qdd;
  }

  /// The controller's torque at (t, q, q̇); updates the plant pose X_ (FK of q).
  void torque(double t, const H4Vector& q, const H4Vector& qd, H4Vector& tau) {
    H4Vector Xd_pose, Xd_rate, q_d;
    reference_(t, Xd_pose, Xd_rate);
    if (nominal_.inverseKinematics(Xd_pose, q_d) != H4Status::Ok) {
      throw std::runtime_error("h4 closed loop: the reference leaves the workspace at t = " +
                               std::to_string(t));
    }
    // Newton from the set-point, not from the last call: CVODES' trial steps must not leave the
    // warm start on another assembly mode (the right-hand side must be a function of (t, y)).
    X_ = Xd_pose;
    const H4Status fk = plant_.forwardKinematics(q, X_, data_);
    if (fk != H4Status::Ok)
      throw std::runtime_error(std::string("h4 closed loop: plant forward kinematics: ") +
                               toString(fk));
    const double theta_real = X_[3];
    nominal_.jacobians(q_d, Xd_pose, nominal_data_);
    const H4Vector qd_d =
        nominal_data_.Jq.diagonal().cwiseInverse().cwiseProduct(nominal_data_.Jx * Xd_rate);
    H4Vector dq = q_d - q;
    if (redundant_) dq = redundantCorrection(nominal_data_.J.row(3), dq, Xd_pose[3] - theta_real);
    H4Vector gravity;
    nominal_.inverseDynamics(q_d, Xd_pose, H4Vector::Zero(), H4Vector::Zero(), nominal_data_,
                             gravity);
    tau = gains_.kp * dq + gains_.kd * (qd_d - qd) + gravity;
  }

  const H4Vector& pose() const { return X_; }

 private:
  const H4Model& nominal_;
  const H4Model& plant_;
  const H4Reference& reference_;
  bool redundant_;
  H4PdGains gains_;
  H4Vector X_;
  H4Data data_, nominal_data_;
};

}  // namespace

void H4PdGains::validate() const {
  if (!std::isfinite(kp) || kp <= 0.0)
    throw std::invalid_argument("h4 control: kp expected > 0, got " + std::to_string(kp));
  if (!std::isfinite(kd) || kd < 0.0)
    throw std::invalid_argument("h4 control: kd expected >= 0, got " + std::to_string(kd));
}

H4ClosedLoop simulateH4ClosedLoop(const H4Model& nominal, const H4Model& plant,
                                  const H4Reference& reference, bool redundant,
                                  const H4PdGains& gains, const std::vector<double>& times,
                                  const IntegratorOptions& options) {
  gains.validate();
  H4ClosedLoop out;
  H4Vector X0, rate0, q0;
  reference(0.0, X0, rate0);
  if (plant.inverseKinematics(X0, q0) != H4Status::Ok) {
    out.integration.status = IntegratorStatus::InvalidInput;
    out.integration.message = "h4 closed loop: the start pose is outside the plant's workspace";
    return out;
  }
  H4ClosedLoopOde ode(nominal, plant, reference, redundant, gains, X0);
  Eigen::VectorXd y0(8);
  y0 << q0, H4Vector::Zero();
  out.integration = CvodesIntegrator(options).integrate(ode, 0.0, y0, times);
  const auto K = static_cast<Eigen::Index>(out.integration.times.size());
  out.X_real.resize(4, K);
  out.X_ref.resize(4, K);
  out.tau.resize(4, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    const double t = out.integration.times[static_cast<std::size_t>(k)];
    H4Vector tau, X, Xd;
    ode.torque(t, out.integration.states.col(k).head<4>(), out.integration.states.col(k).tail<4>(),
               tau);
    reference(t, X, Xd);
    out.X_real.col(k) = ode.pose();
    out.X_ref.col(k) = X;
    out.tau.col(k) = tau;
  }
  return out;
}

}  // namespace flexplan
