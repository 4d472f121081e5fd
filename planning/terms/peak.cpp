#include "planning/terms/peak.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace flexplan {
namespace {

void checkSampleIndices(const char* who, std::span<const Eigen::Index> samples, Eigen::Index count) {
  for (const Eigen::Index k : samples) {
    if (k < 0 || k >= count) {
      throw std::invalid_argument(std::string(who) + ": sample index " + std::to_string(k) +
                                  " outside 0.." + std::to_string(count - 1));
    }
  }
}

void checkScalar(const char* who, const char* what, double value, bool positive) {
  if (!(positive ? value > 0.0 : value >= 0.0)) {
    throw std::invalid_argument(std::string(who) + ": " + what + " must be " +
                                (positive ? "> 0" : ">= 0") + ", got " + std::to_string(value));
  }
}

// dst = alpha v_kᵀ ∂v_k/∂x (or +=), written as the arm problem writes it. Two channels go through
// fixed-size types: Eigen then picks the coefficient-based product it uses for the arm's
// Vector2d x Matrix2Xd, whose rounding differs from the general (gemv) product when alpha is not
// a power of two.
template <class Dst>
void normSlope(double alpha, const MatrixView& values, Eigen::Index k, const MatrixView& J,
               Dst&& dst, bool accumulate) {
  if (values.rows() == 2) {
    const Eigen::Vector2d d = values.col(k);
    const Eigen::Map<const Eigen::Matrix2Xd, 0, Eigen::OuterStride<>> J2(
        J.data(), 2, J.cols(), Eigen::OuterStride<>(J.outerStride()));
    if (accumulate) {
      dst.noalias() += alpha * d.transpose() * J2;
    } else {
      dst.noalias() = alpha * d.transpose() * J2;
    }
    return;
  }
  if (accumulate) {
    dst.noalias() += alpha * values.col(k).transpose() * J;
  } else {
    dst.noalias() = alpha * values.col(k).transpose() * J;
  }
}

// The first k in grid order with the largest |v_kc|; grid not empty.
Eigen::Index peakAbsSample(const MatrixView& values, int c, std::span<const Eigen::Index> grid) {
  Eigen::Index peak = grid.front();
  for (const Eigen::Index k : grid) {
    if (std::abs(values(c, k)) > std::abs(values(c, peak))) peak = k;
  }
  return peak;
}

// The first k in window order with the largest ||v_k||, or -1 for an empty window.
Eigen::Index peakNormSample(const MatrixView& values, std::span<const Eigen::Index> window) {
  if (window.empty()) return -1;
  Eigen::Index at = window.front();
  double d = values.col(at).norm();
  for (const Eigen::Index k : window) {
    const double norm = values.col(k).norm();
    if (norm > d) {
      at = k;
      d = norm;
    }
  }
  return at;
}

}  // namespace

// ---- PeakAbsTerm --------------------------------------------------------------------------------

PeakAbsTerm::PeakAbsTerm(const std::string& name, std::vector<double> bounds) {
  for (std::size_t c = 0; c < bounds.size(); ++c) {
    if (std::isnan(bounds[c]))
      throw std::invalid_argument("peak: bound " + std::to_string(c + 1) + " is NaN");
    rows_.add(name + std::to_string(c + 1), -kInfinity, bounds[c]);
  }
}

void PeakAbsTerm::evaluate(const SampledSignal& v, std::span<const Eigen::Index> grid,
                           TermOutput out) const {
  out.check("peak", size());
  v.check("peak", size(), out.withJacobian(), out.columns());
  checkSampleIndices("peak", grid, v.samples());
  const MatrixView& values = v.values;
  for (int c = 0; c < size(); ++c) {
    if (grid.empty()) {
      out.value()[c] = 0.0;
      if (out.withJacobian()) out.jacobian().row(c).setZero();
      continue;
    }
    const Eigen::Index peak = peakAbsSample(values, c, grid);
    out.value()[c] = std::abs(values(c, peak));
    if (!out.withJacobian()) continue;
    const double sign = values(c, peak) >= 0.0 ? 1.0 : -1.0;
    out.jacobian().row(c) = sign * v.jacobians.at(peak).row(c);
  }
}

void PeakAbsTerm::jacobianSamples(const SampledSignal& v, std::span<const Eigen::Index> grid,
                                  std::vector<Eigen::Index>& samples) const {
  v.check("peak", size(), false, -1);
  checkSampleIndices("peak", grid, v.samples());
  if (grid.empty()) return;
  for (int c = 0; c < size(); ++c) samples.push_back(peakAbsSample(v.values, c, grid));
}

// ---- SampleBoundsTerm ---------------------------------------------------------------------------

SampleBoundsTerm::SampleBoundsTerm(const std::string& name, std::vector<double> bounds,
                                   std::vector<Eigen::Index> samples, std::span<const double> times)
    : channels_(static_cast<int>(bounds.size())), samples_(std::move(samples)) {
  checkSampleIndices("sample_bounds", samples_, static_cast<Eigen::Index>(times.size()));
  for (std::size_t c = 0; c < bounds.size(); ++c)
    checkScalar("sample_bounds", "bound", bounds[c], false);
  for (const Eigen::Index k : samples_) {
    for (std::size_t c = 0; c < bounds.size(); ++c) {
      rows_.add(sampleRowName(name + std::to_string(c + 1), times[static_cast<std::size_t>(k)]),
                -bounds[c], bounds[c]);
    }
  }
}

