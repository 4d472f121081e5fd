#include "planning/robots/planar_flexible_chain/planar_flexible_chain_simulation.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynamics/flexible_chain/flexible_chain_derivatives.hpp"
#include "dynamics/flexible_chain/flexible_chain_moments.hpp"

namespace flexplan {
namespace {

// ∂ẏ/∂y of y = (Φ, Φ̇): the kinematic identity block and the model's exact elastic rows. J is
// zero on entry (the integrator's contract), so only the non-zero blocks are written.
// `terms` = LinkMoments: the tangent of the link-moment evaluation along the 2 nf unit directions;
// otherwise the point-by-point tangents (kept for the benchmarks' comparisons).
void elasticStateJacobian(const FlexibleChainModel& model, FlexibleChainData& data,
                          PrescribedMotionJacobianData& work, MotionTerms terms,
                          const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                          const Eigen::VectorXd& qdd, const Eigen::Ref<const Eigen::VectorXd>& y,
                          Eigen::Ref<Eigen::MatrixXd> J) {
  const int nf = model.nf();
  J.topRightCorner(nf, nf).setIdentity();
  if (terms != MotionTerms::LinkMoments) {
    prescribedMotionStateJacobian(model, data, work, q, qd, qdd, y.head(nf), y.tail(nf),
                                  J.bottomRows(nf));
    return;
  }
  prescribedMotion(model, data, q, qd, qdd, y.head(nf), y.tail(nf), work.phidd, work.no_tau);
  detail::prescribedMotionTangentFromMoments(model, data, qdd, y.tail(nf), work.phidd,
                                             work.zero_q, work.zero_q, work.zero_q, work.unit_phi,
                                             work.unit_phid, J.bottomRows(nf), work.no_dtau);
}

}  // namespace

Eigen::VectorXd elasticToleranceScales(const FlexibleChainModel& model) {
  FlexibleChainData data(model);
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(model.nz());
  computeDynamicsTerms(model, data, rest, rest);
  const int n = model.nq(), nf = model.nf();
  Eigen::VectorXd w(2 * nf);
  for (int i = 0; i < n; ++i) {
    const int offset = model.elasticOffset(i), count = model.elasticCount(i);
    const Eigen::MatrixXd K = model.stiffness().block(offset, offset, count, count);
    const Eigen::MatrixXd M = data.M.block(n + offset, n + offset, count, count);
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> modes(K, M,
                                                                          Eigen::EigenvaluesOnly);
    const double omega2 = modes.info() == Eigen::Success ? modes.eigenvalues()[0] : 0.0;
    const double band = 2.0 * std::numbers::pi * kResolvedBandHz;
    const double ratio = omega2 > band * band ? band / std::sqrt(omega2) : 1.0;
    w.segment(offset, count).setConstant(ratio * ratio);
    w.segment(nf + offset, count).setConstant(ratio);
  }
  return w;
}

PrescribedMotionOde::PrescribedMotionOde(const FlexibleChainModel& model,
                                         const JointMotionFn& motion, MotionTerms terms)
    : model_(model),
      motion_(motion),
      data_(model),
      jacobian_(model),
      terms_(terms),
      tolerance_scales_(elasticToleranceScales(model)),
      q_(model.nq()),
      qd_(model.nq()),
      qdd_(model.nq()),
      no_tau_(0) {}

void PrescribedMotionOde::rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                              Eigen::Ref<Eigen::VectorXd> ydot) {
  const int nf = model_.nf();
  motion_(t, q_, qd_, qdd_);
  ydot.head(nf) = y.tail(nf);
  prescribedMotion(model_, data_, q_, qd_, qdd_, y.head(nf), y.tail(nf), ydot.tail(nf), no_tau_,
                   terms_);
}

void PrescribedMotionOde::jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                                   const Eigen::Ref<const Eigen::VectorXd>& /*fy*/,
                                   Eigen::Ref<Eigen::MatrixXd> J) {
  motion_(t, q_, qd_, qdd_);
  elasticStateJacobian(model_, data_, jacobian_, terms_, q_, qd_, qdd_, y, J);
}

namespace {

class ForwardDynamicsOde final : public OdeSystem {
 public:
  ForwardDynamicsOde(const FlexibleChainModel& model, const JointTorqueFn& torque)
      : model_(model), torque_(torque), data_(model), tau_(model.nq()) {}

