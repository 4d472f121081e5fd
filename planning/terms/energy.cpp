#include "planning/terms/energy.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace flexplan {
namespace {

// Number of trapezoid intervals: k = 1.. while t_k <= end + 1e-12 (the problems' rule).
Eigen::Index intervals(std::span<const double> times, double end) {
  Eigen::Index k = 1;
  while (k < static_cast<Eigen::Index>(times.size()) &&
         times[static_cast<std::size_t>(k)] <= end + 1e-12)
    ++k;
  return k - 1;
}

double dt(std::span<const double> times, Eigen::Index k) {
  return times[static_cast<std::size_t>(k)] - times[static_cast<std::size_t>(k - 1)];
}

double signOf(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

// Two rows of n doubles: on the stack up to kStackColumns, on the heap beyond (one allocation,
// for problems wider than any planned one).
class RowPair {
 public:
  static constexpr Eigen::Index kStackColumns = 256;
  explicit RowPair(Eigen::Index n) : n_(n) {
    if (n > kStackColumns) heap_.resize(static_cast<std::size_t>(2 * n));
  }
  Eigen::Map<Eigen::RowVectorXd> row(int i) {
    double* base = heap_.empty() ? stack_ : heap_.data();
    return Eigen::Map<Eigen::RowVectorXd>(base + i * n_, n_);
  }

 private:
  Eigen::Index n_;
  alignas(64) double stack_[2 * kStackColumns];
  std::vector<double> heap_;
};

void energyGradient(const SampledSignal& tau, Eigen::Index count,
                    Eigen::Ref<Eigen::MatrixXd>& jacobian) {
  jacobian.setZero();
  if (count == 0) return;
  RowPair scratch(jacobian.cols());
  Eigen::Map<Eigen::RowVectorXd> previous = scratch.row(0), current = scratch.row(1);
  // τ_kᵀ ∂τ_k/∂x enters two intervals: computed once, kept for the next one.
  previous.noalias() = tau.values.col(0).transpose() * tau.jacobians.at(0);
  for (Eigen::Index k = 1; k <= count; ++k) {
    current.noalias() = tau.values.col(k).transpose() * tau.jacobians.at(k);
    const double h = dt(tau.times, k);
    for (Eigen::Index c = 0; c < jacobian.cols(); ++c)
      jacobian(0, c) += (current[c] + previous[c]) * h;
    previous = current;
  }
}

}  // namespace

// ---- EnergyTerm ---------------------------------------------------------------------------------

EnergyTerm::EnergyTerm(const std::string& name, double upper) {
  rows_.add(name, -kInfinity, upper);
}

void EnergyTerm::evaluate(const SampledSignal& tau, double end, TermOutput out) const {
  out.check("energy", 1);
  tau.check("energy", -1, out.withJacobian(), out.columns());
  const Eigen::Index count = intervals(tau.times, end);
  double sum = 0.0;
  for (Eigen::Index k = 1; k <= count; ++k) {
    sum += 0.5 * (tau.values.col(k).squaredNorm() + tau.values.col(k - 1).squaredNorm()) *
           dt(tau.times, k);
  }
  out.value()[0] = sum;
  if (out.withJacobian()) energyGradient(tau, count, out.jacobian());
}

// ---- AbsIntegralTerm ----------------------------------------------------------------------------

AbsIntegralTerm::AbsIntegralTerm(const std::string& name, double upper) {
  rows_.add(name, -kInfinity, upper);
}

void AbsIntegralTerm::evaluate(const SampledSignal& v, double end, TermOutput out) const {
  out.check("abs_integral", 1);
  v.check("abs_integral", -1, out.withJacobian(), out.columns());
  const Eigen::Index count = intervals(v.times, end);
  const auto magnitude = [&](Eigen::Index k) {
    double a = 0.0;
    for (Eigen::Index c = 0; c < v.channels(); ++c) a += std::abs(v.values(c, k));
    return a;
  };
  double sum = 0.0;
  for (Eigen::Index k = 1; k <= count; ++k)
    sum += 0.5 * (magnitude(k) + magnitude(k - 1)) * dt(v.times, k);
  out.value()[0] = sum;
  if (!out.withJacobian()) return;
  auto row = out.jacobian().row(0);
  row.setZero();
  for (Eigen::Index k = 1; k <= count; ++k) {
    const double half = 0.5 * dt(v.times, k);
    for (const Eigen::Index i : {k - 1, k}) {
      const MatrixView J = v.jacobians.at(i);
      for (Eigen::Index c = 0; c < v.channels(); ++c)
        row += (half * signOf(v.values(c, i))) * J.row(c);
    }
  }
}

// ---- AbsolutePowerTerm --------------------------------------------------------------------------

AbsolutePowerTerm::AbsolutePowerTerm(const std::string& name, double upper) {
  rows_.add(name, -kInfinity, upper);
}

void AbsolutePowerTerm::evaluate(const SampledSignal& tau, const SampledSignal& qd, double end,
                                 TermOutput out) const {
  out.check("absolute_power", 1);
  tau.check("absolute_power", -1, out.withJacobian(), out.columns());
  if (qd.samples() != tau.samples()) {
    throw std::invalid_argument("absolute_power: qd has " + std::to_string(qd.samples()) +
                                " samples, expected " + std::to_string(tau.samples()) + " (tau's)");
  }
  const MatrixView qd_values = qd.values;
  if (qd_values.rows() != tau.channels()) {
    throw std::invalid_argument("absolute_power: qd has " + std::to_string(qd_values.rows()) +
                                " channels, expected " + std::to_string(tau.channels()) +
                                " (tau's)");
  }
  if (out.withJacobian()) {
    const SampledSignal rates(tau.times, qd.values, qd.jacobians);
    rates.check("absolute_power (qd)", tau.channels(), true, out.columns());
  }
  const Eigen::Index count = intervals(tau.times, end);
  const auto power = [&](Eigen::Index k) {
    double p = 0.0;
    for (Eigen::Index j = 0; j < tau.channels(); ++j)
      p += std::abs(tau.values(j, k) * qd_values(j, k));
    return p;
  };
  double sum = 0.0;
  for (Eigen::Index k = 1; k <= count; ++k)
    sum += 0.5 * (power(k) + power(k - 1)) * dt(tau.times, k);
  out.value()[0] = sum;
  if (!out.withJacobian()) return;
  auto row = out.jacobian().row(0);
  row.setZero();
  for (Eigen::Index k = 1; k <= count; ++k) {
    const double half = 0.5 * dt(tau.times, k);
    for (const Eigen::Index i : {k - 1, k}) {
      const MatrixView dtau = tau.jacobians.at(i), dqd = qd.jacobians.at(i);
      for (Eigen::Index j = 0; j < tau.channels(); ++j) {
        const double t = tau.values(j, i), w = qd_values(j, i);
        const double s = half * signOf(t * w);
        row += (s * w) * dtau.row(j) + (s * t) * dqd.row(j);
      }
    }
  }
}

}  // namespace flexplan
