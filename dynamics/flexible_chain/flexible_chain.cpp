#include "dynamics/flexible_chain/flexible_chain.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dynamics/flexible_chain/flexible_chain_kinematics.hpp"
#include "dynamics/flexible_chain/flexible_chain_moments.hpp"

namespace flexplan {
namespace {

// 4-point Gauss–Legendre on [0, 1]: exact for polynomials of degree <= 7.
constexpr double kGaussNodes[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281,
                                   0.9305681557970263};
constexpr double kGaussWeights[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731,
                                     0.1739274225687269};

Eigen::Vector4d hermiteShape(double xi, double l) {
  const double xi2 = xi * xi;
  const double xi3 = xi2 * xi;
  return {1.0 - 3.0 * xi2 + 2.0 * xi3, l * (xi - 2.0 * xi2 + xi3), 3.0 * xi2 - 2.0 * xi3,
          l * (-xi2 + xi3)};
}

Eigen::Matrix4d elementStiffness(double EI, double l) {
  Eigen::Matrix4d k;
  k << 12, 6 * l, -12, 6 * l,               //
      6 * l, 4 * l * l, -6 * l, 2 * l * l,  //
      -12, -6 * l, 12, -6 * l,              //
      6 * l, 2 * l * l, -6 * l, 4 * l * l;
  return k * (EI / (l * l * l));
}

// Up to this many columns a mass-matrix block AᵀA is a plain (lazy) product, not a rank update:
// for the modal model's small blocks the blocked kernel's packing costs more than the product.
constexpr Eigen::Index kLazyProductColumns = 12;

using detail::perp;
using detail::rotation;
using detail::tipMass;

void requireSize(const char* what, Eigen::Index actual, Eigen::Index expected) {
  if (actual != expected) {
    throw std::invalid_argument(std::string("flexible chain: ") + what + " must have " +
                                std::to_string(expected) + " entries, got " +
                                std::to_string(actual));
  }
}

// Transverse displacement and its rate at a quadrature point of `link`'s element.
struct LocalDeflection {
  double v = 0.0;
  double vd = 0.0;
};

LocalDeflection deflectionAt(const FlexibleChainModel::QuadraturePoint& pt,
                             const Eigen::Ref<const Eigen::VectorXd>& phi,
                             const Eigen::Ref<const Eigen::VectorXd>& phid) {
  return {pt.deflection.dot(phi), pt.deflection.dot(phid)};
}

// Visits every mass point of the chain with its mass, its Jacobian J = ∂r/∂z and its acceleration
// bias J̇ż, walking the kinematic recursion from the base: `visit(m, r, J, a_bias)`. A point of
// link i depends only on q and on Φ_1..Φ_i, the first `active` coordinates of z, so J is passed
// as its 2 x active leading block (the rest is zero) — about half the work of the full block.
template <class Visitor>
void sweepMassPoints(const FlexibleChainModel& model, FlexibleChainData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& z,
                     const Eigen::Ref<const Eigen::VectorXd>& zd, Visitor&& visit) {
  const int n = model.nq();
  const auto phi = z.tail(model.nf());
  const auto phid = zd.tail(model.nf());
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  Eigen::Vector2d origin_bias = Eigen::Vector2d::Zero();
  data.J_origin.setZero();
  const auto& points = model.quadrature();
  std::size_t next_point = 0;  // points are stored link by link, base first
  int active = n;
  auto point_kinematics = [&](const Eigen::Matrix2d& R, const Eigen::RowVectorXd& dpsi, double psid,
                              const Eigen::Vector2d& p, double vd, Eigen::Vector2d& r,
                              Eigen::Vector2d& bias) {
    const Eigen::Vector2d Rp = R * p;
    r = origin + Rp;
    data.J.leftCols(active).noalias() =
        data.J_origin.leftCols(active) + perp(Rp) * dpsi.head(active);
    // r̈ bias: Ö_bias − R p ψ̇² + 2 ψ̇ R S ṗ, with ṗ = (0, v̇) so R S ṗ = −v̇ R e_x.
    bias = origin_bias - Rp * (psid * psid) - 2.0 * psid * vd * R.col(0);
  };
  for (int i = 0; i < n; ++i) {
    const Eigen::RowVectorXd& dpsi = model.frameAngleGradient(i);
    active = n + model.elasticOffset(i) + model.elasticCount(i);
    const double psi = dpsi.dot(z);
    const double psid = dpsi.dot(zd);
    const Eigen::Matrix2d R = rotation(psi);
    const Eigen::Vector2d normal = R.col(1);
    Eigen::Vector2d r, bias;
    for (; next_point < points.size() && points[next_point].link == i; ++next_point) {
      const auto& pt = points[next_point];
      const LocalDeflection d = deflectionAt(pt, phi, phid);
      point_kinematics(R, dpsi, psid, {pt.x, d.v}, d.vd, r, bias);
      const auto& row = pt.deflection;
      data.J.middleCols(n + row.start, row.count()).noalias() += normal * row.coefficients;
      visit(pt.weight, r, data.J.leftCols(active), bias);
    }
    const auto& tip = model.tipDisplacement(i);
    point_kinematics(R, dpsi, psid, {model.params().links[i].length, tip.dot(phi)}, tip.dot(phid),
                     r, bias);
    data.J.middleCols(n + tip.start, tip.count()).noalias() += normal * tip.coefficients;
    visit(tipMass(model.params(), i), r, data.J.leftCols(active), bias);
    origin = r;
    origin_bias = bias;
    data.J_origin.leftCols(active) = data.J.leftCols(active);
  }
}

}  // namespace

FlexibleChainModel::FlexibleChainModel(FlexibleChainParams params) : params_(std::move(params)) {
  params_.validate();
  nq_ = params_.joints();
  buildFiniteElements();
  buildRigidCoupling();
  if (params_.model == ElasticModel::Modal) reduceToModes();
  buildLinkInertia();
}

// Sums over each link's mass points in the final coordinates (after any modal reduction).
void FlexibleChainModel::buildLinkInertia() {
  inertia_.assign(nq_, {});
  for (int i = 0; i < nq_; ++i) {
    LinkInertia& in = inertia_[i];
    const int c = link_count_[i];
    in.shape = Eigen::RowVectorXd::Zero(c);
    in.first_shape = Eigen::RowVectorXd::Zero(c);
    in.shape_shape = Eigen::MatrixXd::Zero(c, c);
    auto add = [&](double m, double x, const ElasticRow& row) {
      Eigen::RowVectorXd N = Eigen::RowVectorXd::Zero(c);
      N.segment(row.start - link_offset_[i], row.count()) = row.coefficients;
      in.mass += m;
      in.first += m * x;
      in.second += m * x * x;
      in.shape += m * N;
      in.first_shape += (m * x) * N;
      in.shape_shape.noalias() += m * N.transpose() * N;
    };
    for (const QuadraturePoint& pt : points_) {
      if (pt.link == i) add(pt.weight, pt.x, pt.deflection);
    }
    add(tipMass(params_, i), params_.links[i].length, tip_displacement_[i]);
  }
}

// Φ = Φ_FE: K, the quadrature points' Hermite rows and the tip rows in nodal coordinates.
void FlexibleChainModel::buildFiniteElements() {
  link_offset_.resize(nq_);
  link_count_.resize(nq_);
  nf_ = 0;
  for (int i = 0; i < nq_; ++i) {
    link_offset_[i] = nf_;
    link_count_[i] = 2 * params_.links[i].elements;
    nf_ += link_count_[i];
  }
  fe_offset_ = link_offset_;
  K_ = Eigen::MatrixXd::Zero(nf_, nf_);
  points_.clear();
  tip_displacement_.assign(nq_, {});
  tip_slope_.assign(nq_, {});
  basis_.assign(nq_, {});
  for (int i = 0; i < nq_; ++i) {
    const FlexibleLinkParams& link = params_.links[i];
    const double l = link.length / link.elements;
    const Eigen::Matrix4d ke = elementStiffness(link.bendingStiffness(), l);
    for (int e = 0; e < link.elements; ++e) {
      for (int a = 0; a < 4; ++a) {
        const int ra = elementDof(i, e, a);
        if (ra < 0) continue;
        for (int b = 0; b < 4; ++b) {
          const int rb = elementDof(i, e, b);
          if (rb >= 0) K_(ra, rb) += ke(a, b);
        }
      }
      // Element 0's first node is clamped: its row starts at the second node's dofs.
      const int first = e == 0 ? 2 : 0;
      for (int g = 0; g < 4; ++g) {
        const double xi = kGaussNodes[g];
        const Eigen::Vector4d shape = hermiteShape(xi, l);
        ElasticRow row{elementDof(i, e, first), shape.tail(4 - first).transpose()};
        points_.push_back({i, e, (e + xi) * l, link.massPerLength() * kGaussWeights[g] * l, row});
      }
    }
    const int tip = link_offset_[i] + link_count_[i] - 2;
    tip_displacement_[i] = {tip, Eigen::RowVectorXd::Ones(1)};
    tip_slope_[i] = {tip + 1, Eigen::RowVectorXd::Ones(1)};
    basis_[i] = Eigen::MatrixXd::Identity(link_count_[i], link_count_[i]);
  }
}

// ∂ψ_i/∂z and the rotary inertias' M, from the tip-slope rows (valid in either coordinates).
void FlexibleChainModel::buildRigidCoupling() {
  auto addRow = [&](Eigen::RowVectorXd& target, const ElasticRow& row) {
    target.segment(nq_ + row.start, row.count()) += row.coefficients;
  };
  dpsi_dz_.assign(nq_, Eigen::RowVectorXd::Zero(nz()));
  for (int i = 0; i < nq_; ++i) {
    if (i > 0) {
      dpsi_dz_[i] = dpsi_dz_[i - 1];
      addRow(dpsi_dz_[i], tip_slope_[i - 1]);
    }
    dpsi_dz_[i][i] += 1.0;
  }
  M_rotary_ = Eigen::MatrixXd::Zero(nz(), nz());
  for (int i = 0; i < nq_; ++i) {
    M_rotary_ += params_.hub_inertia[i] * dpsi_dz_[i].transpose() * dpsi_dz_[i];
    double tip_inertia = params_.links[i].tip_inertia;
    if (i + 1 == nq_) tip_inertia += params_.payload_inertia;
    Eigen::RowVectorXd tip_angle = dpsi_dz_[i];
    addRow(tip_angle, tip_slope_[i]);
    M_rotary_ += tip_inertia * tip_angle.transpose() * tip_angle;
  }
}

// Called on the finished FE model: each link's first k modes (see elementCoordinates()), then
// every row, K and the rigid coupling re-expressed in the modal amplitudes.
void FlexibleChainModel::reduceToModes() {
  FlexibleChainData data(*this);
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(nz());
  computeDynamicsTerms(*this, data, rest, rest);
  const int k = params_.modes_per_link;
  std::vector<int> modal_offset(nq_);
  for (int i = 0; i < nq_; ++i) {
    const int off = fe_offset_[i], count = link_count_[i];
    const Eigen::MatrixXd Ki = K_.block(off, off, count, count);
    const Eigen::MatrixXd Mi = data.M.block(nq_ + off, nq_ + off, count, count);
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> modes(Ki, Mi);
    if (modes.info() != Eigen::Success) {
      throw std::runtime_error("flexible chain: the eigenproblem of links[" + std::to_string(i) +
                               "]'s modes failed");
    }
    Eigen::MatrixXd T = modes.eigenvectors().leftCols(k);  // ascending frequencies
    for (int j = 0; j < k; ++j) {
      Eigen::Index at = 0;  // the largest nodal displacement (even entries are v)
      Eigen::VectorXd v = T.col(j)(Eigen::seq(0, count - 2, 2));
      v.cwiseAbs().maxCoeff(&at);
      T.col(j) /= v[at];
    }
    basis_[i] = std::move(T);
    modal_offset[i] = i * k;
  }
  auto reduce = [&](int link, ElasticRow& row) {
    const Eigen::MatrixXd& T = basis_[link];
    const Eigen::RowVectorXd c =
        row.coefficients * T.middleRows(row.start - fe_offset_[link], row.count());
    row = {modal_offset[link], c};
  };
  for (QuadraturePoint& pt : points_) reduce(pt.link, pt.deflection);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nq_ * k, nq_ * k);
  for (int i = 0; i < nq_; ++i) {
    reduce(i, tip_displacement_[i]);
    reduce(i, tip_slope_[i]);
    const int off = fe_offset_[i], count = link_count_[i];
    K.block(i * k, i * k, k, k) =
        basis_[i].transpose() * K_.block(off, off, count, count) * basis_[i];
    link_offset_[i] = modal_offset[i];
    link_count_[i] = k;
  }
  K_ = std::move(K);
  nf_ = nq_ * k;
  buildRigidCoupling();
}

