#include "dynamics/flexible_chain/flexible_chain_moments.hpp"

#include <stdexcept>
#include <string>

#include "dynamics/flexible_chain/flexible_chain_kinematics.hpp"

namespace flexplan::detail {
namespace {

using LinkInertia = FlexibleChainModel::LinkInertia;
using LinkMotion = FlexibleChainData::LinkMotion;

// x := (L Lᵀ)⁻¹ x with L the factor in llt (its lower triangle), column by column (contiguous
// axpys and dot products). At nf up to a few dozen Eigen's blocked triangular solves cost more
// than this arithmetic, and the tangents solve once per direction.
void solveWithFactor(const Eigen::LLT<Eigen::MatrixXd>& llt, Eigen::Ref<Eigen::VectorXd> x) {
  const Eigen::MatrixXd& L = llt.matrixLLT();
  const Eigen::Index n = x.size();
  double* xd = x.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* column = L.col(j).data();
    const double xj = xd[j] /= column[j];
    for (Eigen::Index i = j + 1; i < n; ++i) xd[i] -= column[i] * xj;
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double* column = L.col(j).data();
    double sum = xd[j];
    for (Eigen::Index i = j + 1; i < n; ++i) sum -= column[i] * xd[i];
    xd[j] = sum / column[j];
  }
}

// y −= K x for the stiffness K, link block by link block (K is block diagonal by links: an
// eighth of the dense product's arithmetic on the seed arm's elements, a third on its modes),
// row r as a dot product with column r (K is symmetric; the blocks are too short to vectorize).
void subtractStiffnessProduct(const FlexibleChainModel& model, const double* x, double* y) {
  const Eigen::MatrixXd& K = model.stiffness();
  for (int i = 0; i < model.nq(); ++i) {
    const int first = model.elasticOffset(i), end = first + model.elasticCount(i);
    for (int r = first; r < end; ++r) {
      const double* column = K.col(r).data();
      double sum = 0.0;
      for (int c = first; c < end; ++c) sum += column[c] * x[c];
      y[r] -= sum;
    }
  }
}

// Σ_p m_p L_pᵀ w_p for the link-frame loads w_p = L_p ζ + Rᵀ(J̇_p ż − g) of a fixed ζ ∈ R^nz,
//   w_p = β + γ S u_p − ψ̇² u_p − 2 ψ̇ v̇_p e_x + e_y N_p α,
// β = B ζ + Rᵀ(Ö bias − g), γ = ∂ψ/∂z ζ, α = E_i ζ, reduces to
//   B_xᵀ along_x + B_yᵀ along_y + (∂ψ/∂z)ᵀ turning + E_iᵀ (elastic, c entries; not formed here).
struct FrameLoads {
  double along_x = 0.0;  ///< Σ m w_x
  double along_y = 0.0;  ///< Σ m w_y
  double turning = 0.0;  ///< Σ m (x w_y − v w_x)
};

FrameLoads frameLoads(const LinkInertia& in, const LinkMotion& lm, const Eigen::Vector2d& beta,
                      double gamma, double shape_alpha, double first_shape_alpha) {
  const double psid2 = lm.psid * lm.psid;
  FrameLoads f;
  f.along_x = in.mass * beta.x() - gamma * lm.v - psid2 * in.first - 2.0 * lm.psid * lm.vd;
  f.along_y = in.mass * beta.y() + gamma * in.first - psid2 * lm.v + shape_alpha;
  const double x_wy = beta.y() * in.first + gamma * in.second - psid2 * lm.xv + first_shape_alpha;
  const double v_wx = beta.x() * lm.v - gamma * lm.vv - psid2 * lm.xv - 2.0 * lm.psid * lm.vvd;
  f.turning = x_wy - v_wx;
  return f;
}

// Link i's contribution to M_ff = Σ m L_fᵀ L_f: with V = [B_x; B_y; ∂ψ/∂z] over the elastic
// columns, Vᵀ C V + (X + Xᵀ) + E_iᵀ (Σ m NᵀN) E_i, where C is the 3 x 3 moment matrix of
// (1, x, v) and X = Vᵀ D E_i with D = [0; Σ m N; Σ m x N]. Only the lower triangle (the caller
// mirrors it once after the last link), entry by entry: at these sizes the loops cost a fraction
// of Eigen's product expressions.
void addLinkMass(const LinkInertia& in, LinkMotion& lm, int offset, int count,
                 FlexibleChainData& data) {
  const int cols = offset + count;
  Eigen::Matrix3d& C = lm.C;
  C << in.mass, 0.0, -lm.v,  //
      0.0, in.mass, in.first,  //
      -lm.v, in.first, lm.vv + in.second;
  auto CV = data.frame_CV.leftCols(cols);
  CV.noalias() = C * data.frame_V.leftCols(cols);
  const double* V = data.frame_V.data();  // 3 x cols, column-major
  const double* W = CV.data();
  const double* shape = in.shape.data();
  const double* first_shape = in.first_shape.data();
  // X(r, offset + s) = V_y(r) N_s + V_ψ(r) (x N)_s.
  const auto cross = [&](int r, int s) {
    return V[3 * r + 1] * shape[s] + V[3 * r + 2] * first_shape[s];
  };
  for (int b = 0; b < cols; ++b) {
    double* column = data.M_ff.col(b).data();
    const double* w = W + 3 * b;
    for (int a = b; a < cols; ++a) {
      const double* v = V + 3 * a;
      double g = v[0] * w[0] + v[1] * w[1] + v[2] * w[2];
      if (b >= offset) g += cross(a, b - offset);
      if (a >= offset) {
        g += cross(b, a - offset);
        if (b >= offset) g += in.shape_shape(a - offset, b - offset);
      }
      column[a] += g;
    }
  }
}

// The Φ_i-dependent moments Σ m v, Σ m v̇, Σ m v², Σ m v v̇, Σ m x v; data.shape_phi = Σ m NᵀN Φ_i.
void linkDeflectionMoments(const LinkInertia& in, const Eigen::Ref<const Eigen::VectorXd>& phi_i,
                           const Eigen::Ref<const Eigen::VectorXd>& phid_i, LinkMotion& lm,
                           FlexibleChainData& data) {
  auto P = data.shape_phi.head(phi_i.size());
  P.noalias() = in.shape_shape * phi_i;
  lm.v = in.shape.dot(phi_i);
  lm.vd = in.shape.dot(phid_i);
  lm.vv = phi_i.dot(P);
  lm.vvd = phid_i.dot(P);
  lm.xv = in.first_shape.dot(phi_i);
}

// Forward sweep: every link's B_i, moments, M_ff block and Φ-row loads at ζ = [q̈; 0].
void sweepLinks(const FlexibleChainModel& model, FlexibleChainData& data,
                const Eigen::Ref<const Eigen::VectorXd>& qdd,
                const Eigen::Ref<const Eigen::VectorXd>& phi,
                const Eigen::Ref<const Eigen::VectorXd>& phid) {
  const int n = model.nq();
  const Eigen::Vector2d gravity = model.params().gravity;
  Eigen::Vector2d origin_bias = Eigen::Vector2d::Zero();
  data.J_origin.setZero();
  data.M_ff.setZero();
  data.generalized_f.setZero();
  for (int i = 0; i < n; ++i) {
    const LinkInertia& in = model.linkInertia(i);
    LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
    const int offset = model.elasticOffset(i), count = model.elasticCount(i);
    const int cols = offset + count, active = n + cols;
    const Eigen::RowVectorXd& dpsi = model.frameAngleGradient(i);
    lm.R = rotation(dpsi.dot(data.z));
    const Eigen::Matrix2d& R = lm.R;
    lm.psid = dpsi.dot(data.zd);
    data.frame_J.block<2, Eigen::Dynamic>(2 * i, 0, 2, active) = data.J_origin.leftCols(active);
    auto B = data.frame_B.block<2, Eigen::Dynamic>(2 * i, 0, 2, active);
    B.noalias() = R.transpose() * data.J_origin.leftCols(active);
    lm.bias = R.transpose() * (origin_bias - gravity);
    const auto phi_i = phi.segment(offset, count);
    const auto phid_i = phid.segment(offset, count);
    linkDeflectionMoments(in, phi_i, phid_i, lm, data);
    data.link_shape_phi.col(i).head(count) = data.shape_phi.head(count);

    data.frame_V.row(0).head(cols) = B.row(0).segment(n, cols);
    data.frame_V.row(1).head(cols) = B.row(1).segment(n, cols);
    data.frame_V.row(2).head(cols) = dpsi.segment(n, cols);
    addLinkMass(in, lm, offset, count, data);

    lm.beta = B.leftCols(n) * qdd + lm.bias;
    lm.gamma = dpsi.head(n).dot(qdd);
    const Eigen::Vector2d& beta = lm.beta;
    const double gamma = lm.gamma;
    const FrameLoads f = frameLoads(in, lm, beta, gamma, 0.0, 0.0);
    lm.loads = {f.along_x, f.along_y, f.turning};
    const auto V = data.frame_V.leftCols(cols);
    data.generalized_f.head(cols).noalias() +=
        (f.along_x * V.row(0) + f.along_y * V.row(1) + f.turning * V.row(2)).transpose();
    data.generalized_f.segment(offset, count).noalias() +=
        (beta.y() * in.shape + gamma * in.first_shape).transpose() -
        (lm.psid * lm.psid) * data.shape_phi.head(count);

    // The tip is the next link's origin: J_tip = R (B + (S u) ∂ψ/∂z + e_y N_tip E_i).
    const auto& tip = model.tipDisplacement(i);
    lm.tip = {model.params().links[static_cast<std::size_t>(i)].length, tip.dot(phi)};
    lm.tip_vd = tip.dot(phid);
    const Eigen::Vector2d& u = lm.tip;
    auto J = data.J.leftCols(active);
    J = B;
    J.noalias() += perp(u) * dpsi.head(active);
    J.row(1).segment(n + tip.start, tip.count()) += tip.coefficients;
    data.J_origin.leftCols(active).noalias() = R * J;
    origin_bias -= (lm.psid * lm.psid) * (R * u) + (2.0 * lm.psid * lm.tip_vd) * R.col(0);
  }
  data.M_ff.triangularView<Eigen::StrictlyUpper>() = data.M_ff.transpose();  // addLinkMass()
}

// Link i's β, γ and loads of the τ pass at ζ = z̈ = data.zdd, kept in lm.torque_* (the torque
// tangents reuse them).
const Eigen::Vector3d& torqueLoads(const FlexibleChainModel& model, FlexibleChainData& data,
                                   int i) {
  const int n = model.nq();
  const LinkInertia& in = model.linkInertia(i);
  LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
  const int offset = model.elasticOffset(i), count = model.elasticCount(i);
  const int active = n + offset + count;
  const auto B = data.frame_B.block<2, Eigen::Dynamic>(2 * i, 0, 2, active);
  const auto zdd = data.zdd.head(active);
  lm.torque_beta = B * zdd + lm.bias;
  lm.torque_gamma = model.frameAngleGradient(i).head(active).dot(zdd);
  const auto alpha = data.zdd.segment(n + offset, count);
  const FrameLoads f = frameLoads(in, lm, lm.torque_beta, lm.torque_gamma, in.shape.dot(alpha),
                                  in.first_shape.dot(alpha));
  lm.torque_loads = {f.along_x, f.along_y, f.turning};
  return lm.torque_loads;
}

// τ = Σ m L_qᵀ w(ζ = z̈) + [M_rot z̈]_q from the kept B_i and moments.
void jointTorques(const FlexibleChainModel& model, FlexibleChainData& data,
                  Eigen::Ref<Eigen::VectorXd> tau) {
  const int n = model.nq();
  tau.noalias() = model.rotaryMass().topRows(n) * data.zdd;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& f = torqueLoads(model, data, i);
    const auto B = data.frame_B.block<2, Eigen::Dynamic>(2 * i, 0, 2, n);
    tau.noalias() += (f[0] * B.row(0) + f[1] * B.row(1) +
                      f[2] * model.frameAngleGradient(i).head(n))
                         .transpose();
  }
}

}  // namespace

