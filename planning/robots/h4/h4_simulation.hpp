#pragma once
// Closed-loop simulation of the H4 under PD joint control (CVODES): the plant is the rigid model of
// a "real" robot (possibly with geometric errors), the controller uses the nominal model.
//   reference:  X_d(t), Ẋ_d(t) (4 each) → q_d = IK_nominal(X_d), q̇_d = J_nominal⁻¹ Ẋ_d
//   error:      usual      Δq̂ = q_d − q
//               redundant  Δq̂ = M⁺ e,  e = (q_d − q, θ_d − θ_real(q)),  M = [I₄; j(q_d, X_d)]
//   torque:     τ = kp Δq̂ + kd (q̇_d − q̇) + g_nominal(q_d)    (gravity compensation at the
//   set-point) plant:      q̈ = forward dynamics of the real model; X_real = FK_real(q)
//   (warm-started Newton).
// State y = (q, q̇) (8). Without geometric errors the loop has no static error; with errors the
// usual loop leaves X_real − X_d ≠ 0 at rest.
#include <functional>
#include <vector>

#include "dynamics/h4/h4.hpp"
#include "integrators/cvodes_integrator.hpp"

namespace flexplan {

struct H4PdGains {
  double kp = 2000.0;     ///< N m/rad (> 0)
  double kd = 25.0;       ///< N m s/rad (>= 0)
  void validate() const;  ///< throws std::invalid_argument naming the gain
};

/// X_d (4) and Ẋ_d (4) at t.
using H4Reference = std::function<void(double t, H4Vector& X, H4Vector& Xd)>;

struct H4ClosedLoop {
  IntegrationResult integration;
  Eigen::MatrixXd X_real, X_ref;  ///< 4 x K on the reached samples
  Eigen::MatrixXd tau;            ///< 4 x K, N m
};

/// Simulates from rest at the reference's start (the plant's joints: IK_real(X_d(0))) over the
/// sample times (ascending, from 0). A reference outside the nominal workspace is a failed status.
H4ClosedLoop simulateH4ClosedLoop(const H4Model& nominal, const H4Model& plant,
                                  const H4Reference& reference, bool redundant,
                                  const H4PdGains& gains, const std::vector<double>& times,
                                  const IntegratorOptions& options);

}  // namespace flexplan