int FlexibleChainModel::tipDisplacementIndex(int link) const {
  if (params_.model != ElasticModel::FiniteElement) {
    throw std::logic_error(
        "flexible chain: tipDisplacementIndex() needs finite-element coordinates");
  }
  return tip_displacement_[link].start;
}

int FlexibleChainModel::tipSlopeIndex(int link) const {
  if (params_.model != ElasticModel::FiniteElement) {
    throw std::logic_error("flexible chain: tipSlopeIndex() needs finite-element coordinates");
  }
  return tip_slope_[link].start;
}

int FlexibleChainModel::elementDof(int link, int element, int k) const {
  // Element e spans nodes e and e + 1; node j >= 1 owns Φ entries 2(j−1) (v) and 2(j−1)+1 (θ).
  const int node = element + (k >= 2 ? 1 : 0);
  if (node == 0) return -1;
  return fe_offset_[link] + 2 * (node - 1) + (k % 2);
}

Eigen::VectorXd FlexibleChainModel::elementCoordinates(
    const Eigen::Ref<const Eigen::VectorXd>& phi) const {
  requireSize("phi", phi.size(), nf_);
  int fe_size = 0;
  for (const auto& link : params_.links) fe_size += 2 * link.elements;
  Eigen::VectorXd out(fe_size);
  for (int i = 0; i < nq_; ++i) {
    out.segment(fe_offset_[i], basis_[i].rows()).noalias() =
        basis_[i] * phi.segment(link_offset_[i], link_count_[i]);
  }
  return out;
}

