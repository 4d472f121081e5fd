#pragma once
// Identification of the Gough–Stewart hexapod's 10 base and 14 friction parameters from measured
// actuator forces along a trajectory, by weighted least squares on the parameter-linear model
//   Q_a(t_k) = [Jᵀ H  Jᵀ F](t_k) p,   p = (p_rb (10), p_f (14)) (24),
// one 6-row block per sample k (N samples, 6N rows). Leg j's rows are weighted by w_j (typically
// 1/σ_j, σ_j the force noise of leg j, N): the estimate minimizes Σ_k Σ_j w_j² (Q_kj − W_kj p)².
// With A = diag(w) W (6N x 24) and the weighted residual r, σ̂² = ‖r‖² / (6N − 24) and
// Cov(p̂) = σ̂² (AᵀA)⁻¹, the standard deviations are the square roots of its diagonal (the
// parameters' units: kg m², kg m, kg for p_rb; N, N s/m, N m for p_f). The condition number is
// σ_max/σ_min of A with each column scaled to unit norm (invariant to the parameters' units);
// +inf when a parameter is not excited at all.
//
// The geometry (and the smoothing of the dry-friction sign) comes from the model; its masses and
// friction values are only reported as the nominal values to compare with.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "dynamics/gough_stewart/gough_stewart.hpp"

namespace flexplan {

inline constexpr int kGoughStewartIdentifiedParameters =
    kGoughStewartBaseParameters + kGoughStewartFrictionParameters;  // 24

/// One sample: pose (x, y, z, a, b, c) with R = Rz(a) Ry(b) Rx(c), twist (v_E, ω_E) and twist
/// rate (base frame), and the measured actuator forces (6, N).
struct GoughStewartMeasurement {
  Vector6d pose = Vector6d::Zero(), twist = Vector6d::Zero(), twist_rate = Vector6d::Zero();
  Vector6d forces = Vector6d::Zero();
};

struct GoughStewartIdentificationOptions {
  Vector6d leg_weights = Vector6d::Ones();  ///< w_j (> 0, finite), 1/N
  void validate() const;                    ///< throws std::invalid_argument naming the entry
};

struct GoughStewartIdentification {
  Eigen::VectorXd estimate;        ///< p̂ (24)
  Eigen::VectorXd std_dev;         ///< (24); +inf for unexcited parameters
  Eigen::VectorXd nominal;         ///< the model's p (24)
  std::vector<std::string> names;  ///< 24: the base then the friction parameter names
  double condition_number = 0.0;   ///< of the column-scaled weighted regressor
  double residual_rms = 0.0;       ///< N, unweighted RMS of Q − W p̂
  long rows = 0;                   ///< 6N
  int rank = 0;                    ///< numerical rank of the weighted regressor
};

/// Weighted least squares over the samples (at least 4 samples, so that 6N > 24; throws
/// std::invalid_argument otherwise or for non-finite data, naming the sample).
GoughStewartIdentification identifyGoughStewart(const GoughStewartModel& model,
                                      const std::vector<GoughStewartMeasurement>& samples,
                                      const GoughStewartIdentificationOptions& options = {});

/// The actuator-space regressor rows [Jᵀ H  Jᵀ F] (6 x 24) of one sample.
Eigen::Matrix<double, 6, kGoughStewartIdentifiedParameters> goughStewartRegressorRows(
    const GoughStewartModel& model, GoughStewartData& data, const GoughStewartMeasurement& sample);

}  // namespace flexplan
