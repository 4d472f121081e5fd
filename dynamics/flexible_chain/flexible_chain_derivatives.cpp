#include "dynamics/flexible_chain/flexible_chain_derivatives.hpp"

#include <stdexcept>
#include <string>

#include "dynamics/flexible_chain/flexible_chain_kinematics.hpp"

namespace flexplan {
namespace {

using detail::perp;
using detail::rotation;

void requireTangentSize(const char* what, Eigen::Index actual, Eigen::Index expected) {
  if (actual != expected) {
    throw std::invalid_argument(std::string("flexible chain tangent: ") + what + " must have " +
                                std::to_string(expected) + " entries, got " +
                                std::to_string(actual));
  }
}

void requireShape(const char* what, Eigen::Index rows, Eigen::Index cols,
                  Eigen::Index rows_expected, Eigen::Index cols_expected) {
  if (rows != rows_expected || cols != cols_expected) {
    throw std::invalid_argument(std::string("flexible chain tangent: ") + what + " must be " +
                                std::to_string(rows_expected) + " x " +
                                std::to_string(cols_expected) + ", got " + std::to_string(rows) +
                                " x " + std::to_string(cols));
  }
}

int firstPoint(const FlexibleChainTangentData& t, int link) {
  return link == 0 ? 0 : t.link_end[link - 1];
}

// v(x) of the point for the coordinates x (indexed like Φ).
template <class Vector>
double interpolate(const FlexibleChainTangentData::MassPoint& pt, const Vector& x) {
  return pt.deflection.dot(x);
}

// x.segment(row) += scale · row's coefficients: the transpose of interpolate().
template <class Vector>
void scatter(const FlexibleChainModel::ElasticRow& row, double scale, Vector&& x) {
  x.segment(row.start, row.count()) += scale * row.coefficients.transpose();
}

// Visits every point with the load it transmits to its link's frame: its own, and at a link's
// tip also every load outboard of it (the tip's Jacobian is the next links' frame Jacobian).
// Walks from the last link to the base: `visit(point, link, U)`.
template <class Visit>
void sweepLoadsToBase(const FlexibleChainTangentData& t, const Eigen::Matrix2Xd& loads,
                      Visit&& visit) {
  Eigen::Vector2d outboard = Eigen::Vector2d::Zero();
  for (int i = static_cast<int>(t.link_end.size()) - 1; i >= 0; --i) {
    const int end = t.link_end[i];
    Eigen::Vector2d link_sum = Eigen::Vector2d::Zero();
    for (int p = firstPoint(t, i); p < end; ++p) {
      Eigen::Vector2d U = loads.col(p);
      link_sum += U;
      if (p + 1 == end) U += outboard;
      visit(p, i, U);
    }
    outboard += link_sum;
  }
}

// Value pass: frames, point geometry and the loads u_p = m (J_p w + J̇_p ż − g) of each channel
// (w = t.w[c]) at (z, ż), by the same recursion as the value's mass-point sweep.
void sweepValue(const FlexibleChainModel& model, FlexibleChainTangentData& t,
                const Eigen::VectorXd& z, const Eigen::VectorXd& zd, int channels) {
  const int n = model.nq();
  const auto phi = z.tail(model.nf());
  const auto phid = zd.tail(model.nf());
  const Eigen::Vector2d g = model.params().gravity;
  Eigen::Vector2d accel_origin = Eigen::Vector2d::Zero();
  Eigen::Vector2d omega_origin[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (int i = 0; i < n; ++i) {
    const auto dpsi = t.dpsi_dz.row(i);
    const double psid = dpsi.dot(zd);
    const Eigen::Matrix2d R = rotation(dpsi.dot(z));
    t.psid[i] = psid;
    t.tangent.col(i) = R.col(0);
    t.normal.col(i) = R.col(1);
    for (int c = 0; c < channels; ++c) t.psiw[c][i] = dpsi.dot(t.w[c]);
    Eigen::Vector2d accel = accel_origin;
    Eigen::Vector2d omega[2] = {omega_origin[0], omega_origin[1]};
    for (int p = firstPoint(t, i); p < t.link_end[i]; ++p) {
      const auto& pt = t.points[p];
      const Eigen::Vector2d rho = R * Eigen::Vector2d(pt.x, interpolate(pt, phi));
      const double vd = interpolate(pt, phid);
      t.rho.col(p) = rho;
      t.vdot[p] = vd;
      // r̈ bias: Ö_bias − ρ ψ̇² + 2 ψ̇ R S (0, v̇), and R S (0, v̇) = −v̇ t.
      accel = accel_origin - rho * (psid * psid) - 2.0 * psid * vd * R.col(0);
      for (int c = 0; c < channels; ++c) {
        const double vw = interpolate(pt, t.w[c].tail(model.nf()));
        t.vw[c][p] = vw;
        omega[c] = omega_origin[c] + perp(rho) * t.psiw[c][i] + R.col(1) * vw;
        t.load[c].col(p) = pt.mass * (omega[c] + accel - g);
      }
    }
    accel_origin = accel;  // the tip's, the next frame's origin
    omega_origin[0] = omega[0];
    omega_origin[1] = omega[1];
  }
}

// Per-link sums of the value loads defining δAᵀu = −Σ_i [∂ψ_iᵀ(κ_i δψ_i + G_iᵀδΦ) + G_i δψ_i].
void sumLinkLoads(FlexibleChainTangentData& t, int c) {
  t.kappa[c].setZero();
  t.G[c].setZero();
  sweepLoadsToBase(t, t.load[c], [&](int p, int i, const Eigen::Vector2d& U) {
    t.kappa[c][i] += t.rho.col(p).dot(U);
    scatter(t.points[p].deflection, t.tangent.col(i).dot(U), t.G[c].col(i));
  });
}

// Forward sweep of one direction j: m_p (δ(J_p w) + δa_p) of every point, per channel, w fixed.
void sweepDirection(const FlexibleChainModel& model, FlexibleChainTangentData& t,
                    const Eigen::Ref<const Eigen::MatrixXd>& dphi,
                    const Eigen::Ref<const Eigen::MatrixXd>& dphid, int j, int channels) {
  const auto dphi_j = dphi.col(j);
  const auto dphid_j = dphid.col(j);
  Eigen::Vector2d sigma_origin[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (int i = 0; i < model.nq(); ++i) {
    const double dpsi = t.dpsi(i, j);
    const double dpsid = t.dpsid(i, j);
    const double psid = t.psid[i];
    const Eigen::Vector2d tan = t.tangent.col(i);
    const Eigen::Vector2d nrm = t.normal.col(i);
    Eigen::Vector2d sigma[2] = {sigma_origin[0], sigma_origin[1]};
    for (int p = firstPoint(t, i); p < t.link_end[i]; ++p) {
      const auto& pt = t.points[p];
      const Eigen::Vector2d rho = t.rho.col(p);
      const double vd = t.vdot[p];
      const double dv = interpolate(pt, dphi_j);
      const double dvd = interpolate(pt, dphid_j);
      // δρ = S ρ δψ + n δv;  δt = n δψ,  δn = −t δψ.
      const Eigen::Vector2d drho = perp(rho) * dpsi + nrm * dv;
      const Eigen::Vector2d daccel = -(psid * psid) * drho - (2.0 * psid * dpsid) * rho -
                                     (2.0 * (vd * dpsid + psid * dvd)) * tan -
                                     (2.0 * psid * vd * dpsi) * nrm;
      for (int c = 0; c < channels; ++c) {
        sigma[c] = sigma_origin[c] + daccel + perp(drho) * t.psiw[c][i] - tan * (t.vw[c][p] * dpsi);
        t.sigma_load[c].col(p) = pt.mass * sigma[c];
      }
    }
    sigma_origin[0] = sigma[0];
    sigma_origin[1] = sigma[1];
  }
}

// Aᵀ applied to direction j's point vectors: the ∂ψ_i-coefficients go to lambda[c](i, j), the
// elastic rows (only for channel 0, the f rows) to elastic.col(j).
void projectDirection(FlexibleChainTangentData& t, int j, int channels) {
  t.elastic.col(j).setZero();
  for (int c = 0; c < channels; ++c) {
    t.lambda[c].col(j).setZero();
    sweepLoadsToBase(t, t.sigma_load[c], [&](int p, int i, const Eigen::Vector2d& U) {
      t.lambda[c](i, j) += perp(t.rho.col(p)).dot(U);
      if (c != 0) return;
      scatter(t.points[p].deflection, t.normal.col(i).dot(U), t.elastic.col(j));
    });
  }
}

void checkArguments(
    const FlexibleChainModel& model, const FlexibleChainData& data,
    const FlexibleChainTangentData& tangent, const Eigen::Ref<const Eigen::MatrixXd>& dq,
    const Eigen::Ref<const Eigen::MatrixXd>& dqd, const Eigen::Ref<const Eigen::MatrixXd>& dqdd,
    const Eigen::Ref<const Eigen::MatrixXd>& dphi, const Eigen::Ref<const Eigen::MatrixXd>& dphid,
    const Eigen::Ref<Eigen::MatrixXd>& dphidd, const Eigen::Ref<Eigen::MatrixXd>& dtau) {
  const int n = model.nq();
  const int nf = model.nf();
  requireTangentSize("tangent (mass points of its model)",
              static_cast<Eigen::Index>(tangent.points.size()), model.massPointCount());
  requireTangentSize("tangent (coordinates of its model)", tangent.dpsi_dz.cols(), model.nz());
  requireTangentSize("data (coordinates of its model)", data.M.rows(), model.nz());
  const Eigen::Index d = dq.cols();
  requireShape("dq", dq.rows(), dq.cols(), n, d);
  requireShape("dqd", dqd.rows(), dqd.cols(), n, d);
  requireShape("dqdd", dqdd.rows(), dqdd.cols(), n, d);
  requireShape("dphi", dphi.rows(), dphi.cols(), nf, d);
  requireShape("dphid", dphid.rows(), dphid.cols(), nf, d);
  requireShape("dphidd", dphidd.rows(), dphidd.cols(), nf, d);
  if (dtau.cols() != 0) requireShape("dtau", dtau.rows(), dtau.cols(), n, d);
}

}  // namespace

FlexibleChainTangentData::FlexibleChainTangentData(const FlexibleChainModel& model,
                                                   int max_directions) {
  const int n = model.nq();
  const int nf = model.nf();
  const auto& quadrature = model.quadrature();
  std::size_t next = 0;
  for (int i = 0; i < n; ++i) {
    for (; next < quadrature.size() && quadrature[next].link == i; ++next) {
      const auto& q = quadrature[next];
      MassPoint pt;
      pt.link = i;
      pt.x = q.x;
      pt.mass = q.weight;
      pt.deflection = q.deflection;
      points.push_back(pt);
    }
    MassPoint tip;
    tip.link = i;
    tip.x = model.params().links[i].length;
    tip.mass = detail::tipMass(model.params(), i);
    tip.deflection = model.tipDisplacement(i);
    points.push_back(tip);
    link_end.push_back(static_cast<int>(points.size()));
  }
  const int P = static_cast<int>(points.size());
  dpsi_dz.resize(n, model.nz());
  for (int i = 0; i < n; ++i) dpsi_dz.row(i) = model.frameAngleGradient(i);
  zdd.resize(model.nz());
  rho.resize(2, P);
  vdot.resize(P);
  tangent.resize(2, n);
  normal.resize(2, n);
  psid.resize(n);
  damping.resize(nf, nf);
  for (int c = 0; c < 2; ++c) {
    w[c].resize(model.nz());
    vw[c].resize(P);
    load[c].resize(2, P);
    psiw[c].resize(n);
    kappa[c].resize(n);
    G[c].resize(nf, n);
    sigma_load[c].resize(2, P);
    lambda[c].resize(n, 0);
  }
  dpsi.resize(n, 0);
  dpsid.resize(n, 0);
  elastic.resize(nf, 0);
  reserve(max_directions);
}

void FlexibleChainTangentData::reserve(int directions) {
  if (directions <= capacity()) return;
  const Eigen::Index n = dpsi.rows();
  dpsi.resize(n, directions);
  dpsid.resize(n, directions);
  lambda[0].resize(n, directions);
  lambda[1].resize(n, directions);
  elastic.resize(elastic.rows(), directions);
}

void prescribedMotionTangent(
    const FlexibleChainModel& model, FlexibleChainData& data, FlexibleChainTangentData& tangent,
    const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
    const Eigen::Ref<const Eigen::VectorXd>& qdd, const Eigen::Ref<const Eigen::VectorXd>& phi,
    const Eigen::Ref<const Eigen::VectorXd>& phid, const Eigen::Ref<const Eigen::MatrixXd>& dq,
    const Eigen::Ref<const Eigen::MatrixXd>& dqd, const Eigen::Ref<const Eigen::MatrixXd>& dqdd,
    const Eigen::Ref<const Eigen::MatrixXd>& dphi, const Eigen::Ref<const Eigen::MatrixXd>& dphid,
    Eigen::Ref<Eigen::VectorXd> phidd, Eigen::Ref<Eigen::VectorXd> tau,
    Eigen::Ref<Eigen::MatrixXd> dphidd, Eigen::Ref<Eigen::MatrixXd> dtau, ValuePass value_pass) {
  checkArguments(model, data, tangent, dq, dqd, dqdd, dphi, dphid, dphidd, dtau);
  const int n = model.nq();
  const int nf = model.nf();
  const int d = static_cast<int>(dq.cols());
  const auto& p = model.params();
  auto& t = tangent;
  t.reserve(d);
  // Channel 0 weights the f rows (z̈ + α (0; Φ̇): the damping's δM_ff Φ̇ rides along), channel 1
  // the q rows (z̈) when they differ; with α = 0 channel 0 serves both.
  const bool damped = p.damping_alpha > 0.0;
  const bool want_tau = dtau.cols() != 0;
  const int channels = (damped && want_tau) ? 2 : 1;
  const int q_channel = channels - 1;
  if (value_pass == ValuePass::Reuse) {
    if (tau.size() != 0 || want_tau) {
      throw std::invalid_argument(
          "flexible chain tangent: ValuePass::Reuse gives Φ̈ and ∂Φ̈ only (tau and dtau must have "
          "size 0)");
    }
    requireTangentSize("phidd", phidd.size(), nf);
    phidd = t.zdd.tail(nf);
  } else {
    // Checks the point's sizes; the tangents read the full M, h and Q_g.
    prescribedMotion(model, data, q, qd, qdd, phi, phid, phidd, tau, MotionTerms::Full);
    t.zdd << qdd, phidd;
    t.w[0] = t.zdd;
    if (damped) t.w[0].tail(nf) += p.damping_alpha * phid;
    t.w[1] = t.zdd;
    sweepValue(model, t, data.z, data.zd, channels);
    for (int c = 0; c < channels; ++c) sumLinkLoads(t, c);
  }
  // No direction: nothing more to compute (and Eigen's triangular solve binds a reference to the
  // first entry of its right-hand side, which a 0-column block does not have).
  if (d == 0) return;

  const auto Dq = t.dpsi_dz.leftCols(n);
  const auto Df = t.dpsi_dz.rightCols(nf);
  auto dpsi = t.dpsi.leftCols(d);
  auto dpsid = t.dpsid.leftCols(d);
  dpsi.noalias() = Dq * dq;
  dpsi.noalias() += Df * dphi;
  dpsid.noalias() = Dq * dqd;
  dpsid.noalias() += Df * dphid;
  for (int j = 0; j < d; ++j) {
    sweepDirection(model, t, dphi, dphid, j, channels);
    projectDirection(t, j, channels);
  }
  // λ_c = C_c − κ_c ∘ δψ − G_cᵀ δΦ, so [δM w + δh − δQ_g] = ∂ψᵀ λ + (0; elastic − G δψ).
  for (int c = 0; c < channels; ++c) {
    auto lambda = t.lambda[c].leftCols(d);
    lambda -= t.kappa[c].asDiagonal() * dpsi;
    lambda.noalias() -= t.G[c].transpose() * dphi;
  }
  t.damping.noalias() = p.damping_beta * model.stiffness();
  if (damped) t.damping.noalias() += p.damping_alpha * data.M_ff;
  dphidd.noalias() = -Df.transpose() * t.lambda[0].leftCols(d);
  dphidd -= t.elastic.leftCols(d);
  dphidd.noalias() += t.G[0] * dpsi;
  dphidd.noalias() -= data.M.bottomLeftCorner(nf, n) * dqdd;
  dphidd.noalias() -= model.stiffness() * dphi;
  dphidd.noalias() -= t.damping * dphid;
  data.llt_ff.solveInPlace(dphidd);
  if (!want_tau) return;
  dtau.noalias() = Dq.transpose() * t.lambda[q_channel].leftCols(d);
  dtau.noalias() += data.M.topLeftCorner(n, n) * dqdd;
  dtau.noalias() += data.M.topRightCorner(n, nf) * dphidd;
}

PrescribedMotionJacobianData::PrescribedMotionJacobianData(const FlexibleChainModel& model)
    : tangent(model, 2 * model.nf()),
      zero_q(Eigen::MatrixXd::Zero(model.nq(), 2 * model.nf())),
      unit_phi(Eigen::MatrixXd::Zero(model.nf(), 2 * model.nf())),
      unit_phid(Eigen::MatrixXd::Zero(model.nf(), 2 * model.nf())),
      phidd(model.nf()),
      no_tau(0),
      no_dtau(model.nq(), 0) {
  unit_phi.leftCols(model.nf()).setIdentity();
  unit_phid.rightCols(model.nf()).setIdentity();
}

void prescribedMotionStateJacobian(
    const FlexibleChainModel& model, FlexibleChainData& data, PrescribedMotionJacobianData& work,
    const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
    const Eigen::Ref<const Eigen::VectorXd>& qdd, const Eigen::Ref<const Eigen::VectorXd>& phi,
    const Eigen::Ref<const Eigen::VectorXd>& phid, Eigen::Ref<Eigen::MatrixXd> J) {
  requireShape("J", J.rows(), J.cols(), model.nf(), 2 * model.nf());
  // The 2 nf unit directions of (Φ, Φ̇), the joints fixed: the tangents' columns are J's.
  prescribedMotionTangent(model, data, work.tangent, q, qd, qdd, phi, phid, work.zero_q,
                          work.zero_q, work.zero_q, work.unit_phi, work.unit_phid, work.phidd,
                          work.no_tau, J, work.no_dtau);
}

void endpointJacobian(const FlexibleChainModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& phi,
                      Eigen::Ref<Eigen::Matrix2Xd> J) {
  const int n = model.nq();
  requireTangentSize("q", q.size(), n);
  requireTangentSize("phi", phi.size(), model.nf());
  requireShape("J", J.rows(), J.cols(), 2, model.nz());
  // J_{O_{i+1}} = J_{O_i} + S ρ_i ∂ψ_i/∂z + n_i ∂v_i(L_i)/∂z, summed from J_{O_1} = 0.
  J.setZero();
  double psi = 0.0;
  for (int i = 0; i < n; ++i) {
    psi += q[i] + (i > 0 ? model.tipSlope(i - 1).dot(phi) : 0.0);
    const Eigen::Matrix2d R = rotation(psi);
    const auto& tip = model.tipDisplacement(i);
    const Eigen::Vector2d rho = R * Eigen::Vector2d(model.params().links[i].length, tip.dot(phi));
    J.noalias() += perp(rho) * model.frameAngleGradient(i);
    J.middleCols(n + tip.start, tip.count()).noalias() += R.col(1) * tip.coefficients;
  }
}

void rigidEndpointJacobian(const FlexibleChainModel& model,
                           const Eigen::Ref<const Eigen::VectorXd>& q,
                           Eigen::Ref<Eigen::Matrix2Xd> J) {
  const int n = model.nq();
  requireTangentSize("q", q.size(), n);
  requireShape("J", J.rows(), J.cols(), 2, n);
  // With Φ = 0, ψ_i = q_1 + … + q_i, so link i's lever arm S ρ_i enters columns 1…i.
  J.setZero();
  double psi = 0.0;
  for (int i = 0; i < n; ++i) {
    psi += q[i];
    const Eigen::Vector2d lever =
        perp(rotation(psi) * Eigen::Vector2d(model.params().links[i].length, 0.0));
    J.leftCols(i + 1).colwise() += lever;
  }
}

}  // namespace flexplan