void solveElasticAccelerations(const FlexibleChainModel& model, FlexibleChainData& data,
                               const Eigen::Ref<const Eigen::VectorXd>& qdd,
                               const Eigen::Ref<const Eigen::VectorXd>& phi,
                               const Eigen::Ref<const Eigen::VectorXd>& phid,
                               Eigen::Ref<Eigen::VectorXd> phidd) {
  const int n = model.nq();
  const int nf = model.nf();
  const auto& p = model.params();
  data.M_ff += model.rotaryMass().bottomRightCorner(nf, nf);
  data.rhs_f.noalias() -= model.rotaryMass().bottomLeftCorner(nf, n) * qdd;
  data.phidd = phi + p.damping_beta * phid;  // scratch, so the product needs no temporary
  subtractStiffnessProduct(model, data.phidd.data(), data.rhs_f.data());
  if (p.damping_alpha > 0.0) data.rhs_f.noalias() -= p.damping_alpha * (data.M_ff * phid);
  data.llt_ff.compute(data.M_ff);
  phidd = data.rhs_f;
  solveWithFactor(data.llt_ff, phidd);
}

void prescribedMotionFromMoments(const FlexibleChainModel& model, FlexibleChainData& data,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                 const Eigen::Ref<const Eigen::VectorXd>& phi,
                                 const Eigen::Ref<const Eigen::VectorXd>& phid,
                                 Eigen::Ref<Eigen::VectorXd> phidd,
                                 Eigen::Ref<Eigen::VectorXd> tau) {
  sweepLinks(model, data, qdd, phi, phid);
  data.rhs_f = -data.generalized_f;
  solveElasticAccelerations(model, data, qdd, phi, phid, phidd);
  if (tau.size() == 0) return;
  data.zdd << qdd, phidd;
  jointTorques(model, data, tau);
}

}  // namespace flexplan::detail