FlexibleChainData::FlexibleChainData(const FlexibleChainModel& model)
    : M(model.nz(), model.nz()),
      h(model.nz()),
      gravity_force(model.nz()),
      J(2, model.nz()),
      J_origin(2, model.nz()),
      J_stack(2 * model.massPointCount(), model.nz()),
      a_stack(2 * model.massPointCount()),
      g_stack(2 * model.massPointCount()),
      b_stack(2 * model.massPointCount()),
      c_stack(2 * model.massPointCount()),
      zdd(model.nz()),
      M_ff(model.nf(), model.nf()),
      rhs_f(model.nf()),
      phidd(model.nf()),
      generalized(model.nz()),
      z(model.nz()),
      zd(model.nz()),
      llt_full(model.nz()),
      llt_ff(model.nf()),
      link_motion(static_cast<std::size_t>(model.nq())),
      frame_B(Eigen::MatrixXd::Zero(2 * model.nq(), model.nz())),
      frame_J(Eigen::MatrixXd::Zero(2 * model.nq(), model.nz())),
      tangent_w(model.nf()),
      frame_V(3, model.nf()),
      frame_CV(3, model.nf()),
      generalized_f(model.nf()) {
  int widest = 0;
  for (int i = 0; i < model.nq(); ++i) widest = std::max(widest, model.elasticCount(i));
  shape_phi.resize(widest);
  link_shape_phi.resize(widest, model.nq());
}

