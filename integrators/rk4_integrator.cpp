// Classic RK4 with a fixed step; see rk4_integrator.hpp for the stepping rule.
#include "integrators/rk4_integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

std::string numberText(double v) {
  std::ostringstream os;
  os << std::setprecision(12) << v;
  return os.str();
}

// Owns the stage workspace (allocated once per run) and turns rhs failures into a message.
class Rk4Stepper {
 public:
  /// rhs_calls is incremented per rhs evaluation (it is the result's stats field).
  Rk4Stepper(OdeSystem& system, long& rhs_calls)
      : system_(system), k1_(system.size()), k2_(k1_), k3_(k1_), k4_(k1_), tmp_(k1_),
        rhs_calls_(rhs_calls) {}

  /// y <- y(t + h). False (with error() set) if the rhs threw or returned a non-finite value;
  /// y is then unchanged.
  bool step(double t, double h, Eigen::VectorXd& y) {
    if (!eval(t, y, k1_)) return false;
    tmp_ = y + (0.5 * h) * k1_;
    if (!eval(t + 0.5 * h, tmp_, k2_)) return false;
    tmp_ = y + (0.5 * h) * k2_;
    if (!eval(t + 0.5 * h, tmp_, k3_)) return false;
    tmp_ = y + h * k3_;
    if (!eval(t + h, tmp_, k4_)) return false;
    y += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    return true;
  }

  const std::string& error() const { return error_; }

 private:
  bool eval(double t, const Eigen::VectorXd& y, Eigen::VectorXd& out) {
    ++rhs_calls_;
    try {
      system_.rhs(t, y, out);
    } catch (const std::exception& e) {
      error_ = "rhs threw at t = " + numberText(t) + ": " + e.what();
      return false;
    } catch (...) {
      error_ = "rhs threw at t = " + numberText(t) + ": unknown exception (not derived from std::exception)";
      return false;
    }
    error_ = detail::nonFiniteMessage(out, "rhs", "ydot", t);
    return error_.empty();
  }

  OdeSystem& system_;
  Eigen::VectorXd k1_, k2_, k3_, k4_, tmp_;
  std::string error_;
  long& rhs_calls_;
};

// Steps needed from ta to tb > ta; the tolerance keeps an exact multiple of h from costing a
// round-off sliver step. Returned as double so a tiny h cannot overflow a long.
double stepsFor(double ta, double tb, double h) {
  return std::max(1.0, std::ceil((tb - ta) / h - 1e-9));
}

void runRk4(const Rk4Options& opt, OdeSystem& system, double t0, const Eigen::VectorXd& y0,
            const std::vector<double>& samples, IntegrationResult& r) {
  if (std::string bad = validateIntegrationInput(system, t0, y0, samples); !bad.empty()) {
    r.status = IntegratorStatus::InvalidInput;
    r.message = std::move(bad);
    return;
  }
  const Eigen::Index n = y0.size();
  r.states.resize(n, static_cast<Eigen::Index>(samples.size()));
  r.times.reserve(samples.size());
  Rk4Stepper stepper(system, r.stats.rhs_evaluations);
  Eigen::VectorXd y = y0;
  double ta = t0;
  auto stop = [&](IntegratorStatus status, std::string message) {
    r.status = status;
    r.message = std::move(message);
    r.states.conservativeResize(n, static_cast<Eigen::Index>(r.times.size()));
  };
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double tb = samples[k];
    if (tb > ta) {
      const double m = stepsFor(ta, tb, opt.step);
      if (m > static_cast<double>(opt.max_steps)) {
        return stop(IntegratorStatus::TooMuchWork,
                    "RK4 needs " + numberText(m) + " steps of h = " + numberText(opt.step) + " from t = " +
                        numberText(ta) + " to sample t = " + numberText(tb) + ", more than max_steps = " +
                        std::to_string(opt.max_steps));
      }
      const long steps = static_cast<long>(m);
      for (long i = 0; i < steps; ++i) {
        // Times from the interval start, not accumulated, so round-off does not drift.
        const double t = ta + static_cast<double>(i) * opt.step;
        const double h = (i + 1 == steps) ? tb - t : opt.step;
        if (!stepper.step(t, h, y)) {
          r.t_reached = t;
          return stop(IntegratorStatus::RhsFailure,
                      stepper.error() + " (RK4 stopped while integrating to sample t = " +
                          numberText(tb) + ")");
        }
        ++r.stats.steps;
      }
      ta = tb;
    }
    r.states.col(static_cast<Eigen::Index>(k)) = y;
    r.times.push_back(tb);
    r.t_reached = tb;
  }
}

}  // namespace

void Rk4Options::validate() const {
  if (!(std::isfinite(step) && step > 0.0)) {
    throw std::invalid_argument("Rk4Options.step: expected a finite value > 0, got " + numberText(step));
  }
  if (max_steps <= 0) {
    throw std::invalid_argument("Rk4Options.max_steps: expected a value > 0, got " +
                                std::to_string(max_steps));
  }
}

Rk4Integrator::Rk4Integrator(Rk4Options options) : options_(options) { options_.validate(); }

IntegrationResult Rk4Integrator::integrate(OdeSystem& system, double t0, const Eigen::VectorXd& y0,
                                           const std::vector<double>& sample_times) const {
  const auto start = std::chrono::steady_clock::now();
  IntegrationResult result;
  result.t_reached = t0;
  try {
    runRk4(options_, system, t0, y0, sample_times, result);
  } catch (const std::exception& e) {  // e.g. std::bad_alloc for the workspace: report, not throw
    result.status = IntegratorStatus::SetupFailure;
    result.message = std::string("integration aborted: ") + e.what();
  } catch (...) {
    result.status = IntegratorStatus::SetupFailure;
    result.message = "integration aborted by an unknown exception";
  }
  result.stats.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace flexplan
