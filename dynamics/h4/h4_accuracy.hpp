#pragma once
// Static accuracy of the H4 under joint control, with and without the redundant θ sensor.
//
// A "real" robot differs from the nominal model (the controller's) by geometric errors: arm lengths
// l_i + δl_i, forearm lengths L_i + δL_i, motor radii (P_i moved by δρ_i along its horizontal
// direction from the base centre) and the nacelle half spacing d + δd. The controller knows only
// the nominal model: for a set-point X_d (4: m, m, m, rad) it computes q_d = IK_nominal(X_d) and
// j = row θ of J_nominal(q_d, X_d) (no forward kinematics).
//
// Steady state of PD joint control with gravity compensation (the static solution the PD loop
// settles to; no simulation):
//   usual:      the measured joint error vanishes:          q = q_d
//   redundant:  the corrected error Δq̂ = M⁺e vanishes, e = (q_d − q, θ_d − θ_real(q)),
//               i.e. Mᵀe = (q_d − q) + jᵀ(θ_d − θ_real(q)) = 0 (4 equations, Newton).
// Quantisation: joint encoders and the gripper encoder count `counts_per_rev` per revolution;
// the gripper encoder reads r = gear θ, so θ is read in steps 2π/(counts · gear). The settled joint
// sits at the centre of the count cell of the continuous solution (the loop cannot tell it apart).
// Errors reported: X_real − X_d with X_real = FK_real(q) (4: m, m, m, rad).
#include <array>
#include <random>
#include <utility>
#include <vector>

#include "dynamics/h4/h4.hpp"

namespace flexplan {

struct H4GeometricErrors {
  std::array<double, 4> arm{}, forearm{}, radius{};  ///< δl_i, δL_i, δρ_i (m)
  double spacing = 0.0;                              ///< δd (m)
};

/// Uniform ranges [lo, hi] (m) the errors are drawn from.
struct H4ErrorRanges {
  std::pair<double, double> arm{-3e-3, 1e-3}, forearm{-0.4e-3, 0.6e-3}, radius{-0.5e-3, 0.5e-3},
      spacing{-0.1e-3, 0.1e-3};
  void validate() const;  ///< lo <= hi, finite; throws std::invalid_argument naming the range
};

struct H4Encoders {
  double counts_per_rev = 4e4;  ///< joint and gripper encoders (0 = no quantisation)
  double gear = 4.0;            ///< r = gear · θ (> 0)
  void validate() const;
  double jointStep() const;  ///< rad, 0 when not quantised
  double thetaStep() const;  ///< rad of θ
};

/// The real robot's parameters: nominal + errors.
H4Params perturbedParams(const H4Params& nominal, const H4GeometricErrors& errors);
/// One draw of every error from `ranges`.
H4GeometricErrors drawErrors(const H4ErrorRanges& ranges, std::mt19937_64& rng);

/// Rounds x to the centre of its cell of width `step` (step 0: x).
double quantise(double x, double step);

struct H4SteadyState {
  H4Status status = H4Status::Ok;
  H4Vector q = H4Vector::Zero();      ///< rad, the settled joints
  H4Vector error = H4Vector::Zero();  ///< X_real − X_d (m, m, m, rad)
  double j_norm2 = 0.0;               ///< ‖j‖² at the set-point (rad²/rad²)
};

/// The steady state at set-point X_d (4) of the real robot `real` controlled with `nominal`.
H4SteadyState steadyState(const H4Model& nominal, const H4Model& real, const H4Vector& X_d,
                          bool redundant, const H4Encoders& encoders);

}  // namespace flexplan