void computeDynamicsTerms(const FlexibleChainModel& model, FlexibleChainData& data,
                          const Eigen::Ref<const Eigen::VectorXd>& z,
                          const Eigen::Ref<const Eigen::VectorXd>& zd) {
  requireSize("z", z.size(), model.nz());
  requireSize("zd", zd.size(), model.nz());
  const Eigen::Vector2d g = model.params().gravity;
  const bool has_gravity = g.squaredNorm() > 0.0;
  data.M.setZero();
  data.h.setZero();
  data.gravity_force.setZero();
  data.potential_energy = 0.0;
  // Stack √m·J of every mass point into one (2P x nz) matrix, so M = Σ m JᵀJ is one symmetric
  // rank-2P update (a single optimized kernel call instead of P small ones: 60 % of the time).
  data.J_stack.setZero();
  Eigen::Index row = 0;
  sweepMassPoints(model, data, z, zd,
                  [&](double m, const Eigen::Vector2d& r, const auto& J, const Eigen::Vector2d& a) {
                    const double root = std::sqrt(m);
                    data.J_stack.block(row, 0, 2, J.cols()) = root * J;
                    data.a_stack.segment<2>(row) = root * a;
                    data.g_stack.segment<2>(row) = root * g;
                    if (has_gravity) data.potential_energy -= m * g.dot(r);
                    row += 2;
                  });
  if (model.nz() <= kLazyProductColumns) {
    data.M.noalias() = data.J_stack.transpose().lazyProduct(data.J_stack);
  } else {
    data.M.selfadjointView<Eigen::Lower>().rankUpdate(data.J_stack.transpose());
  }
  data.h.noalias() = data.J_stack.transpose() * data.a_stack;
  if (has_gravity) data.gravity_force.noalias() = data.J_stack.transpose() * data.g_stack;
  data.M.triangularView<Eigen::StrictlyUpper>() = data.M.transpose();
  data.M += model.rotaryMass();
}