void SampleBoundsTerm::evaluate(const SampledSignal& v, TermOutput out) const {
  out.check("sample_bounds", size());
  v.check("sample_bounds", channels_, out.withJacobian(), out.columns());
  checkSampleIndices("sample_bounds", samples_, v.samples());
  int r = 0;
  for (const Eigen::Index k : samples_) {
    for (int c = 0; c < channels_; ++c, ++r) {
      out.value()[r] = v.values(c, k);
      if (out.withJacobian()) out.jacobian().row(r) = v.jacobians.at(k).row(c);
    }
  }
}

// ---- NormPeakTerm -------------------------------------------------------------------------------

NormPeakTerm::NormPeakTerm(const std::string& name, double upper) {
  rows_.add(name, -kInfinity, upper);
}

void NormPeakTerm::evaluate(const SampledSignal& v, std::span<const Eigen::Index> window,
                            TermOutput out) const {
  out.check("norm_peak", 1);
  v.check("norm_peak", -1, out.withJacobian(), out.columns());
  checkSampleIndices("norm_peak", window, v.samples());
  double peak = 0.0;
  for (const Eigen::Index k : window) peak = std::max(peak, v.values.col(k).norm());
  out.value()[0] = peak;
  if (!out.withJacobian()) return;
  out.jacobian().setZero();
  const Eigen::Index at = peakNormSample(v.values, window);
  if (at < 0) return;
  const double d = v.values.col(at).norm();
  if (!(d > 0.0)) return;
  normSlope(2.0, v.values, at, v.jacobians.at(at), out.jacobian().row(0), false);
  out.jacobian().row(0) /= 2.0 * d;
}

Eigen::Index NormPeakTerm::jacobianSample(const SampledSignal& v,
                                          std::span<const Eigen::Index> window) const {
  v.check("norm_peak", -1, false, -1);
  checkSampleIndices("norm_peak", window, v.samples());
  const Eigen::Index at = peakNormSample(v.values, window);
  return at >= 0 && v.values.col(at).norm() > 0.0 ? at : -1;
}

// ---- NormRmsTerm --------------------------------------------------------------------------------

NormRmsTerm::NormRmsTerm(const std::string& name, double upper) {
  rows_.add(name, -kInfinity, upper);
}

void NormRmsTerm::evaluate(const SampledSignal& v, std::span<const Eigen::Index> window,
                           TermOutput out) const {
  out.check("norm_rms", 1);
  v.check("norm_rms", -1, out.withJacobian(), out.columns());
  checkSampleIndices("norm_rms", window, v.samples());
  double sum_sq = 0.0;
  int count = 0;
  for (const Eigen::Index k : window) {
    sum_sq += std::pow(v.values.col(k).norm(), 2);
    ++count;
  }
  const double value = count > 0 ? std::sqrt(sum_sq / count) : 0.0;
  out.value()[0] = value;
  if (!out.withJacobian()) return;
  out.jacobian().setZero();
  if (window.empty() || !(value > 0.0)) return;
  for (const Eigen::Index k : window)
    normSlope(2.0, v.values, k, v.jacobians.at(k), out.jacobian().row(0), true);
  out.jacobian().row(0) /= 2.0 * static_cast<double>(window.size()) * value;
}

// ---- NormEpigraphTerm ---------------------------------------------------------------------------

NormEpigraphTerm::NormEpigraphTerm(const std::string& name, std::vector<Eigen::Index> samples,
                                   std::span<const double> times, double scale, int s_column)
    : samples_(std::move(samples)), scale_(scale), s_column_(s_column) {
  checkSampleIndices("norm_epigraph", samples_, static_cast<Eigen::Index>(times.size()));
  checkScalar("norm_epigraph", "scale", scale, true);
  if (s_column < 0)
    throw std::invalid_argument("norm_epigraph: s_column must be >= 0, got " +
                                std::to_string(s_column));
  for (const Eigen::Index k : samples_)
    rows_.add(sampleRowName(name, times[static_cast<std::size_t>(k)]), -kInfinity, 0.0);
}

void NormEpigraphTerm::evaluate(const SampledSignal& v, double s, TermOutput out) const {
  out.check("norm_epigraph", size());
  const Eigen::Index nv = v.check("norm_epigraph", -1, out.withJacobian(), -1);
  checkSampleIndices("norm_epigraph", samples_, v.samples());
  if (out.withJacobian() && (nv > out.columns() || s_column_ >= out.columns())) {
    throw std::invalid_argument("norm_epigraph: Jacobian block has " +
                                std::to_string(out.columns()) + " columns, expected at least " +
                                std::to_string(std::max<Eigen::Index>(nv, s_column_ + 1)) +
                                " (signal Jacobians' columns and s_column)");
  }
  const double slope_factor = 2.0 * scale_;
  int r = 0;
  for (const Eigen::Index k : samples_) {
    out.value()[r] = scale_ * (v.values.col(k).squaredNorm() - s * s);
    if (out.withJacobian()) {
      auto row = out.jacobian().row(r);
      normSlope(slope_factor, v.values, k, v.jacobians.at(k), row.head(nv), false);
      row.tail(out.columns() - nv).setZero();
      // s does not move v: within the signal's columns its entry is added, beyond them it is set.
      if (s_column_ < nv) {
        row[s_column_] += -2.0 * scale_ * s;
      } else {
        row[s_column_] = -2.0 * scale_ * s;
      }
    }
    ++r;
  }
}

}  // namespace flexplan
