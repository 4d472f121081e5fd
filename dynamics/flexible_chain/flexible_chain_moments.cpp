#include "dynamics/flexible_chain/flexible_chain_moments.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "dynamics/flexible_chain/flexible_chain_kinematics.hpp"

namespace flexplan::detail {
namespace {

using LinkInertia = FlexibleChainModel::LinkInertia;
using LinkMotion = FlexibleChainData::LinkMotion;

// Eigen arrays over the `lanes` entries of one row of direction-fastest data: fixed-size W gives
// Eigen's own packet code without alias checks or remainders, W = 0 a run-time width.
template <int W>
using LaneMap = Eigen::Map<Eigen::Array<double, (W > 0 ? W : Eigen::Dynamic), 1>>;
template <int W>
using ConstLaneMap = Eigen::Map<const Eigen::Array<double, (W > 0 ? W : Eigen::Dynamic), 1>>;

// X := (L Lᵀ)⁻¹ X with L the factor in llt (its lower triangle), for `lanes` right-hand sides
// stored direction-fastest (entry (k, j) at j + lanes k), column by column of L. At nf up to a
// few dozen Eigen's blocked triangular solves cost more than this arithmetic.
template <int W>
void solveWithFactor(const Eigen::LLT<Eigen::MatrixXd>& llt, double* x, int lanes) {
  const Eigen::MatrixXd& L = llt.matrixLLT();
  const Eigen::Index n = L.rows();
  for (Eigen::Index k = 0; k < n; ++k) {
    const double* column = L.col(k).data();
    LaneMap<W> xk(x + k * lanes, lanes);
    xk /= column[k];
    for (Eigen::Index i = k + 1; i < n; ++i) LaneMap<W>(x + i * lanes, lanes) -= column[i] * xk;
  }
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    const double* column = L.col(k).data();
    LaneMap<W> xk(x + k * lanes, lanes);
    for (Eigen::Index i = k + 1; i < n; ++i) xk -= column[i] * LaneMap<W>(x + i * lanes, lanes);
    xk /= column[k];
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
  solveWithFactor<1>(data.llt_ff, phidd.data(), 1);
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

// prescribedMotionTangentFromMoments() runs its d directions together, link by link: every
// per-direction quantity is stored direction-fastest (entry (k, j) at j + d k) in
// data.tangent_batch, so that each configuration-dependent coefficient is loaded once for all d
// directions and the innermost loops run over the directions.
using Batch = FlexibleChainData::TangentBatch;

// The fields kept per link (Batch::link, read again by δτ) and the current link's sums
// (Batch::work; δa, the origin bias's δ, carries over from link to link), d entries each.
enum LinkField { kDbiasX, kDbiasY, kDpsid, kDv, kDvd, kDvv, kDvvd, kDxv, kLinkFields };
enum WorkField {
  kDpsi,
  kDbetaX,
  kDbetaY,
  kDgamma,
  kDVwX,
  kDVwY,
  kDaX,
  kDaY,
  kFx,
  kFy,
  kFg,
  kOnShape,
  kDpsid2,
  kDvTip,
  kDvdTip,
  kWorkFields
};
static_assert(kDaY == kDaX + 1, "tipTangents() updates δa as the two fields from kDaX on");

// Sets the batch up for `directions` directions in lanes rounded up to a multiple of 4 (the
// padding lanes hold zero directions). The buffers only grow: a workspace that alternates
// between the sensitivities' directions and the Newton Jacobian's 2 nf allocates once.
void sizeBatch(const FlexibleChainModel& model, Batch& b, int directions) {
  b.directions = directions;
  b.lanes = (directions + 3) / 4 * 4;
  if (b.lanes <= b.capacity) return;
  const int n = model.nq(), nf = model.nf(), nz = model.nz();
  int widest = 0;
  for (int i = 0; i < n; ++i) widest = std::max(widest, model.elasticCount(i));
  const int d = b.capacity = b.lanes;
  for (Eigen::VectorXd* v : {&b.dq, &b.dqd, &b.dqdd}) v->resize(d * n);
  for (Eigen::VectorXd* v : {&b.dphi, &b.dphid, &b.rhs, &b.step}) v->resize(d * nf);
  b.dJ.resize(d * 2 * nz);
  b.dB.resize(d * 2 * nz * n);
  b.link.resize(d * kLinkFields * n);
  b.work.resize(d * kWorkFields);
  b.dP.resize(d * widest);
}

// x (rows x directions) into the batch layout, zero in the padding lanes.
void gather(const Eigen::Ref<const Eigen::MatrixXd>& x, int lanes, Eigen::VectorXd& to) {
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    for (Eigen::Index j = 0; j < lanes; ++j) to[j + lanes * k] = j < x.cols() ? x(k, j) : 0.0;
  }
}

// The lane count of a kernel: W when the dispatch fixed it at compile time (the innermost loops
// then unroll without remainders), else the batch's.
template <int W>
int lanesOf(const Batch& b) {
  return W > 0 ? W : b.lanes;
}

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

// One direction's δ of link i's bias, ψ̇ and moments (gathered from Batch::link).
struct LinkTangent {
  double dbias_x, dbias_y, dpsid, dv, dvd, dvv, dvvd, dxv;
};
LinkTangent linkTangent(const Batch& b, int i, int j) {
  const int d = b.lanes;
  const double* f = b.link.data() + i * kLinkFields * d + j;
  return {f[kDbiasX * d], f[kDbiasY * d], f[kDpsid * d], f[kDv * d],
          f[kDvd * d],    f[kDvv * d],    f[kDvvd * d],  f[kDxv * d]};
}

// δ(frameLoads()) along one direction from δβ, δγ, the moments' δ (t) and δ(Σ m N α),
// δ(Σ m x N α) (both 0 in the Φ̈ pass, where ζ = [q̈; 0]).
FrameLoads frameLoadsTangent(const LinkInertia& in, const LinkMotion& lm, const LinkTangent& t,
                             const Eigen::Vector2d& beta, double gamma,
                             const Eigen::Vector2d& dbeta, double dgamma, double dshape_alpha,
                             double dfirst_shape_alpha) {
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

// δψ_i (work) and δψ̇_i (link) of every direction: ∂ψ_i/∂z · (δq, δΦ) and (δq̇, δΦ̇).
template <int W>
void frameAngleTangents(const FlexibleChainModel& model, Batch& b, int i) {
  const int n = model.nq(), nf = model.nf(), d = lanesOf<W>(b);
  const double* g = model.frameAngleGradient(i).data();
  double* dpsi = b.work.data() + kDpsi * d;
  double* dpsid = b.link.data() + (i * kLinkFields + kDpsid) * d;
  LaneMap<W> psi(dpsi, d), psid(dpsid, d);
  psi.setZero();
  psid.setZero();
  const auto add = [&](const double* x, const double* xd, double gc) {
    psi += gc * ConstLaneMap<W>(x, d);
    psid += gc * ConstLaneMap<W>(xd, d);
  };
  for (int c = 0; c < n; ++c) add(b.dq.data() + c * d, b.dqd.data() + c * d, g[c]);
  for (int c = 0; c < nf; ++c) add(b.dphi.data() + c * d, b.dphid.data() + c * d, g[n + c]);
}

// Link i's δbias (link), δB_i (Batch::dB) from the origin's δJ and δa, and the sums the rows
// need (work): δB = Rᵀ δJ − δψ S B (S [a; b] = [−b; a]), δβ = δB_q q̈ + B_q δq̈ + δbias,
// δγ = ∂ψ/∂q δq̈ and δV w = (δB_x·w, δB_y·w) over the elastic columns.
template <int W>
void frameRowTangents(const FlexibleChainModel& model, FlexibleChainData& data, int i,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  Batch& b = data.tangent_batch;
  const int n = model.nq(), d = lanesOf<W>(b);
  const LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
  const int active = n + model.elasticOffset(i) + model.elasticCount(i);
  const double* g = model.frameAngleGradient(i).data();
  const Eigen::Matrix2d& R = lm.R;
  const Eigen::Index stride = data.frame_B.outerStride();
  const double* B = data.frame_B.data() + 2 * i;
  double* dB = b.dB.data() + 2 * model.nz() * d * i;
  double* w = b.work.data();
  double* link = b.link.data() + i * kLinkFields * d;
  const double* dpsi = w + kDpsi * d;
  double *dbeta_x = w + kDbetaX * d, *dbeta_y = w + kDbetaY * d, *dgamma = w + kDgamma * d;
  double *dVw_x = w + kDVwX * d, *dVw_y = w + kDVwY * d;
  {
    const ConstLaneMap<W> ax(w + kDaX * d, d), ay(w + kDaY * d, d), psi(dpsi, d);
    LaneMap<W> dbias_x(link + kDbiasX * d, d), dbias_y(link + kDbiasY * d, d);
    dbias_x = R(0, 0) * ax + R(1, 0) * ay + psi * lm.bias.y();
    dbias_y = R(0, 1) * ax + R(1, 1) * ay - psi * lm.bias.x();
    LaneMap<W>(dbeta_x, d) = dbias_x;
    LaneMap<W>(dbeta_y, d) = dbias_y;
    for (double* zero : {dgamma, dVw_x, dVw_y}) LaneMap<W>(zero, d).setZero();
  }
  for (int c = 0; c < active; ++c) {
    const double b0 = B[c * stride], b1 = B[c * stride + 1];
    const double* dJx = b.dJ.data() + 2 * c * d;
    const double* dJy = dJx + d;
    LaneMap<W> db0(dB + 2 * c * d, d), db1(dB + (2 * c + 1) * d, d);
    const ConstLaneMap<W> Jx(dJx, d), Jy(dJy, d), psi(dpsi, d);
    db0 = R(0, 0) * Jx + R(1, 0) * Jy + psi * b1;
    db1 = R(0, 1) * Jx + R(1, 1) * Jy - psi * b0;
    if (c < n) {
      const ConstLaneMap<W> dqdd(b.dqdd.data() + c * d, d);
      LaneMap<W>(dbeta_x, d) += db0 * qdd[c] + b0 * dqdd;
      LaneMap<W>(dbeta_y, d) += db1 * qdd[c] + b1 * dqdd;
      LaneMap<W>(dgamma, d) += g[c] * dqdd;
    } else {
      const double wc = data.tangent_w[c - n];
      LaneMap<W>(dVw_x, d) += db0 * wc;
      LaneMap<W>(dVw_y, d) += db1 * wc;
    }
  }
}

// The moments' δ over the link's c elastic coordinates (δΦ_i, δΦ̇_i) into Batch::link, with
// dP = Σ m NᵀN δΦ_i into Batch::dP; P = Σ m NᵀN Φ_i from the value pass.
template <int W>
void momentTangents(const FlexibleChainModel& model, FlexibleChainData& data, int i,
                    const Eigen::Ref<const Eigen::VectorXd>& phid) {
  Batch& b = data.tangent_batch;
  const int d = lanesOf<W>(b);
  const LinkInertia& in = model.linkInertia(i);
  const int offset = model.elasticOffset(i), count = model.elasticCount(i);
  const double* P = data.link_shape_phi.col(i).data();
  double* link = b.link.data() + i * kLinkFields * d;
  double *dv = link + kDv * d, *dvd = link + kDvd * d, *dvv = link + kDvv * d;
  double *dvvd = link + kDvvd * d, *dxv = link + kDxv * d;
  for (int j = 0; j < d; ++j) dv[j] = dvd[j] = dvv[j] = dvvd[j] = dxv[j] = 0.0;
  for (int r = 0; r < count; ++r) {
    LaneMap<W> dP(b.dP.data() + r * d, d);
    dP.setZero();
    for (int c = 0; c < count; ++c) {
      dP += in.shape_shape(r, c) * ConstLaneMap<W>(b.dphi.data() + (offset + c) * d, d);
    }
    const ConstLaneMap<W> dphi(b.dphi.data() + (offset + r) * d, d);
    const ConstLaneMap<W> dphid(b.dphid.data() + (offset + r) * d, d);
    const double shape = in.shape[r], first_shape = in.first_shape[r];
    const double p = P[r], phid_r = phid[offset + r];
    LaneMap<W>(dv, d) += shape * dphi;
    LaneMap<W>(dvd, d) += shape * dphid;
    LaneMap<W>(dvv, d) += 2.0 * p * dphi;
    LaneMap<W>(dvvd, d) += dphid * p + phid_r * dP;
    LaneMap<W>(dxv, d) += first_shape * dphi;
  }
}

// Link i's −δ(M_ff w + Σ m L_fᵀ w_p) into Batch::rhs (w = Φ̈ + α Φ̇; δ(Σ m NᵀN) = 0): the mass
// part δC V w + C δV w (δC: the v and v² entries) and the Φ̈ pass's loads (ζ = [q̈; 0]). First
// each direction's factors of B_x, B_y, ∂ψ/∂z and of the link's own rows, then one pass over the
// elastic columns: the δB terms with the loads they multiply, the B and ∂ψ/∂z terms with theirs.
template <int W>
void linkRowTangents(const FlexibleChainModel& model, FlexibleChainData& data, int i) {
  Batch& b = data.tangent_batch;
  const int n = model.nq(), d = lanesOf<W>(b);
  const LinkInertia& in = model.linkInertia(i);
  const LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
  const int offset = model.elasticOffset(i), count = model.elasticCount(i);
  const int active = n + offset + count;
  double* w = b.work.data();
  const double* link = b.link.data() + i * kLinkFields * d;
  const auto field = [&](const double* base, int f) { return ConstLaneMap<W>(base + f * d, d); };
  const auto dv = field(link, kDv), dvd = field(link, kDvd), dvv = field(link, kDvv);
  const auto dvvd = field(link, kDvvd), dxv = field(link, kDxv), dpsid = field(link, kDpsid);
  const auto dbx = field(w, kDbetaX), dby = field(w, kDbetaY), dgamma = field(w, kDgamma);
  const auto dVwx = field(w, kDVwX), dVwy = field(w, kDVwY);
  const double psid = lm.psid, psid2 = psid * psid, gamma = lm.gamma;
  const Eigen::Matrix3d& C = lm.C;
  const Eigen::Vector3d& Vw = lm.Vw;
  LaneMap<W>(w + kDpsid2 * d, d) = 2.0 * psid * dpsid;
  const auto dpsid2 = field(w, kDpsid2);
  // frameLoadsTangent() of the Φ̈ pass (β, γ of the value pass; δ(Σ m N α) = 0) plus the mass
  // part δC V w + C δV w (δV w = (δV_x w, δV_y w, 0)), lane by lane.
  LaneMap<W>(w + kFx * d, d) = (-dv * Vw[2] + (C(0, 0) * dVwx + C(0, 1) * dVwy)) +
                               (in.mass * dbx - dgamma * lm.v - gamma * dv - dpsid2 * in.first -
                                2.0 * (dpsid * lm.vd + psid * dvd));
  LaneMap<W>(w + kFy * d, d) = (C(1, 0) * dVwx + C(1, 1) * dVwy) +
                               (in.mass * dby + dgamma * in.first - dpsid2 * lm.v - psid2 * dv);
  LaneMap<W>(w + kFg * d, d) =
      (-dv * Vw[0] + dvv * Vw[2] + (C(2, 0) * dVwx + C(2, 1) * dVwy)) +
      ((dby * in.first + dgamma * in.second - dpsid2 * lm.xv - psid2 * dxv) -
       (dbx * lm.v + lm.beta.x() * dv - dgamma * lm.vv - gamma * dvv - dpsid2 * lm.xv -
        psid2 * dxv - 2.0 * (dpsid * lm.vvd + psid * dvvd)));
  LaneMap<W>(w + kOnShape * d, d) = dVwy + dby;
  const double *fx = w + kFx * d, *fy = w + kFy * d, *fg = w + kFg * d;
  const double* on_shape = w + kOnShape * d;
  const double on_dBx = lm.CVw[0] + lm.loads[0], on_dBy = lm.CVw[1] + lm.shape_w + lm.loads[1];
  const double* g = model.frameAngleGradient(i).data();
  const Eigen::Index stride = data.frame_B.outerStride();
  const double* B = data.frame_B.data() + 2 * i;
  const double* dB = b.dB.data() + 2 * model.nz() * d * i;
  for (int c = n; c < active; ++c) {
    const double b0 = B[c * stride], b1 = B[c * stride + 1], gc = g[c];
    const ConstLaneMap<W> db0(dB + 2 * c * d, d), db1(dB + (2 * c + 1) * d, d);
    LaneMap<W>(b.rhs.data() + (c - n) * d, d) -=
        on_dBx * db0 + on_dBy * db1 + ConstLaneMap<W>(fx, d) * b0 + ConstLaneMap<W>(fy, d) * b1 +
        ConstLaneMap<W>(fg, d) * gc;
  }
  for (int r = 0; r < count; ++r) {
    const double shape = in.shape[r], first_shape = in.first_shape[r];
    const double p = data.link_shape_phi(r, i);
    LaneMap<W>(b.rhs.data() + (offset + r) * d, d) -=
        ConstLaneMap<W>(on_shape, d) * shape + dgamma * first_shape - dpsid2 * p -
        psid2 * ConstLaneMap<W>(b.dP.data() + r * d, d);
  }
}

// δ of the next link's origin Jacobian (Batch::dJ) and bias (work δa) at the tip of link i,
// from δB_i: δJ_tip = R (δB + (S δu) ∂ψ/∂z) + δψ S J_tip, δu = (0, δv_tip).
template <int W>
void tipTangents(const FlexibleChainModel& model, FlexibleChainData& data, int i) {
  Batch& b = data.tangent_batch;
  const int n = model.nq(), d = lanesOf<W>(b);
  const LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
  const int active = n + model.elasticOffset(i) + model.elasticCount(i);
  const double* g = model.frameAngleGradient(i).data();
  const auto& tip = model.tipDisplacement(i);
  double* w = b.work.data();
  double *dv_tip = w + kDvTip * d, *dvd_tip = w + kDvdTip * d;
  for (int j = 0; j < d; ++j) dv_tip[j] = dvd_tip[j] = 0.0;
  for (Eigen::Index k = 0; k < tip.count(); ++k) {
    const double coefficient = tip.coefficients[k];
    LaneMap<W>(dv_tip, d) += coefficient * ConstLaneMap<W>(b.dphi.data() + (tip.start + k) * d, d);
    LaneMap<W>(dvd_tip, d) +=
        coefficient * ConstLaneMap<W>(b.dphid.data() + (tip.start + k) * d, d);
  }
  const Eigen::Matrix2d& R = lm.R;
  const double* dpsi = w + kDpsi * d;
  const Eigen::Index stride = data.frame_J.outerStride();
  const double* J_next = data.frame_J.data() + 2 * (i + 1);
  const double* dB = b.dB.data() + 2 * model.nz() * d * i;
  for (int c = 0; c < active; ++c) {
    const double j0 = J_next[c * stride], j1 = J_next[c * stride + 1], gc = g[c];
    const ConstLaneMap<W> db0(dB + 2 * c * d, d), db1(dB + (2 * c + 1) * d, d);
    const ConstLaneMap<W> tip_v(dv_tip, d), psi(dpsi, d);
    LaneMap<W>(b.dJ.data() + 2 * c * d, d) =
        R(0, 0) * db0 + R(0, 1) * db1 - tip_v * R(0, 0) * gc - psi * j1;
    LaneMap<W>(b.dJ.data() + (2 * c + 1) * d, d) =
        R(1, 0) * db0 + R(1, 1) * db1 - tip_v * R(1, 0) * gc + psi * j0;
  }
  const Eigen::Vector2d Ru = R * lm.tip, Rx = R.col(0);
  const Eigen::Vector2d SRu(-Ru.y(), Ru.x()), SRx(-Rx.y(), Rx.x());
  const double psid = lm.psid;
  const double* dpsid = b.link.data() + (i * kLinkFields + kDpsid) * d;
  const ConstLaneMap<W> psid_d(dpsid, d), psi(dpsi, d), tip_v(dv_tip, d), tip_vd(dvd_tip, d);
  for (int e = 0; e < 2; ++e) {
    LaneMap<W>(w + (kDaX + e) * d, d) -= (2.0 * psid * psid_d) * Ru[e] +
                                         (psid * psid) * (psi * SRu[e] + tip_v * R(e, 1)) +
                                         (2.0 * (psid_d * lm.tip_vd + psid * tip_vd)) * Rx[e] +
                                         (2.0 * psid * lm.tip_vd * psi) * SRx[e];
  }
}

// −M_fq δq̈ − K (δΦ + β δΦ̇) − α M_ff δΦ̇ into Batch::rhs (K link block by link block).
template <int W>
void constantMatrixTangents(const FlexibleChainModel& model, FlexibleChainData& data) {
  Batch& b = data.tangent_batch;
  const int n = model.nq(), nf = model.nf(), d = lanesOf<W>(b);
  const auto& p = model.params();
  double* rhs = b.rhs.data();
  for (int c = 0; c < n; ++c) {
    const double* column = model.rotaryMass().col(c).data() + n;
    const ConstLaneMap<W> dqdd(b.dqdd.data() + c * d, d);
    for (int r = 0; r < nf; ++r) LaneMap<W>(rhs + r * d, d) -= column[r] * dqdd;
  }
  double* step = b.step.data();
  for (int k = 0; k < d * nf; ++k) step[k] = b.dphi[k] + p.damping_beta * b.dphid[k];
  const Eigen::MatrixXd& K = model.stiffness();
  for (int i = 0; i < n; ++i) {
    const int first = model.elasticOffset(i), end = first + model.elasticCount(i);
    for (int c = first; c < end; ++c) {
      const double* column = K.col(c).data();
      const ConstLaneMap<W> step_c(step + c * d, d);
      for (int r = first; r < end; ++r) LaneMap<W>(rhs + r * d, d) -= column[r] * step_c;
    }
  }
  if (!(p.damping_alpha > 0.0)) return;
  for (int c = 0; c < nf; ++c) {
    const double* column = data.M_ff.col(c).data();
    const ConstLaneMap<W> dphid(b.dphid.data() + c * d, d);
    for (int r = 0; r < nf; ++r) {
      LaneMap<W>(rhs + r * d, d) -= p.damping_alpha * column[r] * dphid;
    }
  }
}

// The forward sweep of every direction's δ over the links, the constant-matrix terms and the
// solve: Batch::rhs = δΦ̈.
template <int W>
void tangentSweep(const FlexibleChainModel& model, FlexibleChainData& data,
                  const Eigen::Ref<const Eigen::VectorXd>& qdd,
                  const Eigen::Ref<const Eigen::VectorXd>& phid) {
  Batch& b = data.tangent_batch;
  const int n = model.nq(), d = lanesOf<W>(b);
  b.rhs.head(d * model.nf()).setZero();
  b.dJ.head(d * 2 * model.nz()).setZero();  // the base's origin is fixed: δJ_0 = 0, δa_0 = 0
  b.work.segment(kDaX * d, 2 * d).setZero();
  for (int i = 0; i < n; ++i) {
    frameAngleTangents<W>(model, b, i);
    frameRowTangents<W>(model, data, i, qdd);
    momentTangents<W>(model, data, i, phid);
    linkRowTangents<W>(model, data, i);
    if (i + 1 < n) tipTangents<W>(model, data, i);
  }
  constantMatrixTangents<W>(model, data);
  solveWithFactor<W>(data.llt_ff, b.rhs.data(), d);
}

// δτ of jointTorques() along every direction, from δB_i, the link tangents and
// δz̈ = (δq̈, δΦ̈) (Batch::dzdd), into dtau (n x d).
void jointTorqueTangents(const FlexibleChainModel& model, FlexibleChainData& data,
                         Eigen::Ref<Eigen::MatrixXd> dtau) {
  Batch& b = data.tangent_batch;
  const int n = model.nq(), nz = model.nz(), d = b.lanes;
  const Eigen::Index stride = data.frame_B.outerStride();
  for (int j = 0; j < b.directions; ++j) {
    // δz̈_c = δq̈_c for the joints, δΦ̈ (Batch::rhs after the solve) for the elastic coordinates.
    const auto dzdd = [&](int c) { return c < n ? b.dqdd[c * d + j] : b.rhs[(c - n) * d + j]; };
    for (int k = 0; k < n; ++k) {
      double sum = 0.0;
      for (int c = 0; c < nz; ++c) sum += model.rotaryMass()(k, c) * dzdd(c);
      dtau(k, j) = sum;
    }
    for (int i = 0; i < n; ++i) {
      const LinkInertia& in = model.linkInertia(i);
      const LinkMotion& lm = data.link_motion[static_cast<std::size_t>(i)];
      const int offset = model.elasticOffset(i), count = model.elasticCount(i);
      const int active = n + offset + count;
      const double* g = model.frameAngleGradient(i).data();
      const double* B = data.frame_B.data() + 2 * i;
      const double* dB = b.dB.data() + 2 * nz * d * i + j;
      const LinkTangent t = linkTangent(b, i, j);
      Eigen::Vector2d dbeta(t.dbias_x, t.dbias_y);
      double dgamma = 0.0, dshape_alpha = 0.0, dfirst_shape_alpha = 0.0;
      for (int c = 0; c < active; ++c) {
        const double zdd = data.zdd[c];
        dbeta.x() += dB[2 * c * d] * zdd + B[c * stride] * dzdd(c);
        dbeta.y() += dB[(2 * c + 1) * d] * zdd + B[c * stride + 1] * dzdd(c);
        dgamma += g[c] * dzdd(c);
      }
      for (int r = 0; r < count; ++r) {
        dshape_alpha += in.shape[r] * dzdd(n + offset + r);
        dfirst_shape_alpha += in.first_shape[r] * dzdd(n + offset + r);
      }
      const FrameLoads df = frameLoadsTangent(in, lm, t, lm.torque_beta, lm.torque_gamma, dbeta,
                                              dgamma, dshape_alpha, dfirst_shape_alpha);
      const Eigen::Vector3d& f = lm.torque_loads;
      for (int k = 0; k < n; ++k) {
        dtau(k, j) += df.along_x * B[k * stride] + f[0] * dB[2 * k * d] +
                      df.along_y * B[k * stride + 1] + f[1] * dB[(2 * k + 1) * d] +
                      df.turning * g[k];
      }
    }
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
  const auto d = static_cast<int>(dphidd.cols());
  const bool torques = dtau.cols() > 0;
  if (torques && (dtau.rows() != n || dtau.cols() != dphidd.cols())) {
    throw std::invalid_argument(
        "prescribedMotionTangentFromMoments: dtau expected " + std::to_string(n) + " x " +
        std::to_string(dphidd.cols()) + " or no columns, got " + std::to_string(dtau.rows()) +
        " x " + std::to_string(dtau.cols()));
  }
  if (d == 0) return;
  Batch& b = data.tangent_batch;
  sizeBatch(model, b, d);
  // w = Φ̈ + α Φ̇: δM_ff multiplies both the acceleration and the mass-proportional damping.
  data.tangent_w = phidd + model.params().damping_alpha * phid;
  prepareTangents(model, data);
  if (torques) {
    data.zdd << qdd, phidd;
    for (int i = 0; i < n; ++i) torqueLoads(model, data, i);  // the τ pass's loads at z̈
  }
  gather(dq, b.lanes, b.dq), gather(dqd, b.lanes, b.dqd), gather(dqdd, b.lanes, b.dqdd);
  gather(dphi, b.lanes, b.dphi), gather(dphid, b.lanes, b.dphid);
  switch (b.lanes) {
    case 4:
      tangentSweep<4>(model, data, qdd, phid);
      break;
    case 8:
      tangentSweep<8>(model, data, qdd, phid);
      break;
    default:
      tangentSweep<0>(model, data, qdd, phid);
  }
  for (int j = 0; j < d; ++j) {
    for (int r = 0; r < nf; ++r) dphidd(r, j) = b.rhs[r * b.lanes + j];
  }
  if (torques) jointTorqueTangents(model, data, dtau);
}

}  // namespace flexplan::detail