void forwardDynamics(const FlexibleChainModel& model, FlexibleChainData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& z,
                     const Eigen::Ref<const Eigen::VectorXd>& zd,
                     const Eigen::Ref<const Eigen::VectorXd>& tau,
                     Eigen::Ref<Eigen::VectorXd> zdd) {
  requireSize("tau", tau.size(), model.nq());
  requireSize("zdd", zdd.size(), model.nz());
  computeDynamicsTerms(model, data, z, zd);
  const int n = model.nq();
  const int nf = model.nf();
  const auto& p = model.params();
  const auto phi = z.tail(nf);
  const auto phid = zd.tail(nf);
  data.generalized = data.gravity_force - data.h;
  data.generalized.head(n) += tau;
  data.phidd = phi + p.damping_beta * phid;  // scratch, so the product needs no temporary
  data.generalized.tail(nf).noalias() -= model.stiffness() * data.phidd;
  if (p.damping_alpha > 0.0) {
    data.generalized.tail(nf).noalias() -=
        p.damping_alpha * (data.M.bottomRightCorner(nf, nf) * phid);
  }
  data.llt_full.compute(data.M);
  zdd = data.llt_full.solve(data.generalized);
}

namespace {

// The rows of A (J_stack), √m J̇ż and √m g at (z, ż); rows are link by link, base first, and a
// link's rows hold only the columns its points depend on (stale entries beyond are never read).
// Returns nothing; data.J_stack, a_stack, g_stack are filled.
void stackMassPoints(const FlexibleChainModel& model, FlexibleChainData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& z,
                     const Eigen::Ref<const Eigen::VectorXd>& zd) {
  const Eigen::Vector2d g = model.params().gravity;
  Eigen::Index row = 0;
  sweepMassPoints(model, data, z, zd,
                  [&](double m, const Eigen::Vector2d&, const auto& J, const Eigen::Vector2d& a) {
                    const double root = std::sqrt(m);
                    data.J_stack.block(row, 0, 2, J.cols()) = root * J;
                    data.a_stack.segment<2>(row) = root * a;
                    data.g_stack.segment<2>(row) = root * g;
                    row += 2;
                  });
}

// Link i's block of A: its 2 (points + tip) rows, and its columns (q and Φ_1..Φ_i).
struct LinkBlock {
  Eigen::Index row = 0, rows = 0, cols_f = 0;
};
LinkBlock linkBlock(const FlexibleChainModel& model, int link, Eigen::Index row) {
  const int elements = model.params().links[link].elements;
  return {row, 2 * (4 * elements + 1), model.elasticOffset(link) + model.elasticCount(link)};
}

// Φ̈ (and τ) from the elastic rows only (see MotionTerms::ElasticRows).
void prescribedMotionElastic(const FlexibleChainModel& model, FlexibleChainData& data,
                             const Eigen::Ref<const Eigen::VectorXd>& qdd,
                             const Eigen::Ref<const Eigen::VectorXd>& phi,
                             const Eigen::Ref<const Eigen::VectorXd>& phid,
                             Eigen::Ref<Eigen::VectorXd> phidd, Eigen::Ref<Eigen::VectorXd> tau) {
  const int n = model.nq();
  stackMassPoints(model, data, data.z, data.zd);
  const auto& A = data.J_stack;
  data.M_ff.setZero();
  data.rhs_f.setZero();
  Eigen::Index row = 0;
  for (int i = 0; i < n; ++i) {
    const LinkBlock b = linkBlock(model, i, row);
    auto Aq = A.block(b.row, 0, b.rows, n);
    auto Af = A.block(b.row, n, b.rows, b.cols_f);
    auto bi = data.b_stack.segment(b.row, b.rows);
    bi = data.a_stack.segment(b.row, b.rows) - data.g_stack.segment(b.row, b.rows);
    bi.noalias() += Aq * qdd;
    data.rhs_f.head(b.cols_f).noalias() -= Af.transpose() * bi;
    // Small blocks: the full square is formed, of which the lower half is kept below.
    auto Mi = data.M_ff.topLeftCorner(b.cols_f, b.cols_f);
    if (b.cols_f <= kLazyProductColumns) {
      Mi.noalias() += Af.transpose().lazyProduct(Af);
    } else {
      Mi.selfadjointView<Eigen::Lower>().rankUpdate(Af.transpose());
    }
    row += b.rows;
  }
  data.M_ff.triangularView<Eigen::StrictlyUpper>() = data.M_ff.transpose();
  detail::solveElasticAccelerations(model, data, qdd, phi, phid, phidd);
  if (tau.size() == 0) return;
  data.zdd << qdd, phidd;
  tau.noalias() = model.rotaryMass().topRows(n) * data.zdd;
  row = 0;
  for (int i = 0; i < n; ++i) {
    const LinkBlock b = linkBlock(model, i, row);
    auto ci = data.c_stack.segment(b.row, b.rows);
    ci = data.b_stack.segment(b.row, b.rows);
    ci.noalias() += A.block(b.row, n, b.rows, b.cols_f) * phidd.head(b.cols_f);
    tau.noalias() += A.block(b.row, 0, b.rows, n).transpose() * ci;
    row += b.rows;
  }
}

}  // namespace

