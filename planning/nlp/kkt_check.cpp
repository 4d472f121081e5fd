#include "planning/nlp/kkt_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "planning/nlp/nlp_tools.hpp"
#include "planning/nlp/nnls.hpp"

namespace flexplan {

void KktCheckOptions::validate() const {
  if (!(active_tolerance >= 0.0) || !std::isfinite(active_tolerance)) {
    throw std::invalid_argument(
        fmt::format("KktCheckOptions::active_tolerance: expected a finite number >= 0, got {}", active_tolerance));
  }
  if (!(relative_step >= 0.0) || !std::isfinite(relative_step)) {
    throw std::invalid_argument(
        fmt::format("KktCheckOptions::relative_step: expected a finite number >= 0, got {}", relative_step));
  }
  if (threads < 1) {
    throw std::invalid_argument(fmt::format("KktCheckOptions::threads: expected >= 1, got {}", threads));
  }
}

namespace {

/// The outward gradients a of the active bounds (c(x) ≤ 0 form), one per column.
class ActiveSet {
 public:
  ActiveSet(const Eigen::VectorXd& x, double tolerance)
      : x_(x), tolerance_(tolerance), x_scale_(std::max(1.0, x.lpNorm<Eigen::Infinity>())) {}

  void variableBounds(const ProblemBounds& b) {
    for (Eigen::Index i = 0; i < x_.size(); ++i) {
      const double scale = std::max(1.0, std::abs(x_[i]));  // e_i has norm 1
      if (meets(b.x_hi[i] - x_[i], scale)) add(Eigen::VectorXd::Unit(x_.size(), i));
      if (meets(x_[i] - b.x_lo[i], scale)) add(-Eigen::VectorXd::Unit(x_.size(), i));
    }
  }

  void constraintBounds(const ProblemBounds& b, const NlpEvaluation& e) {
    for (Eigen::Index j = 0; j < e.constraints.size(); ++j) {
      const Eigen::VectorXd a = e.jacobian.row(j).transpose();
      const double scale = a.norm() * x_scale_;
      if (meets(b.g_hi[j] - e.constraints[j], scale)) add(a);
      if (meets(e.constraints[j] - b.g_lo[j], scale)) add(-a);
    }
  }

  const std::vector<Eigen::VectorXd>& columns() const { return columns_; }

 private:
  // An infinite bound gives an infinite gap: never active. A violated bound (gap < 0) always is.
  bool meets(double gap, double scale) const { return gap <= tolerance_ * scale; }
  void add(Eigen::VectorXd a) { columns_.push_back(std::move(a)); }

  const Eigen::VectorXd& x_;
  double tolerance_, x_scale_;
  std::vector<Eigen::VectorXd> columns_;
};

/// λ ≥ 0 minimizing ‖∇f + Σ λ_k a_k‖₂. Columns are scaled to unit norm first, so that rows in
/// very different units do not spoil the least-squares conditioning; λ is scaled back.
Eigen::VectorXd activeMultipliers(const std::vector<Eigen::VectorXd>& columns, const Eigen::VectorXd& grad) {
  Eigen::MatrixXd A(grad.size(), Eigen::Index(columns.size()));
  Eigen::VectorXd norms(A.cols());
  for (Eigen::Index k = 0; k < A.cols(); ++k) {
    norms[k] = columns[std::size_t(k)].norm();
    A.col(k) = norms[k] > 0.0 ? Eigen::VectorXd(columns[std::size_t(k)] / norms[k]) : columns[std::size_t(k)];
  }
  Eigen::VectorXd lambda = nonNegativeLeastSquares(A, -grad).x;
  for (Eigen::Index k = 0; k < A.cols(); ++k) lambda[k] = norms[k] > 0.0 ? lambda[k] / norms[k] : 0.0;
  return lambda;
}

Eigen::VectorXd lagrangianGradient(const std::vector<Eigen::VectorXd>& columns, const Eigen::VectorXd& grad,
                                   const Eigen::VectorXd& lambda) {
  Eigen::VectorXd r = grad;
  for (std::size_t k = 0; k < columns.size(); ++k) r += lambda[Eigen::Index(k)] * columns[k];
  return r;
}

/// ‖∇f‖∞ at the clipped start; 0 when it is x itself (already counted) or cannot be evaluated.
double startGradientNorm(const NlpProblem& used, const ProblemBounds& b, const Eigen::VectorXd& x,
                         long& calls, std::string& note) {
  const Eigen::VectorXd start = used.startPoint().cwiseMax(b.x_lo).cwiseMin(b.x_hi);
  if (start.size() != x.size() || start == x) return 0.0;
  NlpEvaluation e;
  used.evaluate(start, true, e);
  ++calls;
  if (!e.ok || !e.has_gradients || !e.gradient.allFinite()) {
    note = "; the start's gradient could not be evaluated (" + e.error + "), scale from x alone";
    return 0.0;
  }
  return e.gradient.lpNorm<Eigen::Infinity>();
}

KktReport failedReport(std::string why) {
  KktReport r;
  r.message = "KKT check: " + why;
  return r;
}

}  // namespace

KktReport checkKkt(const NlpProblem& problem, const Eigen::VectorXd& x, const KktCheckOptions& options) {
  options.validate();
  const int n = problem.numVariables(), m = problem.numConstraints();
  if (x.size() != n) {
    throw std::invalid_argument(fmt::format("checkKkt: expected x of size {}, got {}", n, x.size()));
  }
  const ProblemBounds bounds = ProblemBounds::of(problem);
  const auto used = withGradients(problem, {options.threads, options.relative_step});
  long calls = 1;
  NlpEvaluation e;
  used->evaluate(x, true, e);
  if (e.ok) checkEvaluationShape(e, n, m, true);
  KktReport r;
  if (!e.ok || !e.has_gradients || !e.gradient.allFinite() || !e.jacobian.allFinite()) {
    r = failedReport("no derivatives at x: " + (e.ok ? std::string("NaN or inf in them") : e.error));
  } else {
    ActiveSet active(x, options.active_tolerance);
    active.variableBounds(bounds);
    active.constraintBounds(bounds, e);
    std::string note;
    const double start_norm = startGradientNorm(*used, bounds, x, calls, note);
    r.ok = true;
    r.active = int(active.columns().size());
    r.multipliers = activeMultipliers(active.columns(), e.gradient);
    r.projected_gradient = lagrangianGradient(active.columns(), e.gradient, r.multipliers).lpNorm<Eigen::Infinity>();
    // Relative to the gradients the solver met, not to f: the residual does not change when the
    // objective is rescaled (its units), and 1e-3 means "descent slowed to 0.1 % of where it was".
    r.scale = std::max({start_norm, e.gradient.lpNorm<Eigen::Infinity>(), kKktTinyScale});
    r.residual = r.projected_gradient / r.scale;
    r.message = fmt::format("KKT residual {:.3g} (projected gradient {:.3g} / gradient scale {:.3g}, {} active){}",
                            r.residual, r.projected_gradient, r.scale, r.active, note);
  }
  r.evaluations = modelEvaluations(*used, calls);
  return r;
}

}  // namespace flexplan
