#pragma once
// Forward dynamics of a rigid serial chain integrated by CVODES: y = [q; q̇] (2n), driven by
// joint torques τ(t, q, q̇) (n), ẏ = [q̇; M(q)⁻¹(τ − c − g − f_smooth)] (dynamics/serial_chain).
// Used to replay computed torques (the cross-check that inverse and forward dynamics agree) and
// by any kind that simulates a serial chain under control.
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "dynamics/serial_chain/serial_chain.hpp"
#include "integrators/cvodes_integrator.hpp"

namespace flexplan {

/// τ (n) at time t and state (q, q̇) (n each).
using SerialTorqueFn = std::function<void(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                          const Eigen::Ref<const Eigen::VectorXd>& qd,
                                          Eigen::Ref<Eigen::VectorXd> tau)>;

/// Integrates from (q0, qd0) (n each) at t = 0 and returns y = [q; q̇] at the sample times
/// (states: 2n x samples). A failure is a status in the result, never a throw from CVODES.
IntegrationResult simulateSerialChain(const SerialChainModel& model, const SerialTorqueFn& torque,
                                      const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                                      const std::vector<double>& sample_times, const IntegratorOptions& options);

}  // namespace flexplan
