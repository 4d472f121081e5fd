#include "flexplan/planning/arm_simulation.hpp"

#include <cmath>
#include <stdexcept>

namespace flexplan {
namespace {

// y = (Φ, Φ̇): ẏ = (Φ̇, Φ̈(t, Φ, Φ̇)) with the joints following the prescribed motion.
class PrescribedMotionOde final : public OdeSystem {
 public:
  PrescribedMotionOde(const FlexibleChainModel& model, const JointMotionFn& motion)
      : model_(model), motion_(motion), data_(model), q_(model.nq()), qd_(model.nq()),
        qdd_(model.nq()), no_tau_(0) {}

  int size() const override { return 2 * model_.nf(); }

  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    const int nf = model_.nf();
    motion_(t, q_, qd_, qdd_);
    ydot.head(nf) = y.tail(nf);
    prescribedMotion(model_, data_, q_, qd_, qdd_, y.head(nf), y.tail(nf), ydot.tail(nf), no_tau_);
  }

 private:
  const FlexibleChainModel& model_;
  const JointMotionFn& motion_;
  FlexibleChainData data_;
  Eigen::VectorXd q_, qd_, qdd_, no_tau_;
};

class ForwardDynamicsOde final : public OdeSystem {
 public:
  ForwardDynamicsOde(const FlexibleChainModel& model, const JointTorqueFn& torque)
      : model_(model), torque_(torque), data_(model), tau_(model.nq()) {}

  int size() const override { return 2 * model_.nz(); }

  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    const int nz = model_.nz();
    torque_(t, tau_);
    ydot.head(nz) = y.tail(nz);
    forwardDynamics(model_, data_, y.head(nz), y.tail(nz), tau_, ydot.tail(nz));
  }

 private:
  const FlexibleChainModel& model_;
  const JointTorqueFn& torque_;
  FlexibleChainData data_;
  Eigen::VectorXd tau_;
};

void recordSamples(const FlexibleChainModel& model, const JointMotionFn& motion,
                   ArmResponse& out) {
  const int n = model.nq();
  const int nf = model.nf();
  const int K = static_cast<int>(out.integration.times.size());
  out.times = out.integration.times;
  out.q.resize(n, K);
  out.qd.resize(n, K);
  out.qdd.resize(n, K);
  out.tau.resize(n, K);
  out.phi = out.integration.states.topRows(nf);
  out.phid = out.integration.states.bottomRows(nf);
  out.tip_deflection.resize(2, K);
  out.tip_deflection_norm.resize(K);
  FlexibleChainData data(model);
  Eigen::VectorXd phidd(nf), tau(n);
  for (int k = 0; k < K; ++k) {
    motion(out.times[k], out.q.col(k), out.qd.col(k), out.qdd.col(k));
    prescribedMotion(model, data, out.q.col(k), out.qd.col(k), out.qdd.col(k), out.phi.col(k),
                     out.phid.col(k), phidd, tau);
    out.tau.col(k) = tau;
    out.tip_deflection.col(k) = endpointPosition(model, out.q.col(k), out.phi.col(k)) -
                                rigidEndpointPosition(model, out.q.col(k));
    out.tip_deflection_norm[k] = out.tip_deflection.col(k).norm();
  }
  out.integration.states.resize(0, 0);
}

}  // namespace

ArmResponse simulatePrescribedMotion(const FlexibleChainModel& model, const JointMotionFn& motion,
                                     const std::vector<double>& sample_times,
                                     const IntegratorOptions& options) {
  PrescribedMotionOde ode(model, motion);
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(ode.size());
  ArmResponse out;
  out.integration = CvodesIntegrator(options).integrate(ode, 0.0, rest, sample_times);
  recordSamples(model, motion, out);
  return out;
}

IntegrationResult simulateForwardDynamics(const FlexibleChainModel& model,
                                          const JointTorqueFn& torque, const Eigen::VectorXd& z0,
                                          const Eigen::VectorXd& zd0,
                                          const std::vector<double>& sample_times,
                                          const IntegratorOptions& options) {
  if (z0.size() != model.nz() || zd0.size() != model.nz()) {
    throw std::invalid_argument("simulateForwardDynamics: z0 and zd0 must have nz = " +
                                std::to_string(model.nz()) + " entries, got " +
                                std::to_string(z0.size()) + " and " + std::to_string(zd0.size()));
  }
  ForwardDynamicsOde ode(model, torque);
  Eigen::VectorXd y0(ode.size());
  y0 << z0, zd0;
  return CvodesIntegrator(options).integrate(ode, 0.0, y0, sample_times);
}

std::vector<double> uniformTimes(double end, double dt) {
  if (!(dt > 0.0) || !(end >= 0.0) || !std::isfinite(end)) {
    throw std::invalid_argument("uniformTimes: need end >= 0 and dt > 0, got end = " +
                                std::to_string(end) + ", dt = " + std::to_string(dt));
  }
  std::vector<double> t;
  const long count = static_cast<long>(std::floor(end / dt + 1e-9));
  for (long k = 0; k <= count; ++k) t.push_back(k * dt);
  if (end - t.back() > 1e-9 * dt) t.push_back(end);
  return t;
}

}  // namespace flexplan
