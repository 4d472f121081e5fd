#pragma once
// Gradient check: a problem's own derivatives (evaluate(x, true): ∇f ∈ R^n, ∂g/∂x ∈ R^(m x n))
// against central finite differences of its values, entry by entry.
//
// Numeric derivatives, per variable i (column of [∇f; ∂g/∂x]):
//   ladder h_r = 10^-(2+r) · max(1, |x_i|), r = 0..6 (1e-2 .. 1e-8), or the single step
//   relative_step · max(1, |x_i|) when relative_step > 0;
//   stencil per rung: central (F(x+h) − F(x−h)) / 2h when both bounds leave room h; otherwise the
//   second-order one-sided (−3F(x) + 4F(x+a) − F(x+2a)) / 2a, a = ±h towards the side with room
//   2h; a rung the box cannot hold is skipped, a variable with lo = hi is not differenced.
//   Step choice, per variable and output row j (the same perturbed points serve every row): with
//   d_r = d(D_r, D_{r+1}) the agreement of adjacent rungs, the rung r minimizing
//   (min(d_{r−1}, d_r), max(d_{r−1}, d_r)) lexicographically is kept (a missing neighbour counts
//   as inf): the best-agreeing adjacent pair, and of the two the one whose other neighbour agrees
//   better; ties keep the larger step. There truncation (large h) and rounding or integrator noise
//   (small h) are both small; with noise on one side and truncation on the other the good range
//   may be one rung wide. Per row, not only per variable, because one output may be exact
//   (polynomial extrema) where another carries integrator noise or a kink (a max over samples);
//   a per-variable choice lets the worst row pick the step of all. d(u, v) = |u − v| /
//   max(|u|, |v|, F) with F as below but S_b replaced by the median over the rungs of the largest
//   |estimate| in the row's block (0/0 counts as 0). Each perturbed point is evaluated once.
//
// Comparison, per entry (a analytic, n numeric) of row j in block b and column i:
//   e = |a − n| / max(|a|, |n|, F),   F = kGradientCheckFloor · max(S_b, V_b / max(1, |x_i|)),
//   S_b = the largest |a| or |n| over the whole block (all its rows, all differenced columns),
//   V_b = the largest |value| or finite |bound| of the block's rows at x (the objective: |f|).
//   Entries tiny against their block (S_b), or whose effect over a unit (relative) change of x_i
//   is tiny against the outputs themselves (V_b), are judged by an absolute error against that
//   scale: round-off or integrator noise on an entry that is zero does not explode, and a block
//   of exact zeros (q̇_min of a rest-to-rest motion) does not fail on noise. NaN or inf: e = inf.
// Blocks: the objective, then the constraints grouped by name prefix (constraintGroup()).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "planning/nlp/nlp.hpp"

