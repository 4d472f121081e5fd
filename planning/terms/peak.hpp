#pragma once
// Peaks of a sampled signal v (c channels x K samples, SampledSignal) and their smooth
// ("epigraph") forms for gradient solvers. Sample sets are lists of sample indices (0..K-1), e.g.
// constraintGrid() or samplesInWindow() (term.hpp).
//
//   PeakAbsTerm        per channel c: max_{k in grid} |v_kc| <= b_c            (1 row per channel)
//   SampleBoundsTerm   -b_c <= v_kc <= b_c at every k of a fixed sample set   (1 row per k and c)
//   NormPeakTerm       max_{k in window} ||v_k||  (e.g. the tip deflection)    (1 row, objective)
//   NormRmsTerm        sqrt(mean_{k in window} ||v_k||^2)                      (1 row, objective)
//   NormEpigraphTerm   (||v_k||^2 - s^2) * scale <= 0 at every k of a fixed set, s = x[s_column]
// At any x the smallest s feasible for NormEpigraphTerm is NormPeakTerm's value on the same
// samples, and SampleBoundsTerm holds iff PeakAbsTerm does: the forms have the same optimum.
//
// Non-smooth spots: a max over samples where the argmax switches (the Jacobian is taken at the
// first argmax, a one-sided derivative), |v| at v = 0 (sign taken as +1), ||v|| at v = 0 (zero
// gradient), and the RMS at all-zero samples (zero gradient).
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/terms/term.hpp"

namespace flexplan {

/// Rows <name><c+1> = max_{k in grid} |v_kc| (bounds -inf .. bounds[c]); one per channel.
/// Jacobian: sign(v_k*c) ∂v_k*c/∂x at the first k* in grid order with the largest |v_kc|
/// (sign +1 at v = 0). An empty grid gives 0 with a zero Jacobian.
class PeakAbsTerm {
 public:
  /// bounds: one per channel (+inf for none). name e.g. "tau_peak" gives tau_peak1, tau_peak2, ...
  PeakAbsTerm(const std::string& name, std::vector<double> bounds);
  const TermRows& rows() const { return rows_; }
  int size() const { return rows_.size(); }
  /// v: size() channels, Jacobians c x n (n = out.columns()) with a Jacobian; grid indices < K.
  void evaluate(const SampledSignal& v, std::span<const Eigen::Index> grid, TermOutput out) const;
  /// Appends to `samples` the k* of every channel: the only samples whose Jacobians evaluate()
  /// reads at these values (v.jacobians is not used). Nothing for an empty grid.
  void jacobianSamples(const SampledSignal& v, std::span<const Eigen::Index> grid,
                       std::vector<Eigen::Index>& samples) const;

 private:
  TermRows rows_;
};

/// Rows <name><c+1>@<t_k> = v_kc (bounds -bounds[c] .. bounds[c]) for every k of `samples`, sample
/// -major (k, then c), with t_k = times[k] printed as %.4g. Jacobian rows: ∂v_kc/∂x. Smooth.
class SampleBoundsTerm {
 public:
  /// bounds: one per channel, >= 0; samples index `times` (the fixed sample grid).
  SampleBoundsTerm(const std::string& name, std::vector<double> bounds,
                   std::vector<Eigen::Index> samples, std::span<const double> times);
  const TermRows& rows() const { return rows_; }
  int size() const { return rows_.size(); }
  const std::vector<Eigen::Index>& samples() const { return samples_; }
  /// v: bounds.size() channels, more than max(samples) samples.
  void evaluate(const SampledSignal& v, TermOutput out) const;

 private:
  int channels_ = 0;
  std::vector<Eigen::Index> samples_;
  TermRows rows_;
};

/// One row <name> = max(0, max_{k in window} ||v_k||) (bounds -inf .. upper). Jacobian at the first
/// argmax k*: v_k*ᵀ ∂v_k*/∂x / ||v_k*|| (computed as (2 v_k*ᵀ ∂v_k*/∂x) / (2 ||v_k*||)), zero when
/// the window is empty or the peak is 0.
class NormPeakTerm {
 public:
  explicit NormPeakTerm(const std::string& name, double upper = kInfinity);
  const TermRows& rows() const { return rows_; }
  int size() const { return 1; }
  void evaluate(const SampledSignal& v, std::span<const Eigen::Index> window, TermOutput out) const;
  /// k*, the only sample whose Jacobian evaluate() reads at these values, or -1 when it reads
  /// none (empty window, zero peak). v.jacobians is not used.
  Eigen::Index jacobianSample(const SampledSignal& v, std::span<const Eigen::Index> window) const;

 private:
  TermRows rows_;
};

/// One row <name> = sqrt(Σ_{k in window} ||v_k||² / W), W = window size (0 for an empty window),
/// bounds -inf .. upper. Jacobian Σ_k 2 v_kᵀ ∂v_k/∂x / (2 W value), zero when the value is 0.
class NormRmsTerm {
 public:
  explicit NormRmsTerm(const std::string& name, double upper = kInfinity);
  const TermRows& rows() const { return rows_; }
  int size() const { return 1; }
  void evaluate(const SampledSignal& v, std::span<const Eigen::Index> window, TermOutput out) const;

 private:
  TermRows rows_;
};

/// Rows <name>@<t_k> = scale (||v_k||² - s²) <= 0 (bounds -inf .. 0) for every k of `samples`,
/// where s is the decision variable x[s_column] bounding the peak. With scale = 1 / (2 s_0) a row
/// is about ||v_k|| - s near ||v_k|| = s = s_0, in the units of v. Jacobian:
///   ∂row/∂x = 2 scale v_kᵀ ∂v_k/∂x   on the signal Jacobians' n_v columns,
///   ∂row/∂s = -2 scale s             at column s_column.
/// The signal Jacobians may have fewer columns than the output (n_v <= n): they cover x's first
/// n_v columns, the others do not move v (the arm puts s after its sensitivity columns).
class NormEpigraphTerm {
 public:
  /// scale > 0, s_column >= 0; samples index `times`.
  NormEpigraphTerm(const std::string& name, std::vector<Eigen::Index> samples,
                   std::span<const double> times, double scale, int s_column);
  const TermRows& rows() const { return rows_; }
  int size() const { return rows_.size(); }
  double scale() const { return scale_; }
  int sColumn() const { return s_column_; }
  const std::vector<Eigen::Index>& samples() const { return samples_; }
  /// s = x[s_column]; with a Jacobian, s_column < out.columns().
  void evaluate(const SampledSignal& v, double s, TermOutput out) const;

 private:
  std::vector<Eigen::Index> samples_;
  double scale_ = 1.0;
  int s_column_ = 0;
  TermRows rows_;
};

}  // namespace flexplan