namespace flexplan::detail {
namespace {

// One direction of prescribedMotionTangentFromMoments(): the forward sweep of δ(every link
// quantity), accumulated into data.tangent_rhs = M_ff δΦ̈.
struct Direction {
  Eigen::Ref<const Eigen::VectorXd> dq, dqd, dqdd, dphi, dphid;
};

// Per link, what every direction shares: V w, C V w, Σ m N w_i for w = data.tangent_w.
void prepareTangents(const FlexibleChainModel& model, FlexibleChainData& data) {
  const int n = model.nq();
  for (int i = 0; i < n; ++i) {
    LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
    const int offset = model.elasticOffset(i), count = model.elasticCount(i);
    const int cols = offset + count;
    const auto B = data.frame_B.block<2, Eigen::Dynamic>(2 * i, 0, 2, n + cols);
    const auto wf = data.tangent_w.head(cols);
    lm.Vw = {B.row(0).segment(n, cols).dot(wf), B.row(1).segment(n, cols).dot(wf),
             model.frameAngleGradient(i).segment(n, cols).dot(wf)};
    lm.CVw = lm.C * lm.Vw;
    lm.shape_w = model.linkInertia(i).shape.dot(data.tangent_w.segment(offset, count));
  }
}

// δ(frameLoads()) along one direction from δβ, δγ, the moments' δ (lm.tangent) and
// δ(Σ m N α), δ(Σ m x N α) (both 0 in the Φ̈ pass, where ζ = [q̈; 0]).
FrameLoads frameLoadsTangent(const LinkInertia& in, const LinkMotion& lm,
                             const Eigen::Vector2d& beta, double gamma,
                             const Eigen::Vector2d& dbeta, double dgamma, double dshape_alpha,
                             double dfirst_shape_alpha) {
  const LinkMotion::Tangent& t = lm.tangent;
  const double psid = lm.psid, psid2 = psid * psid, dpsid2 = 2.0 * psid * t.dpsid;
  FrameLoads df;
  df.along_x = in.mass * dbeta.x() - dgamma * lm.v - gamma * t.dv - dpsid2 * in.first -
               2.0 * (t.dpsid * lm.vd + psid * t.dvd);
  df.along_y =
      in.mass * dbeta.y() + dgamma * in.first - dpsid2 * lm.v - psid2 * t.dv + dshape_alpha;
  const double dxwy = dbeta.y() * in.first + dgamma * in.second - dpsid2 * lm.xv -
                      psid2 * t.dxv + dfirst_shape_alpha;
  const double dvwx = dbeta.x() * lm.v + beta.x() * t.dv - dgamma * lm.vv - gamma * t.dvv -
                      dpsid2 * lm.xv - psid2 * t.dxv - 2.0 * (t.dpsid * lm.vvd + psid * t.dvvd);
  df.turning = dxwy - dvwx;
  return df;
}

// Link i's share of one direction: δB_i (into data.frame_dB), δbias and the moments' δ (into
// lm.tangent), and −δ(M_ff w + Σ m L_fᵀ w_p) accumulated into data.tangent_rhs.
void tangentLinkRows(const FlexibleChainModel& model, FlexibleChainData& data, int i,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                     const Eigen::Ref<const Eigen::VectorXd>& phid, const Direction& d,
                     double dpsi, double dpsid, const Eigen::Vector2d& da_origin) {
  const int n = model.nq();
  const LinkInertia& in = model.linkInertia(i);
  LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
  const int offset = model.elasticOffset(i), count = model.elasticCount(i);
  const int cols = offset + count, active = n + cols;
  const double* g = model.frameAngleGradient(i).data();
  LinkMotion::Tangent& t = lm.tangent;
  t.dbias = lm.R.transpose() * da_origin + dpsi * Eigen::Vector2d(lm.bias.y(), -lm.bias.x());
  t.dpsid = dpsid;

  // Column by column (the rows are a few entries long; Eigen's expressions would cost more than
  // the arithmetic): δB = Rᵀ δJ − δψ S B (S [a; b] = [−b; a]) into data.frame_dB, and the sums
  // over it the rows below need, δβ = δB_q q̈ + B_q δq̈ + δbias, δγ = ∂ψ/∂q δq̈ and
  // δV w = (δB_x·w, δB_y·w) over the elastic columns.
  const Eigen::Index stride = data.frame_B.outerStride();
  const double* B = data.frame_B.data() + 2 * i;
  double* dB = data.frame_dB.data() + 2 * i;
  const double* dJ = data.frame_dJ.data();
  const Eigen::Matrix2d& R = lm.R;
  const auto turnBack = [&](int c) {
    const double* b = B + c * stride;
    double* db = dB + c * stride;
    db[0] = R(0, 0) * dJ[2 * c] + R(1, 0) * dJ[2 * c + 1] + dpsi * b[1];
    db[1] = R(0, 1) * dJ[2 * c] + R(1, 1) * dJ[2 * c + 1] - dpsi * b[0];
  };
  Eigen::Vector2d dbeta = t.dbias;
  double dgamma = 0.0;
  for (int c = 0; c < n; ++c) {
    turnBack(c);
    const double *b = B + c * stride, *db = dB + c * stride;
    dbeta.x() += db[0] * qdd[c] + b[0] * d.dqdd[c];
    dbeta.y() += db[1] * qdd[c] + b[1] * d.dqdd[c];
    dgamma += g[c] * d.dqdd[c];
  }
  const double* w = data.tangent_w.data();
  Eigen::Vector3d dVw = Eigen::Vector3d::Zero();
  for (int c = n; c < active; ++c) {
    turnBack(c);
    dVw.x() += dB[c * stride] * w[c - n];
    dVw.y() += dB[c * stride + 1] * w[c - n];
  }

  // The moments' δ in one pass over the link's c elastic coordinates (δΦ_i, δΦ̇_i), with
  // dP = Σ m NᵀN δΦ_i; P = Σ m NᵀN Φ_i from the value pass.
  const double* dphi_i = d.dphi.data() + offset;
  const double* dphid_i = d.dphid.data() + offset;
  const double* phid_i = phid.data() + offset;
  const double* P = data.link_shape_phi.col(i).data();
  double* dP = data.shape_dphi.data();
  t.dv = t.dvd = t.dvv = t.dvvd = t.dxv = 0.0;
  for (int r = 0; r < count; ++r) {
    double sum = 0.0;
    for (int c = 0; c < count; ++c) sum += in.shape_shape(r, c) * dphi_i[c];
    dP[r] = sum;
    t.dv += in.shape[r] * dphi_i[r];
    t.dvd += in.shape[r] * dphid_i[r];
    t.dvv += 2.0 * P[r] * dphi_i[r];
    t.dvvd += dphid_i[r] * P[r] + phid_i[r] * sum;
    t.dxv += in.first_shape[r] * dphi_i[r];
  }

  // −δM_ff w (w = Φ̈ + α Φ̇), from δ(Vᵀ C V) and the cross blocks (δ(Σ m NᵀN) = 0):
  // δC V w + C δV w (δC: the v and v² entries).
  const Eigen::Vector3d& CVw = lm.CVw;
  const Eigen::Vector3d inner(-t.dv * lm.Vw[2], 0.0, -t.dv * lm.Vw[0] + t.dvv * lm.Vw[2]);
  const Eigen::Vector3d inner_total = inner + lm.C * dVw;
  // −δ(Σ m L_fᵀ w_p) of the Φ̈ pass (ζ = [q̈; 0]).
  const FrameLoads df = frameLoadsTangent(in, lm, lm.beta, lm.gamma, dbeta, dgamma, 0.0, 0.0);

  // Both parts in one pass over the elastic columns: the δB terms with the loads they multiply
  // (C V w of the mass part, the Φ̈ pass's loads), the B and ∂ψ/∂z terms with their δ factors.
  const double on_dBx = CVw[0] + lm.loads[0], on_dBy = CVw[1] + lm.shape_w + lm.loads[1];
  const double on_Bx = inner_total[0] + df.along_x, on_By = inner_total[1] + df.along_y;
  const double on_g = inner_total[2] + df.turning;
  double* rhs = data.tangent_rhs.data();
  for (int c = n; c < active; ++c) {
    const double *b = B + c * stride, *db = dB + c * stride;
    rhs[c - n] -= on_dBx * db[0] + on_dBy * db[1] + on_Bx * b[0] + on_By * b[1] + on_g * g[c];
  }
  const double psid2 = lm.psid * lm.psid, dpsid2 = 2.0 * lm.psid * dpsid;
  const double on_shape = dVw[1] + dbeta.y();
  double* rhs_i = rhs + offset;
  for (int r = 0; r < count; ++r) {
    rhs_i[r] -= on_shape * in.shape[r] + dgamma * in.first_shape[r] - dpsid2 * P[r] - psid2 * dP[r];
  }
}

// δ of the next link's origin Jacobian and bias (the tip of link i), from δB_i:
// δJ_tip = R (δB + (S δu) ∂ψ/∂z) + δψ S J_tip, δu = (0, δv_tip).
void tangentTip(const FlexibleChainModel& model, FlexibleChainData& data, int i,
                const Direction& d, double dpsi, double dpsid, Eigen::Vector2d& da_origin) {
  const int n = model.nq();
  const LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
  const int active = n + model.elasticOffset(i) + model.elasticCount(i);
  const Eigen::RowVectorXd& g = model.frameAngleGradient(i);
  const auto& tip = model.tipDisplacement(i);
  const double dv_tip = tip.dot(d.dphi), dvd_tip = tip.dot(d.dphid);
  // Column by column, as tangentLinkRows() (S [a; b] = [−b; a]).
  const Eigen::Index stride = data.frame_B.outerStride();
  const double* dB = data.frame_dB.data() + 2 * i;
  const double* J_next = data.frame_J.data() + 2 * (i + 1);
  double* dJ = data.frame_dJ.data();
  const Eigen::Matrix2d& R = lm.R;
  const double tip_x = dv_tip * R(0, 0), tip_y = dv_tip * R(1, 0);
  for (int c = 0; c < active; ++c) {
    const double *db = dB + c * stride, *j = J_next + c * stride;
    dJ[2 * c] = R(0, 0) * db[0] + R(0, 1) * db[1] - tip_x * g[c] - dpsi * j[1];
    dJ[2 * c + 1] = R(1, 0) * db[0] + R(1, 1) * db[1] - tip_y * g[c] + dpsi * j[0];
  }
  const Eigen::Vector2d Ru = lm.R * lm.tip, Rx = lm.R.col(0);
  const Eigen::Vector2d SRu(-Ru.y(), Ru.x()), SRx(-Rx.y(), Rx.x());
  const double psid = lm.psid;
  da_origin -= (2.0 * psid * dpsid) * Ru + (psid * psid) * (dpsi * SRu + dv_tip * lm.R.col(1)) +
               (2.0 * (dpsid * lm.tip_vd + psid * dvd_tip)) * Rx +
               (2.0 * psid * lm.tip_vd * dpsi) * SRx;
}

// δτ of jointTorques() along the direction whose sweep just ran (δB_i, lm.tangent), with
// δz̈ = data.tangent_zdd = (δq̈, δΦ̈).
void tangentJointTorques(const FlexibleChainModel& model, FlexibleChainData& data,
                         Eigen::Ref<Eigen::VectorXd> dtau) {
  const int n = model.nq();
  const auto& dzdd = data.tangent_zdd;
  dtau.noalias() = model.rotaryMass().topRows(n) * dzdd;
  for (int i = 0; i < n; ++i) {
    const LinkInertia& in = model.linkInertia(i);
    const LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
    const int offset = model.elasticOffset(i), count = model.elasticCount(i);
    const int active = n + offset + count;
    const Eigen::RowVectorXd& g = model.frameAngleGradient(i);
    const auto B = data.frame_B.block<2, Eigen::Dynamic>(2 * i, 0, 2, active);
    const auto dB = data.frame_dB.block<2, Eigen::Dynamic>(2 * i, 0, 2, active);
    const Eigen::Vector2d dbeta =
        dB * data.zdd.head(active) + B * dzdd.head(active) + lm.tangent.dbias;
    const double dgamma = g.head(active).dot(dzdd.head(active));
    const auto dalpha = dzdd.segment(n + offset, count);
    const FrameLoads df =
        frameLoadsTangent(in, lm, lm.torque_beta, lm.torque_gamma, dbeta, dgamma,
                          in.shape.dot(dalpha), in.first_shape.dot(dalpha));
    const Eigen::Vector3d& f = lm.torque_loads;
    dtau.noalias() += (df.along_x * B.row(0).head(n) + f[0] * dB.row(0).head(n) +
                       df.along_y * B.row(1).head(n) + f[1] * dB.row(1).head(n) +
                       df.turning * g.head(n))
                          .transpose();
  }
}

}  // namespace

void prescribedMotionTangentFromMoments(
    const FlexibleChainModel& model, FlexibleChainData& data,
    const Eigen::Ref<const Eigen::VectorXd>& qdd, const Eigen::Ref<const Eigen::VectorXd>& phid,
    const Eigen::Ref<const Eigen::VectorXd>& phidd,
    const Eigen::Ref<const Eigen::MatrixXd>& dq, const Eigen::Ref<const Eigen::MatrixXd>& dqd,
    const Eigen::Ref<const Eigen::MatrixXd>& dqdd, const Eigen::Ref<const Eigen::MatrixXd>& dphi,
    const Eigen::Ref<const Eigen::MatrixXd>& dphid, Eigen::Ref<Eigen::MatrixXd> dphidd,
    Eigen::Ref<Eigen::MatrixXd> dtau) {
  const int n = model.nq();
  const int nf = model.nf();
  const auto& p = model.params();
  const bool torques = dtau.cols() > 0;
  if (torques && (dtau.rows() != n || dtau.cols() != dphidd.cols())) {
    throw std::invalid_argument(
        "prescribedMotionTangentFromMoments: dtau expected " + std::to_string(n) + " x " +
        std::to_string(dphidd.cols()) + " or no columns, got " + std::to_string(dtau.rows()) +
        " x " + std::to_string(dtau.cols()));
  }
  // w = Φ̈ + α Φ̇: δM_ff multiplies both the acceleration and the mass-proportional damping.
  data.tangent_w = phidd + p.damping_alpha * phid;
  prepareTangents(model, data);
  if (torques) {
    data.zdd << qdd, phidd;
    for (int i = 0; i < n; ++i) torqueLoads(model, data, i);  // the τ pass's loads at z̈
  }
  for (Eigen::Index j = 0; j < dphidd.cols(); ++j) {
    const Direction d{dq.col(j), dqd.col(j), dqdd.col(j), dphi.col(j), dphid.col(j)};
    data.tangent_rhs.setZero();
    data.frame_dJ.setZero();
    Eigen::Vector2d da_origin = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; ++i) {
      const double* g = model.frameAngleGradient(i).data();
      double dpsi = 0.0, dpsid = 0.0;
      for (int c = 0; c < n; ++c) {
        dpsi += g[c] * d.dq[c];
        dpsid += g[c] * d.dqd[c];
      }
      for (int c = 0; c < nf; ++c) {
        dpsi += g[n + c] * d.dphi[c];
        dpsid += g[n + c] * d.dphid[c];
      }
      tangentLinkRows(model, data, i, qdd, phid, d, dpsi, dpsid, da_origin);
      if (i + 1 < n) tangentTip(model, data, i, d, dpsi, dpsid, da_origin);
    }
    // −M_fq δq̈ − K (δΦ + β δΦ̇) by columns (Eigen's general products cost more at these sizes).
    const Eigen::MatrixXd& rotary = model.rotaryMass();
    double* rhs = data.tangent_rhs.data();
    for (int c = 0; c < n; ++c) {
      const double* column = rotary.col(c).data() + n;
      for (int r = 0; r < nf; ++r) rhs[r] -= column[r] * d.dqdd[c];
    }
    double* step = data.tangent_step.data();
    for (int c = 0; c < nf; ++c) step[c] = d.dphi[c] + p.damping_beta * d.dphid[c];
    subtractStiffnessProduct(model, step, rhs);
    if (p.damping_alpha > 0.0) {
      data.tangent_rhs.noalias() -= p.damping_alpha * (data.M_ff * d.dphid);
    }
    solveWithFactor(data.llt_ff, data.tangent_rhs);
    dphidd.col(j) = data.tangent_rhs;
    if (torques) {
      data.tangent_zdd << d.dqdd, data.tangent_rhs;
      tangentJointTorques(model, data, dtau.col(j));
    }
  }
}

}  // namespace flexplan::detail
