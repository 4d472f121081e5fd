#pragma once
// First-order optimality (KKT) check at a point x of an NlpProblem, independent of the solver
// that produced x: is x a stationary point of the problem restricted to its active constraints?
//
//   Derivatives: the problem's own ∇f (n) and ∂g/∂x (m x n) when providesGradients(), else
//   central finite differences (FiniteDifferenceGradients, nlp_tools.hpp) with the step
//   h_i = relative_step · max(1, |x_i|), one-sided second-order where a bound leaves no room.
//   Active set: each bound of x and each bound of a constraint row that x meets, i.e. whose gap
//   d (distance to the bound, < 0 when violated) satisfies d ≤ active_tolerance · ‖a‖₂ ·
//   max(1, |x|∞), a = the gradient of the row (e_i for a variable bound): the first-order step
//   to reach the bound is small against x, whatever the row's units. Violated rows are active.
//   Every active bound is written as c(x) ≤ 0 with outward gradient a: an upper bound a = ∇g_j
//   (e_i), a lower bound a = −∇g_j (−e_i); an equality (lo = hi) gives both columns.
//   Multipliers: λ = argmin_{λ ≥ 0} ‖∇f + Σ λ_k a_k‖₂ (non-negative least squares, nnls.hpp),
//   so that at a KKT point the projected gradient of the Lagrangian
//       p = ‖∇f + Σ λ_k a_k‖∞
//   vanishes; a point where descent stays possible along the active set keeps p > 0.
//   Residual: p / max(‖∇f(x_start)‖∞, ‖∇f(x)‖∞, kKktTinyScale), x_start = the problem's start
//   clipped to the bounds.
#include <limits>
#include <string>

#include <Eigen/Core>

#include "planning/nlp/nlp.hpp"

namespace flexplan {

/// Floor of the residual's scale: only a problem whose gradient vanishes at the start and at x
/// alike reaches it, and then p is judged absolutely.
inline constexpr double kKktTinyScale = 1e-300;

struct KktCheckOptions {
  double active_tolerance = 1e-4;  ///< see the active set above; finite, >= 0
  /// Finite-difference step relative to max(1, |x_i|), used when the problem has no gradients;
  /// 0: cbrt(ε) ≈ 6e-6, right for smooth functions computed to round-off.
  double relative_step = 0.0;
  int threads = 1;  ///< finite differences evaluated on this many threads (>= 1)
  /// Throws std::invalid_argument naming the field, the expected and the actual value.
  void validate() const;
};

struct KktReport {
  bool ok = false;             ///< false: derivatives at x could not be had (see message)
  double residual = std::numeric_limits<double>::quiet_NaN();  ///< p / scale
  double projected_gradient = std::numeric_limits<double>::quiet_NaN();  ///< p
  double scale = std::numeric_limits<double>::quiet_NaN();  ///< the residual's denominator
  int active = 0;              ///< active bound columns (an equality counts twice)
  Eigen::VectorXd multipliers; ///< λ ≥ 0, one per active column
  long evaluations = 0;        ///< model evaluations spent (perturbed points included)
  std::string message;         ///< what was found, or why there is no residual
};

/// The check at x (n values). Throws std::invalid_argument for bad options or a wrongly sized
/// x; an exception from problem.evaluate() propagates; a failed evaluation gives ok = false.
KktReport checkKkt(const NlpProblem& problem, const Eigen::VectorXd& x,
                   const KktCheckOptions& options = {});

}  // namespace flexplan