void prescribedMotion(const FlexibleChainModel& model, FlexibleChainData& data,
                      const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      const Eigen::Ref<const Eigen::VectorXd>& phi,
                      const Eigen::Ref<const Eigen::VectorXd>& phid,
                      Eigen::Ref<Eigen::VectorXd> phidd, Eigen::Ref<Eigen::VectorXd> tau,
                      MotionTerms terms) {
  const int n = model.nq();
  const int nf = model.nf();
  requireSize("q", q.size(), n);
  requireSize("qd", qd.size(), n);
  requireSize("qdd", qdd.size(), n);
  requireSize("phi", phi.size(), nf);
  requireSize("phid", phid.size(), nf);
  requireSize("phidd", phidd.size(), nf);
  if (tau.size() != 0) requireSize("tau", tau.size(), n);
  data.z << q, phi;
  data.zd << qd, phid;
  if (terms == MotionTerms::LinkMoments) {
    detail::prescribedMotionFromMoments(model, data, qdd, phi, phid, phidd, tau);
    return;
  }
  if (terms == MotionTerms::ElasticRows) {
    prescribedMotionElastic(model, data, qdd, phi, phid, phidd, tau);
    return;
  }
  computeDynamicsTerms(model, data, data.z, data.zd);
  const auto& p = model.params();
  data.M_ff = data.M.bottomRightCorner(nf, nf);
  data.rhs_f = data.gravity_force.tail(nf) - data.h.tail(nf);
  data.rhs_f.noalias() -= data.M.bottomLeftCorner(nf, n) * qdd;
  data.phidd = phi + p.damping_beta * phid;  // scratch, so the product needs no temporary
  data.rhs_f.noalias() -= model.stiffness() * data.phidd;
  if (p.damping_alpha > 0.0) data.rhs_f.noalias() -= p.damping_alpha * (data.M_ff * phid);
  data.llt_ff.compute(data.M_ff);
  phidd = data.llt_ff.solve(data.rhs_f);
  if (tau.size() == 0) return;
  tau.noalias() = data.M.topLeftCorner(n, n) * qdd;
  tau.noalias() += data.M.topRightCorner(n, nf) * phidd;
  tau += data.h.head(n) - data.gravity_force.head(n);
}