  int size() const override { return 2 * model_.nz(); }

  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    const int nz = model_.nz();
    torque_(t, tau_);
    ydot.head(nz) = y.tail(nz);
    forwardDynamics(model_, data_, y.head(nz), y.tail(nz), tau_, ydot.tail(nz));
  }

 private:
  const FlexibleChainModel& model_;
  const JointTorqueFn& torque_;
  FlexibleChainData data_;
  Eigen::VectorXd tau_;
};

// y = (Φ, Φ̇) under a parametric motion: ẏ as PrescribedMotionOde at σ (0 unless CVODES perturbs
// it for difference quotients), Ṡ = (S_Φ̇, ∂Φ̈/∂σ) from the model's exact tangents.
class PrescribedMotionSensitivityOde final : public OdeSystem {
 public:
  PrescribedMotionSensitivityOde(const FlexibleChainModel& model,
                                 const ParametricJointMotion& motion)
      : model_(model),
        motion_(motion),
        data_(model),
        jacobian_(model),
        q_(model.nq()),
        qd_(model.nq()),
        qdd_(model.nq()),
        dq_(model.nq(), motion.parameters),
        dqd_(model.nq(), motion.parameters),
        dqdd_(model.nq(), motion.parameters),
        phidd_(model.nf()),
        dphidd_(model.nf(), motion.parameters),
        no_tau_(0),
        no_dtau_(model.nq(), 0),
        sigma_(Eigen::VectorXd::Zero(motion.parameters)) {}

  int size() const override { return 2 * model_.nf(); }
  int numSensitivityParameters() const override { return motion_.parameters; }
  bool hasSensitivityRhs() const override { return true; }
  double* sensitivityParameters() override { return motion_.perturbed ? sigma_.data() : nullptr; }
  bool hasToleranceScales() const override { return true; }
  void toleranceScales(Eigen::Ref<Eigen::VectorXd> w) const override { w = tolerance_scales_; }
  // The Newton matrix of the state corrector, which the staggered sensitivity corrector reuses.
  bool hasJacobian() const override { return true; }
  void jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                const Eigen::Ref<const Eigen::VectorXd>& /*fy*/,
                Eigen::Ref<Eigen::MatrixXd> J) override {
    motion_.values(t, q_, qd_, qdd_);
    elasticStateJacobian(model_, data_, jacobian_, MotionTerms::LinkMoments, q_, qd_, qdd_, y, J);
    keepValuePass(t, y, jacobian_.phidd);
  }

  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    const int nf = model_.nf();
    // CVODES' difference quotients perturb σ in place; otherwise it stays 0.
    if (motion_.perturbed && !sigma_.isZero(0.0)) {
      motion_.perturbed(sigma_, t, q_, qd_, qdd_);
    } else {
      motion_.values(t, q_, qd_, qdd_);
    }
    ydot.head(nf) = y.tail(nf);
    prescribedMotion(model_, data_, q_, qd_, qdd_, y.head(nf), y.tail(nf), ydot.tail(nf), no_tau_);
    if (sigma_.isZero(0.0)) {
      keepValuePass(t, y, ydot.tail(nf));
    } else {
      has_value_pass_ = false;  // a perturbed motion's pass is not the sensitivities' point
    }
  }

  void sensitivityRhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                      const Eigen::Ref<const Eigen::VectorXd>& /*ydot*/,
                      const Eigen::Ref<const Eigen::MatrixXd>& S,
                      Eigen::Ref<Eigen::MatrixXd> Sdot) override {
    const int nf = model_.nf();
    motion_.with_derivatives(t, q_, qd_, qdd_, dq_, dqd_, dqdd_);
    // CVODES evaluates f(t, y) just before it asks for Ṡ at (t, y) (both correctors), and the
    // staggered one iterates S at a fixed (t, y): the value pass in data_ is then reused.
    if (!(has_value_pass_ && t == value_t_ && y == value_y_)) {
      prescribedMotion(model_, data_, q_, qd_, qdd_, y.head(nf), y.tail(nf), phidd_, no_tau_);
      keepValuePass(t, y, phidd_);
    }
    detail::prescribedMotionTangentFromMoments(model_, data_, qdd_, y.tail(nf), phidd_, dq_, dqd_,
                                               dqdd_, S.topRows(nf), S.bottomRows(nf), dphidd_,
                                               no_dtau_);
    Sdot.topRows(nf) = S.bottomRows(nf);
    Sdot.bottomRows(nf) = dphidd_;
  }

 private:
  const FlexibleChainModel& model_;
  const ParametricJointMotion& motion_;
  // data_ holds the value pass at (value_t_, value_y_) with Φ̈ = phidd_ when has_value_pass_.
  void keepValuePass(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                     const Eigen::Ref<const Eigen::VectorXd>& phidd) {
    has_value_pass_ = true;
    value_t_ = t;
    value_y_ = y;
    phidd_ = phidd;
  }

  FlexibleChainData data_;
  bool has_value_pass_ = false;
  double value_t_ = 0.0;
  Eigen::VectorXd value_y_ = Eigen::VectorXd::Zero(2 * model_.nf());
  PrescribedMotionJacobianData jacobian_;
  Eigen::VectorXd tolerance_scales_ = elasticToleranceScales(model_);
  Eigen::VectorXd q_, qd_, qdd_;
  Eigen::MatrixXd dq_, dqd_, dqdd_;
  Eigen::VectorXd phidd_;
  Eigen::MatrixXd dphidd_;
  Eigen::VectorXd no_tau_;
  Eigen::MatrixXd no_dtau_;
  Eigen::VectorXd sigma_;
};

