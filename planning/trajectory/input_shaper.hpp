#pragma once
// Input shapers: a command convolved with a train of impulses (amplitudes A_i at times t_i,
// Σ A_i = 1, t_0 = 0) that cancels the vibration of a mode of natural frequency ω (rad/s) and
// damping ratio ζ. With ω_d = ω √(1 − ζ²), T_d = 2π / ω_d, K = exp(−ζπ / √(1 − ζ²)):
//   ZV    t = 0, T_d/2                    A ∝ 1, K
//   ZVD   t = 0, T_d/2, T_d               A ∝ 1, 2K, K²           (zero slope in ω too)
//   ZVDD  t = 0, T_d/2, T_d, 3T_d/2       A ∝ 1, 3K, 3K², K³      (zero curvature too)
//   EI    t = 0, T_d/2, T_d               A ∝ (1+V)/4, (1−V)/2 K, (1+V)/4 K²
//         (extra-insensitive: V of the vibration left at ω and none at two frequencies around
//         it; exact for ζ = 0, the damped impulses weighted by K^i as ZVD's)
// The residual vibration of a shaped step, relative to the unshaped one, at frequency ω, ζ:
//   V(ω, ζ) = e^(−ζω t_N) |Σ_i A_i e^(ζω t_i) e^(j ω_d t_i)|.
// Shapers for several modes are the convolution of the single-mode ones.
// A shaped motion is q_s(t) = Σ_i A_i q(t − t_i) (and q̇_s, q̈_s likewise) with the base motion
// held at its start before t = 0; it ends t_N after the base motion.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace flexplan {

enum class ShaperType { ZV, ZVD, ZVDD, EI };

/// "ZV", "ZVD", "ZVDD", "EI".
std::string toString(ShaperType type);

struct InputShaper {
  std::vector<double> times;       ///< s, ascending, times[0] = 0
  std::vector<double> amplitudes;  ///< same count, > 0, Σ = 1
  /// The shaper's delay t_N, s.
  double duration() const { return times.empty() ? 0.0 : times.back(); }
};

/// The shaper of `type` for a mode of `frequency_hz` (> 0) and `damping_ratio` in [0, 1);
/// `tolerance` is the EI shaper's V in (0, 1). Throws std::invalid_argument otherwise.
InputShaper designShaper(ShaperType type, double frequency_hz, double damping_ratio,
                         double tolerance = 0.05);

/// The impulses of a and b convolved (times added, amplitudes multiplied; equal times merged).
InputShaper convolve(const InputShaper& a, const InputShaper& b);

/// V(ω, ζ) above for a mode of `frequency_hz`: 0 = no residual vibration, 1 = as unshaped.
double residualVibrationRatio(const InputShaper& shaper, double frequency_hz, double damping_ratio);

/// q, q̇, q̈ (n each) of a motion at time t.
using MotionSampler =
    std::function<void(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                       Eigen::Ref<Eigen::VectorXd> qdd)>;

/// A base motion of `joints` joints convolved with a shaper. Keeps a reference to `base`, which
/// must be callable at any t >= 0; evaluate() uses member scratch: one instance per thread.
class ShapedMotion {
 public:
  ShapedMotion(InputShaper shaper, const MotionSampler& base, int joints);
  /// q_s, q̇_s, q̈_s at t >= 0 (n each).
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const;
  const InputShaper& shaper() const { return shaper_; }

 private:
  InputShaper shaper_;
  const MotionSampler& base_;
  mutable Eigen::VectorXd q_, qd_, qdd_;
};

}  // namespace flexplan