namespace flexplan {

/// Floor of the relative error, as a fraction of the block's scales S_b, V_b (see above).
inline constexpr double kGradientCheckFloor = 1e-3;

struct GradientCheckOptions {
  double tolerance = 1e-5;     ///< largest relative error e that passes (finite, > 0)
  double relative_step = 0.0;  ///< 0: step chosen per variable from the ladder; > 0: this one
  int threads = 1;             ///< evaluate the perturbed points on this many threads (>= 1)
  /// Throws std::invalid_argument naming the field, expected and actual value.
  void validate() const;
};

/// One compared entry of [∇f; ∂g/∂x].
struct GradientEntry {
  int row = -1;          ///< -1: the objective; else the constraint index
  int column = -1;       ///< variable index; -1 when nothing was compared
  std::string output;    ///< "objective" or the constraint's name
  std::string variable;  ///< the variable's name
  double analytic = 0.0;
  double numeric = 0.0;
  double relative_error = 0.0;  ///< e above
  double step = 0.0;            ///< h the numeric value was taken with
  /// d of the numeric value against its better-agreeing ladder neighbour: its own relative
  /// uncertainty (0 with a single rung). An error near it is finite-difference noise, not a wrong
  /// gradient.
  double agreement = 0.0;
};

/// The worst entry of one output block.
struct GradientBlockReport {
  std::string name;          ///< "objective" or the constraint group, e.g. "tau_peak"
  int outputs = 0;           ///< rows in the block
  double scale = 0.0;        ///< S_b
  double value_scale = 0.0;  ///< V_b
  GradientEntry worst;
  bool passed = true;
};

/// How variable i was differenced.
struct VariableStep {
  enum class Stencil { Central, Forward, Backward, None };
  std::string variable;
  Stencil stencil = Stencil::None;  ///< of the rung kept by most rows
  double step = 0.0;                ///< h (absolute) kept by most rows; 0 with Stencil::None
  double agreement = 0.0;           ///< median over the rows of the kept values' agreement d
  std::string note;                 ///< why not differenced, or which rungs failed
};

struct GradientCheckReport {
  std::string problem;  ///< problem.name()
  Eigen::VectorXd x;    ///< n
  double tolerance = 0.0;
  std::string error;                        ///< the evaluation at x failed (nothing compared)
  std::vector<VariableStep> steps;          ///< n
  std::vector<GradientBlockReport> blocks;  ///< objective first, then constraint groups
  GradientEntry worst;                      ///< worst over all blocks
  Eigen::VectorXd analytic_gradient, numeric_gradient;  ///< n
  Eigen::MatrixXd analytic_jacobian,
      numeric_jacobian;  ///< m x n (numeric: 0 in undifferenced columns)
  long evaluations = 0;  ///< evaluate() calls made by the check
  /// Every compared entry within tolerance, the evaluation at x succeeded and every variable not
  /// fixed by its bounds could be differenced (a failed perturbed evaluation fails the check).
  bool passed = false;
};

/// Compares the problem's ∇f and ∂g/∂x at x (n, inside the bounds) with finite differences.
/// Throws std::invalid_argument when the problem provides no gradients (providesGradients() is
/// false), x has the wrong size or lies outside the bounds, or the options are invalid;
/// std::logic_error for wrongly sized evaluation results. A failed evaluation at x is reported
/// (report.error), not thrown.
GradientCheckReport checkGradients(const NlpProblem& problem, const Eigen::VectorXd& x,
                                   const GradientCheckOptions& options = {});

/// The group a constraint name belongs to: the name without an "@..." suffix, then without a
/// trailing index ("[3]", digits) and the separators before it ("_", ".", "-"):
/// "q_max1" → "q_max", "tau_peak3" → "tau_peak", "epigraph@120" → "epigraph", "clearance[2]" →
/// "clearance", "reach_margin" → "reach_margin". A name that would become empty is kept.
std::string constraintGroup(const std::string& name);

/// `count` points, reproducible for a seed: x = s + spread · (u − s), with u uniform in the box
/// [lo, hi] and s the start point clamped into it (infinite sides replaced by s ∓ max(1, |s|)).
/// spread ∈ (0, 1]: 1 = uniform in the box, small = near the start (likelier feasible).
/// Every point lies inside the bounds. Throws std::invalid_argument for count < 0 or a spread
/// outside (0, 1].
std::vector<Eigen::VectorXd> randomPointsInBounds(const NlpProblem& problem, int count,
                                                  unsigned long seed, double spread = 0.5);

/// The report as a table: steps per variable, the worst entry per block, the verdict, and a note
/// when the finite differences' own agreement is worse than the tolerance. Simulated problems:
/// check at tight integrator tolerances; at loose ones an adaptive integrator's step decisions
/// dominate the differences, and at tiny steps they measure the derivative of a frozen step
/// sequence (two neighbouring steps may then agree on a wrong slope).
std::string formatGradientReport(const GradientCheckReport& report);

const char* toString(VariableStep::Stencil stencil);

}  // namespace flexplan