// Deformed minus rigid endpoint at (q, Φ), in one pass over the links (no allocation).
Eigen::Vector2d tipDeflection(const FlexibleChainModel& model,
                              const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& phi) {
  Eigen::Vector2d deformed = Eigen::Vector2d::Zero(), rigid = Eigen::Vector2d::Zero();
  double psi = 0.0, psi_rigid = 0.0;
  for (int i = 0; i < model.nq(); ++i) {
    psi += q[i] + (i > 0 ? model.tipSlope(i - 1).dot(phi) : 0.0);
    psi_rigid += q[i];
    const double L = model.params().links[i].length;
    const double v = model.tipDisplacement(i).dot(phi);
    deformed += Eigen::Vector2d(L * std::cos(psi) - v * std::sin(psi),
                                L * std::sin(psi) + v * std::cos(psi));
    rigid += L * Eigen::Vector2d(std::cos(psi_rigid), std::sin(psi_rigid));
  }
  return deformed - rigid;
}

// Per sample: is τ asked for (PlanarFlexibleChainOutputOptions::torque_samples)?
std::vector<char> torqueMask(const PlanarFlexibleChainOutputOptions& outputs, std::size_t samples) {
  std::vector<char> mask(samples, outputs.torque_samples.empty() ? 1 : 0);
  for (const Eigen::Index k : outputs.torque_samples) {
    if (k < 0 || static_cast<std::size_t>(k) >= samples) {
      throw std::invalid_argument("PlanarFlexibleChainOutputOptions.torque_samples: index " + std::to_string(k) +
                                  " is outside the " + std::to_string(samples) + " samples");
    }
    mask[static_cast<std::size_t>(k)] = 1;
  }
  return mask;
}

void recordSamples(const FlexibleChainModel& model, const JointMotionFn& motion,
                   const std::vector<char>& torque_mask, PlanarFlexibleChainResponse& out) {
  const int n = model.nq();
  const int nf = model.nf();
  const int K = static_cast<int>(out.integration.times.size());
  out.times.assign(out.integration.times.begin(), out.integration.times.end());
  out.q.resize(n, K);
  out.qd.resize(n, K);
  out.qdd.resize(n, K);
  out.tau.setConstant(n, K, std::numeric_limits<double>::quiet_NaN());
  out.phi = out.integration.states.topRows(nf);
  out.phid = out.integration.states.bottomRows(nf);
  out.tip_deflection.resize(2, K);
  out.tip_deflection_norm.resize(K);
  FlexibleChainData data(model);
  Eigen::VectorXd phidd(nf), tau(n);
  for (int k = 0; k < K; ++k) {
    motion(out.times[k], out.q.col(k), out.qd.col(k), out.qdd.col(k));
    if (torque_mask[static_cast<std::size_t>(k)]) {
      prescribedMotion(model, data, out.q.col(k), out.qd.col(k), out.qdd.col(k), out.phi.col(k),
                       out.phid.col(k), phidd, tau);
      out.tau.col(k) = tau;
    }
    out.tip_deflection.col(k) = tipDeflection(model, out.q.col(k), out.phi.col(k));
    out.tip_deflection_norm[k] = out.tip_deflection.col(k).norm();
  }
}

