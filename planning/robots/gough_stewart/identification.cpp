#include "planning/robots/gough_stewart/identification.hpp"

#include <fmt/format.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace flexplan {
namespace {

constexpr int kP = kGoughStewartIdentifiedParameters;

void requireFiniteSample(const GoughStewartMeasurement& s, std::size_t k) {
  const bool finite =
      s.pose.allFinite() && s.twist.allFinite() && s.twist_rate.allFinite() && s.forces.allFinite();
  if (!finite) {
    throw std::invalid_argument(fmt::format("identification: sample {} has a non-finite value", k));
  }
}

}  // namespace

void GoughStewartIdentificationOptions::validate() const {
  for (int j = 0; j < 6; ++j) {
    if (!std::isfinite(leg_weights(j)) || leg_weights(j) <= 0.0) {
      throw std::invalid_argument(
          fmt::format("weights[{}]: expected a finite weight > 0, got {}", j, leg_weights(j)));
    }
  }
}

Eigen::Matrix<double, 6, kP> goughStewartRegressorRows(const GoughStewartModel& model,
                                                  GoughStewartData& data,
                                                  const GoughStewartMeasurement& s) {
  evaluateKinematics(model, data, s.pose.head<3>(), goughStewartRotation(s.pose));
  evaluateRates(model, data, s.twist, s.twist_rate);
  GoughStewartRegressor regressor;
  baseRegressor(model, data, regressor);
  Eigen::Matrix<double, 6, kP> rows;
  rows << regressor.actuator_rigid, regressor.actuator_friction;
  return rows;
}

GoughStewartIdentification identifyGoughStewart(const GoughStewartModel& model,
                                      const std::vector<GoughStewartMeasurement>& samples,
                                      const GoughStewartIdentificationOptions& options) {
  options.validate();
  if (6 * samples.size() <= static_cast<std::size_t>(kP)) {
    throw std::invalid_argument(
        fmt::format("identification: expected at least 5 samples (more than {} force rows), got {}",
                    kP, samples.size()));
  }
  const auto rows = static_cast<Eigen::Index>(6 * samples.size());
  Eigen::MatrixXd a(rows, kP), w(rows, kP);
  Eigen::VectorXd b(rows), q(rows);
  GoughStewartData data(model);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    requireFiniteSample(samples[k], k);
    const auto r = static_cast<Eigen::Index>(6 * k);
    w.middleRows<6>(r) = goughStewartRegressorRows(model, data, samples[k]);
    q.segment<6>(r) = samples[k].forces;
    a.middleRows<6>(r) = options.leg_weights.asDiagonal() * w.middleRows<6>(r);
    b.segment<6>(r) = options.leg_weights.cwiseProduct(samples[k].forces);
  }
  // Scale columns to unit norm: the units differ by orders of magnitude.
  Eigen::VectorXd scale = a.colwise().norm().transpose();
  for (int i = 0; i < kP; ++i) scale(i) = scale(i) > 0.0 ? scale(i) : 1.0;
  const Eigen::MatrixXd as = a * scale.cwiseInverse().asDiagonal();
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(as, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();

  GoughStewartIdentification out;
  out.rows = rows;
  out.rank = static_cast<int>((sv.array() > sv(0) * 1e-12).count());
  out.condition_number =
      out.rank < kP ? std::numeric_limits<double>::infinity() : sv(0) / sv(kP - 1);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(as);
  const Eigen::VectorXd scaled = qr.solve(b);
  out.estimate = scaled.cwiseQuotient(scale);
  const Eigen::VectorXd residual = b - a * out.estimate;
  const double variance = residual.squaredNorm() / static_cast<double>(rows - kP);
  // Cov(p̂) = σ̂² (AᵀA)⁻¹ = σ̂² S⁻¹ V Σ⁻² Vᵀ S⁻¹ with S the column scales.
  out.std_dev.resize(kP);
  for (int i = 0; i < kP; ++i) {
    double sum = 0.0;
    for (int m = 0; m < kP; ++m) {
      const double s = sv(m) > sv(0) * 1e-12 ? sv(m) : 0.0;
      sum += s > 0.0 ? std::pow(svd.matrixV()(i, m) / s, 2)
                     : (svd.matrixV()(i, m) != 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
    }
    out.std_dev(i) = std::sqrt(variance * sum) / scale(i);
  }
  out.residual_rms = std::sqrt((q - w * out.estimate).squaredNorm() / static_cast<double>(rows));
  out.nominal.resize(kP);
  out.nominal << baseParameters(model), frictionParameters(model);
  for (const char* n : baseParameterNames()) out.names.emplace_back(n);
  for (const char* n : frictionParameterNames()) out.names.emplace_back(n);
  return out;
}

}  // namespace flexplan
