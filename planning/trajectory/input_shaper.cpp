#include "planning/trajectory/input_shaper.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

// An impulse train from its half-period count pattern: t_i = i T_d / 2, A_i ∝ weights_i K^i.
InputShaper halfPeriodTrain(const std::vector<double>& weights, double frequency_hz, double zeta) {
  const double root = std::sqrt(1.0 - zeta * zeta);
  const double half_period = 0.5 / (frequency_hz * root);
  const double K = std::exp(-zeta * std::numbers::pi / root);
  InputShaper s;
  double sum = 0.0, Ki = 1.0;
  for (std::size_t i = 0; i < weights.size(); ++i, Ki *= K) {
    s.times.push_back(static_cast<double>(i) * half_period);
    s.amplitudes.push_back(weights[i] * Ki);
    sum += s.amplitudes.back();
  }
  for (double& a : s.amplitudes) a /= sum;
  return s;
}

}  // namespace

std::string toString(ShaperType type) {
  switch (type) {
    case ShaperType::ZV:
      return "ZV";
    case ShaperType::ZVD:
      return "ZVD";
    case ShaperType::ZVDD:
      return "ZVDD";
    case ShaperType::EI:
      return "EI";
  }
  return "?";
}

InputShaper designShaper(ShaperType type, double frequency_hz, double damping_ratio,
                         double tolerance) {
  if (!(frequency_hz > 0.0) || !std::isfinite(frequency_hz)) {
    throw std::invalid_argument("input shaper: expected a frequency > 0 Hz, got " +
                                std::to_string(frequency_hz));
  }
  if (!(damping_ratio >= 0.0 && damping_ratio < 1.0)) {
    throw std::invalid_argument("input shaper: expected a damping ratio in [0, 1), got " +
                                std::to_string(damping_ratio));
  }
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    throw std::invalid_argument("input shaper: expected an EI tolerance in (0, 1), got " +
                                std::to_string(tolerance));
  }
  switch (type) {
    case ShaperType::ZV:
      return halfPeriodTrain({1, 1}, frequency_hz, damping_ratio);
    case ShaperType::ZVD:
      return halfPeriodTrain({1, 2, 1}, frequency_hz, damping_ratio);
    case ShaperType::ZVDD:
      return halfPeriodTrain({1, 3, 3, 1}, frequency_hz, damping_ratio);
    case ShaperType::EI:
      return halfPeriodTrain({(1 + tolerance) / 4, (1 - tolerance) / 2, (1 + tolerance) / 4},
                             frequency_hz, damping_ratio);
  }
  throw std::invalid_argument("input shaper: unknown type");
}

InputShaper convolve(const InputShaper& a, const InputShaper& b) {
  std::vector<std::pair<double, double>> impulses;
  for (std::size_t i = 0; i < a.times.size(); ++i) {
    for (std::size_t j = 0; j < b.times.size(); ++j) {
      impulses.emplace_back(a.times[i] + b.times[j], a.amplitudes[i] * b.amplitudes[j]);
    }
  }
  std::sort(impulses.begin(), impulses.end());
  InputShaper out;
  for (const auto& [t, amplitude] : impulses) {
    if (!out.times.empty() && std::abs(t - out.times.back()) <= 1e-12 * std::max(1.0, t)) {
      out.amplitudes.back() += amplitude;
    } else {
      out.times.push_back(t);
      out.amplitudes.push_back(amplitude);
    }
  }
  return out;
}

double residualVibrationRatio(const InputShaper& shaper, double frequency_hz,
                              double damping_ratio) {
  const double omega = 2.0 * std::numbers::pi * frequency_hz;
  const double omega_d = omega * std::sqrt(1.0 - damping_ratio * damping_ratio);
  std::complex<double> sum = 0.0;
  for (std::size_t i = 0; i < shaper.times.size(); ++i) {
    const double t = shaper.times[i];
    sum +=
        shaper.amplitudes[i] * std::exp(damping_ratio * omega * t) * std::polar(1.0, omega_d * t);
  }
  return std::exp(-damping_ratio * omega * shaper.duration()) * std::abs(sum);
}

ShapedMotion::ShapedMotion(InputShaper shaper, const MotionSampler& base, int joints)
    : shaper_(std::move(shaper)), base_(base), q_(joints), qd_(joints), qdd_(joints) {
  if (shaper_.times.empty() || shaper_.times.size() != shaper_.amplitudes.size()) {
    throw std::invalid_argument(
        "shaped motion: expected a shaper with matching, non-empty times and amplitudes");
  }
}

void ShapedMotion::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                            Eigen::Ref<Eigen::VectorXd> qdd) const {
  q.setZero();
  qd.setZero();
  qdd.setZero();
  for (std::size_t i = 0; i < shaper_.times.size(); ++i) {
    base_(std::max(t - shaper_.times[i], 0.0), q_, qd_, qdd_);
    const double a = shaper_.amplitudes[i];
    q += a * q_;
    // Before its impulse a copy rests at the start: it adds position only.
    if (t >= shaper_.times[i]) {
      qd += a * qd_;
      qdd += a * qdd_;
    }
  }
}

}  // namespace flexplan