// Per sample: chain ∂tip (and ∂q) / ∂τ (and ∂q) there? From outputs.chained_samples, or every
// sample (∂τ: every torque sample). ∂τ is chained only where τ is recorded.
struct ChainMasks {
  std::vector<char> tip, torque;
};
ChainMasks chainMasks(const PlanarFlexibleChainOutputOptions& outputs, const PlanarFlexibleChainResponse& response,
                      const std::vector<char>& torque_mask) {
  const std::size_t K = response.times.size();
  if (!outputs.chained_samples) return {std::vector<char>(K, 1), torque_mask};
  std::vector<Eigen::Index> tip, torque;
  outputs.chained_samples(response, tip, torque);
  ChainMasks masks{std::vector<char>(K, 0), std::vector<char>(K, 0)};
  const auto mark = [&](const std::vector<Eigen::Index>& samples, std::vector<char>& mask,
                        const char* which) {
    for (const Eigen::Index k : samples) {
      if (k < 0 || static_cast<std::size_t>(k) >= K) {
        throw std::invalid_argument("PlanarFlexibleChainOutputOptions.chained_samples: " + std::string(which) +
                                    " sample " + std::to_string(k) + " is outside the " +
                                    std::to_string(K) + " samples reached");
      }
      mask[static_cast<std::size_t>(k)] = 1;
    }
  };
  mark(tip, masks.tip, "tip");
  mark(torque, masks.torque, "torque");
  for (std::size_t k = 0; k < K; ++k) masks.torque[k] = masks.torque[k] && torque_mask[k];
  return masks;
}

// ∂q, ∂τ and ∂(tip deflection) with respect to σ at the samples the masks ask for (NaN at the
// others; ∂τ alone needs the value and tangent passes).
void recordSensitivities(const FlexibleChainModel& model, const ParametricJointMotion& motion,
                         const std::vector<Eigen::MatrixXd>& state_sensitivities,
                         const PlanarFlexibleChainResponse& response, const ChainMasks& masks,
                         PlanarFlexibleChainSensitivities& out) {
  const int n = model.nq();
  const int nf = model.nf();
  const int ns = motion.parameters;
  const std::size_t K = response.times.size();
  // Resized in place: a reused PlanarFlexibleChainSensitivities of the same shape keeps its storage.
  out.dq.resize(K);
  out.dtau.resize(K);
  out.dtip.resize(K);
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < K; ++k) {
    out.dq[k].setConstant(n, ns, kNaN);
    out.dtau[k].setConstant(n, ns, kNaN);
    out.dtip[k].setConstant(2, ns, kNaN);
  }
  FlexibleChainData data(model);
  Eigen::VectorXd q(n), qd(n), qdd(n), phidd(nf), no_tau(0);
  Eigen::MatrixXd dqd(n, ns), dqdd(n, ns), dphidd(nf, ns);
  Eigen::Matrix2Xd J_end(2, model.nz()), J_rigid(2, n);
  for (std::size_t k = 0; k < K; ++k) {
    if (!masks.tip[k] && !masks.torque[k]) continue;
    const Eigen::MatrixXd& S = state_sensitivities[k];
    const auto kk = static_cast<Eigen::Index>(k);
    motion.with_derivatives(response.times[k], q, qd, qdd, out.dq[k], dqd, dqdd);
    if (masks.torque[k]) {
      const auto phi = response.phi.col(kk), phid = response.phid.col(kk);
      prescribedMotion(model, data, q, qd, qdd, phi, phid, phidd, no_tau);
      detail::prescribedMotionTangentFromMoments(model, data, qdd, phid, phidd, out.dq[k], dqd,
                                                 dqdd, S.topRows(nf), S.bottomRows(nf), dphidd,
                                                 out.dtau[k]);
    }
    if (!masks.tip[k]) continue;
    endpointJacobian(model, q, response.phi.col(kk), J_end);
    rigidEndpointJacobian(model, q, J_rigid);
    out.dtip[k] = (J_end.leftCols(n) - J_rigid) * out.dq[k] + J_end.rightCols(nf) * S.topRows(nf);
  }
}

}  // namespace

