#include "planning/robots/serial_chain/serial_chain_simulation.hpp"

#include "integrators/ode_system.hpp"

namespace flexplan {
namespace {

class SerialChainOde final : public OdeSystem {
 public:
  SerialChainOde(const SerialChainModel& model, const SerialTorqueFn& torque)
      : model_(model), torque_(torque), data_(model), tau_(model.joints()), qdd_(model.joints()) {}

  int size() const override { return 2 * model_.joints(); }

  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> ydot) override {
    const int n = model_.joints();
    torque_(t, y.head(n), y.tail(n), tau_);
    forwardDynamics(model_, data_, y.head(n), y.tail(n), tau_, qdd_);
    ydot.head(n) = y.tail(n);
    ydot.tail(n) = qdd_;
  }

 private:
  const SerialChainModel& model_;
  const SerialTorqueFn& torque_;
  SerialChainData data_;
  Eigen::VectorXd tau_, qdd_;
};

}  // namespace

IntegrationResult simulateSerialChain(const SerialChainModel& model, const SerialTorqueFn& torque,
                                      const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                                      const std::vector<double>& sample_times, const IntegratorOptions& options) {
  SerialChainOde ode(model, torque);
  Eigen::VectorXd y0(2 * model.joints());
  y0 << q0, qd0;
  return CvodesIntegrator(options).integrate(ode, 0.0, y0, sample_times);
}

}  // namespace flexplan
