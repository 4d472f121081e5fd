#pragma once
// Integrals of sampled signals over time by the trapezoid rule, on the samples t_0 .. t_E where
// E is the last k with t_k <= end + 1e-12 (end = kInfinity: all samples), each one row usable as an
// objective (bounds -inf..inf) or with an upper bound:
//   EnergyTerm         ∫ τᵀτ dt        = Σ_k 0.5 (|τ_k|² + |τ_{k-1}|²)(t_k - t_{k-1})        smooth
//   AbsIntegralTerm    ∫ Σ_c |v_c| dt  = Σ_k 0.5 (a_k + a_{k-1})(t_k - t_{k-1}), a_k = Σ_c |v_kc|
//                      (e.g. the path length ∫ |v_C| dt of a mobile robot)
//   AbsolutePowerTerm  ∫ Σ_j |τ_j q̇_j| dt, the same rule on p_k = Σ_j |τ_kj q̇_kj| (absolute
//                      mechanical power: energy drawn when regeneration is not recovered)
// Kinks: |·| is not differentiable at 0 (a channel v_kc = 0, or a product τ_kj q̇_kj = 0, e.g.
// every sample at rest); there the Jacobian uses sign(0) = 0, a subgradient. A sample entering or
// leaving [0, end] as end moves is not differentiated (end is not a variable here).
#include <string>

#include <Eigen/Core>

#include "planning/terms/term.hpp"

namespace flexplan {

/// One row <name> = ∫ τᵀτ dt (trapezoid). Jacobian
///   Σ_k (τ_kᵀ ∂τ_k/∂x + τ_{k-1}ᵀ ∂τ_{k-1}/∂x)(t_k - t_{k-1}).
/// Its two scratch rows live on the stack up to n = 256 Jacobian columns (one allocation beyond).
class EnergyTerm {
 public:
  explicit EnergyTerm(const std::string& name = "energy", double upper = kInfinity);
  const TermRows& rows() const { return rows_; }
  int size() const { return 1; }
  /// tau: any channel count, Jacobians c x n with a Jacobian. end: last time included (s).
  void evaluate(const SampledSignal& tau, double end, TermOutput out) const;

 private:
  TermRows rows_;
};

/// One row <name> = ∫ Σ_c |v_c| dt (trapezoid). Jacobian Σ_k 0.5 (t_k - t_{k-1}) (g_k + g_{k-1}),
/// g_k = Σ_c sign(v_kc) ∂v_kc/∂x.
class AbsIntegralTerm {
 public:
  explicit AbsIntegralTerm(const std::string& name, double upper = kInfinity);
  const TermRows& rows() const { return rows_; }
  int size() const { return 1; }
  void evaluate(const SampledSignal& v, double end, TermOutput out) const;

 private:
  TermRows rows_;
};

/// One row <name> = ∫ Σ_j |τ_j q̇_j| dt (trapezoid). Jacobian as AbsIntegralTerm's with
/// g_k = Σ_j sign(τ_kj q̇_kj) (q̇_kj ∂τ_kj/∂x + τ_kj ∂q̇_kj/∂x).
class AbsolutePowerTerm {
 public:
  explicit AbsolutePowerTerm(const std::string& name = "absolute_energy", double upper = kInfinity);
  const TermRows& rows() const { return rows_; }
  int size() const { return 1; }
  /// tau and qd: the same channels and sample times (qd.times is not read).
  void evaluate(const SampledSignal& tau, const SampledSignal& qd, double end,
                TermOutput out) const;

 private:
  TermRows rows_;
};

}  // namespace flexplan