void simulatePrescribedMotion(const FlexibleChainModel& model, const JointMotionFn& motion,
                              const std::vector<double>& sample_times,
                              const IntegratorOptions& options, const PlanarFlexibleChainOutputOptions& outputs,
                              PlanarFlexibleChainResponse& out) {
  const std::vector<char> mask = torqueMask(outputs, sample_times.size());
  PrescribedMotionOde ode(model, motion);
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(ode.size());
  CvodesIntegrator(options).integrate(ode, 0.0, rest, sample_times, out.integration);
  recordSamples(model, motion, mask, out);
}

PlanarFlexibleChainResponse simulatePrescribedMotion(const FlexibleChainModel& model, const JointMotionFn& motion,
                                     const std::vector<double>& sample_times,
                                     const IntegratorOptions& options,
                                     const PlanarFlexibleChainOutputOptions& outputs) {
  PlanarFlexibleChainResponse out;
  simulatePrescribedMotion(model, motion, sample_times, options, outputs, out);
  out.integration.states.resize(0, 0);
  return out;
}

void simulatePrescribedMotionWithSensitivities(const FlexibleChainModel& model,
                                               const ParametricJointMotion& motion,
                                               const std::vector<double>& sample_times,
                                               const IntegratorOptions& options,
                                               const SensitivityOptions& sensitivity,
                                               const PlanarFlexibleChainOutputOptions& outputs, PlanarFlexibleChainResponse& out,
                                               PlanarFlexibleChainSensitivities& sensitivities) {
  const std::vector<char> mask = torqueMask(outputs, sample_times.size());
  if (motion.parameters < 1 || !motion.values || !motion.with_derivatives) {
    throw std::invalid_argument(
        "simulatePrescribedMotionWithSensitivities: the motion needs parameters >= 1 (got " +
        std::to_string(motion.parameters) + "), values and with_derivatives");
  }
  PrescribedMotionSensitivityOde ode(model, motion);
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(ode.size());
  const Eigen::MatrixXd S0 = Eigen::MatrixXd::Zero(ode.size(), motion.parameters);
  CvodesIntegrator(options).integrateWithSensitivities(ode, 0.0, rest, S0, sample_times,
                                                       sensitivity, out.integration);
  recordSamples(model, motion.values, mask, out);
  recordSensitivities(model, motion, out.integration.sensitivities, out,
                      chainMasks(outputs, out, mask), sensitivities);
}

PlanarFlexibleChainResponse simulatePrescribedMotionWithSensitivities(const FlexibleChainModel& model,
                                                      const ParametricJointMotion& motion,
                                                      const std::vector<double>& sample_times,
                                                      const IntegratorOptions& options,
                                                      const SensitivityOptions& sensitivity,
                                                      PlanarFlexibleChainSensitivities& sensitivities,
                                                      const PlanarFlexibleChainOutputOptions& outputs) {
  PlanarFlexibleChainResponse out;
  simulatePrescribedMotionWithSensitivities(model, motion, sample_times, options, sensitivity,
                                            outputs, out, sensitivities);
  out.integration.states.resize(0, 0);
  out.integration.sensitivities.clear();
  return out;
}

IntegrationResult simulateForwardDynamics(const FlexibleChainModel& model,
                                          const JointTorqueFn& torque, const Eigen::VectorXd& z0,
                                          const Eigen::VectorXd& zd0,
                                          const std::vector<double>& sample_times,
                                          const IntegratorOptions& options) {
  if (z0.size() != model.nz() || zd0.size() != model.nz()) {
    throw std::invalid_argument(
        "simulateForwardDynamics: z0 and zd0 must have nz = " + std::to_string(model.nz()) +
        " entries, got " + std::to_string(z0.size()) + " and " + std::to_string(zd0.size()));
  }
  ForwardDynamicsOde ode(model, torque);
  Eigen::VectorXd y0(ode.size());
  y0 << z0, zd0;
  return CvodesIntegrator(options).integrate(ode, 0.0, y0, sample_times);
}

}  // namespace flexplan
