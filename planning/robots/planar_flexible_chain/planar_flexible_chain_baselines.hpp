#pragma once
// flexplan baselines for a planar flexible chain: what a practitioner would run instead of an
// optimized plan, each simulated with the problem's own model and integrator.
//   quintic      q(t) = q0 + (q_goal − q0) s(t/T), s = 10τ³ − 15τ⁴ + 6τ⁵, T = the problem's
//                motion duration (Σ segment durations), q_goal the goal posture of the plan
//                compared (or of the problem's start point)
//   <S>@<p>      the quintic convolved with input shaper S ∈ {ZV, ZVD, ZVDD, EI (V = 5 %)}
//                (input_shaper.hpp) designed on the lowest (query.modes = 2: the two lowest,
//                convolved) locked-joint natural frequencies at posture p ∈ {start, mid =
//                (q0 + q_goal)/2, goal}, damping ratio ζ = α/(2ω) + βω/2 of the Rayleigh
//                damping; its motion lasts T + the shaper's delay
//   <S>@equal    (query.equal_duration) S designed at the mid posture on a quintic of T − delay_S,
//                so that the shaped motion lasts the plan's T exactly (not ok when delay_S ≥ T)
//   <S>@min-time (query.min_time) S at the mid posture on the shortest quintic whose shaped
//                motion respects limits.q, qd, qdd, tau and, when given, limits.residual (on the
//                residual window): bisection on the quintic's duration to 1 ms, assuming the
//                limits hold for every longer duration once they hold (true of q̇, q̈; τ and the
//                residual nearly so)
//   <plan>       the plan of query.plan_x, its own trajectory whatever trajectory.form (the
//                quartic/quintic or the B-spline; a run folder's decision vector, of
//                the problem posed for spec.optimizer); its goal posture is also the quintic's
// Every motion is simulated to its own arrival T_m plus simulation.residual_window W (> 0), and
// reported as: peak tip deflection on [0, T_m], peak on the settling window [T_m, T_m + W]
// (m), T_m (s), peak |τ_j| (N m), and whether q, q̇, q̈ (sampled) and τ stay within limits.*.
//
// armRobustness re-simulates the plan of query.plan_x (its joint trajectory from the nominal
// problem, not re-planned) and, with query.baselines, the quintic and the four shapers designed
// at the mid posture of the nominal model, on every variant's model and integrator, each to its
// arrival + the nominal simulation.residual_window; frequency ratio = the lowest locked-joint
// frequency at the mid posture, variant / nominal.
#include "planning/spec/problem_spec.hpp"
#include "planning/kinds/baselines.hpp"
#include "planning/kinds/robustness.hpp"

namespace flexplan {

/// Throws std::invalid_argument for a bad query, a plan of the wrong size, or W = 0.
BaselineReport armBaselines(const ProblemSpec& spec, const BaselineQuery& query);

/// Throws std::invalid_argument for a bad query, a plan of the wrong size, no variants, or W = 0.
RobustnessReport armRobustness(const ProblemSpec& nominal, const std::vector<RobustnessVariant>& variants,
                               const RobustnessQuery& query);

}  // namespace flexplan