Eigen::Matrix2Xd armShape(const FlexibleChainModel& model,
                          const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& phi, int per_element) {
  requireSize("q", q.size(), model.nq());
  requireSize("phi", phi.size(), model.nf());
  per_element = std::max(per_element, 1);
  const auto& p = model.params();
  const Eigen::VectorXd nodal = model.elementCoordinates(phi);
  int total = 1;
  for (const auto& link : p.links) total += link.elements * per_element;
  Eigen::Matrix2Xd pts(2, total);
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double psi = 0.0;
  int col = 0;
  pts.col(col++) = origin;
  for (int i = 0; i < model.nq(); ++i) {
    psi += q[i] + (i > 0 ? model.tipSlope(i - 1).dot(phi) : 0.0);
    const Eigen::Matrix2d R = rotation(psi);
    const double l = p.links[i].length / p.links[i].elements;
    for (int e = 0; e < p.links[i].elements; ++e) {
      for (int s = 1; s <= per_element; ++s) {
        const double xi = static_cast<double>(s) / per_element;
        const Eigen::Vector4d shape = hermiteShape(xi, l);
        double v = 0.0;
        for (int k = 0; k < 4; ++k) {
          const int dof = model.elementDof(i, e, k);
          if (dof >= 0) v += shape[k] * nodal[dof];
        }
        pts.col(col++) = origin + R * Eigen::Vector2d((e + xi) * l, v);
      }
    }
    origin = pts.col(col - 1);
  }
  return pts;
}

Eigen::Matrix2Xd jointPositions(const FlexibleChainModel& model,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& phi) {
  requireSize("q", q.size(), model.nq());
  requireSize("phi", phi.size(), model.nf());
  Eigen::Matrix2Xd pts(2, model.nq() + 1);
  pts.col(0).setZero();
  double psi = 0.0;
  for (int i = 0; i < model.nq(); ++i) {
    psi += q[i] + (i > 0 ? model.tipSlope(i - 1).dot(phi) : 0.0);
    const Eigen::Vector2d local(model.params().links[i].length, model.tipDisplacement(i).dot(phi));
    pts.col(i + 1) = pts.col(i) + rotation(psi) * local;
  }
  return pts;
}

Eigen::Vector2d endpointPosition(const FlexibleChainModel& model,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& phi) {
  return jointPositions(model, q, phi).col(model.nq());
}

Eigen::Vector2d rigidEndpointPosition(const FlexibleChainModel& model,
                                      const Eigen::Ref<const Eigen::VectorXd>& q) {
  return endpointPosition(model, q, Eigen::VectorXd::Zero(model.nf()));
}

ChainEnergy energy(const FlexibleChainModel& model, FlexibleChainData& data,
                   const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::Ref<const Eigen::VectorXd>& zd) {
  computeDynamicsTerms(model, data, z, zd);
  const auto phi = z.tail(model.nf());
  ChainEnergy e;
  e.kinetic = 0.5 * zd.dot(data.M * zd);
  e.elastic = 0.5 * phi.dot(model.stiffness() * phi);
  e.potential = data.potential_energy;
  return e;
}

std::vector<double> naturalFrequencies(const FlexibleChainModel& model,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       JointCondition condition) {
  requireSize("q", q.size(), model.nq());
  FlexibleChainData data(model);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(model.nz());
  z.head(model.nq()) = q;
  computeDynamicsTerms(model, data, z, Eigen::VectorXd::Zero(model.nz()));
  const int nf = model.nf();
  Eigen::MatrixXd stiffness, mass;
  if (condition == JointCondition::Locked) {
    stiffness = model.stiffness();
    mass = data.M.bottomRightCorner(nf, nf);
  } else {
    stiffness = Eigen::MatrixXd::Zero(model.nz(), model.nz());
    stiffness.bottomRightCorner(nf, nf) = model.stiffness();
    mass = data.M;
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(stiffness, mass,
                                                                   Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success) {
    throw std::runtime_error("flexible chain: generalized eigenproblem K φ = ω² M φ failed");
  }
  std::vector<double> hz;
  for (Eigen::Index k = 0; k < solver.eigenvalues().size(); ++k) {
    // Round-off can leave a rigid-body eigenvalue slightly negative: it is a zero mode.
    const double omega2 = std::max(solver.eigenvalues()[k], 0.0);
    hz.push_back(std::sqrt(omega2) / (2.0 * std::numbers::pi));
  }
  std::sort(hz.begin(), hz.end());
  return hz;
}

}  // namespace flexplan
