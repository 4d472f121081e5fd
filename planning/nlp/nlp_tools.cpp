#include "planning/nlp/nlp_tools.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace flexplan {

namespace {

std::string checkVector(const char* what, const Eigen::VectorXd& v, Eigen::Index size) {
  std::ostringstream msg;
  if (v.size() != size) {
    msg << what << " has " << v.size() << " entries, expected " << size;
  } else if (v.hasNaN()) {
    msg << what << " contains NaN";
  }
  return msg.str();
}

std::string checkRange(const char* what, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                       const std::vector<std::string>& names) {
  for (Eigen::Index i = 0; i < lo.size(); ++i) {
    if (lo[i] <= hi[i] && lo[i] < kInfinity && hi[i] > -kInfinity) continue;
    std::ostringstream msg;
    const std::string label = i < Eigen::Index(names.size()) ? names[size_t(i)] : std::to_string(i);
    msg << what << " of " << label << " is empty: [" << lo[i] << ", " << hi[i] << "]";
    return msg.str();
  }
  return {};
}

}  // namespace

std::string checkProblem(const NlpProblem& problem) {
  const int n = problem.numVariables();
  const int m = problem.numConstraints();
  if (n < 1) return "the problem has " + std::to_string(n) + " variables (needs at least 1)";
  if (m < 0) return "the problem has a negative number of constraints";
  const ProblemBounds b = ProblemBounds::of(problem);
  for (const std::string& error :
       {checkVector("lowerBounds()", b.x_lo, n), checkVector("upperBounds()", b.x_hi, n),
        checkVector("startPoint()", problem.startPoint(), n),
        checkVector("constraintLower()", b.g_lo, m), checkVector("constraintUpper()", b.g_hi, m)}) {
    if (!error.empty()) return error;
  }
  std::string error = checkRange("the bound range", b.x_lo, b.x_hi, problem.variableNames());
  if (error.empty()) error = checkRange("the constraint range", b.g_lo, b.g_hi, problem.constraintNames());
  return error;
}

void checkEvaluationShape(const NlpEvaluation& eval, int n, int m, bool want_gradients) {
  if (!eval.ok) return;
  std::ostringstream msg;
  if (eval.constraints.size() != m) {
    msg << "evaluate() returned " << eval.constraints.size() << " constraint values, expected " << m;
  } else if (want_gradients && eval.has_gradients &&
             (eval.gradient.size() != n || eval.jacobian.rows() != m || eval.jacobian.cols() != n)) {
    msg << "evaluate() returned a gradient of size " << eval.gradient.size() << " and a "
        << eval.jacobian.rows() << "x" << eval.jacobian.cols() << " Jacobian, expected " << n
        << " and " << m << "x" << n;
  } else if (want_gradients && !eval.has_gradients) {
    msg << "evaluate() was asked for gradients but returned none (has_gradients = false); "
           "providesGradients() must be false for such a problem";
  } else {
    return;
  }
  throw std::logic_error(msg.str());
}

// ---------------------------------------------------------------------------- EvaluationCache

EvaluationCache::EvaluationCache(const NlpProblem& problem)
    : problem_(problem), n_(problem.numVariables()), m_(problem.numConstraints()), x_(n_) {}

const NlpEvaluation& EvaluationCache::get(const Eigen::VectorXd& x, bool need_gradients) {
  return get(x.data(), need_gradients);
}

const NlpEvaluation* EvaluationCache::find(const double* x) const {
  return valid_ && std::equal(x, x + n_, x_.data()) ? &eval_ : nullptr;
}

const NlpEvaluation& EvaluationCache::get(const double* x, bool need_gradients) {
  // Exact comparison on purpose: any change of x, however small, is a new point. A failed
  // evaluation is final for its x: asking again with gradients would only fail again.
  const bool same_x = valid_ && std::equal(x, x + n_, x_.data());
  last_was_miss_ = !(same_x && (eval_.has_gradients || !need_gradients || !eval_.ok));
  if (!last_was_miss_) return eval_;
  valid_ = false;  // until evaluate() returned normally
  std::copy(x, x + n_, x_.data());
  eval_ = NlpEvaluation{};
  ++evaluations_;
  if (need_gradients) ++gradient_evaluations_;
  problem_.evaluate(x_, need_gradients, eval_);
  checkEvaluationShape(eval_, n_, m_, need_gradients);
  if (!need_gradients) eval_.has_gradients = false;  // values only were asked for; don't trust stale
  valid_ = true;
  return eval_;
}

// ----------------------------------------------------------------------------- evaluateBatch

void evaluateBatch(const NlpProblem& problem, const std::vector<Eigen::VectorXd>& xs,
                   bool want_gradients, std::vector<NlpEvaluation>& out, int threads) {
  const size_t count = xs.size();
  const int n = problem.numVariables();
  const int m = problem.numConstraints();
  out.assign(count, NlpEvaluation{});
  std::vector<std::exception_ptr> errors(count);
  auto one = [&](size_t i) {
    try {
      problem.evaluate(xs[i], want_gradients, out[i]);
      checkEvaluationShape(out[i], n, m, want_gradients);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  };
  const size_t workers = std::min(count, size_t(std::max(threads, 1)));
  if (workers <= 1) {
    for (size_t i = 0; i < count; ++i) one(i);
  } else {
    // Dynamic hand-out of indices balances uneven evaluation times; every result is written to
    // its own slot, so the outcome does not depend on which thread took which index.
    std::atomic<size_t> next{0};
    std::vector<std::thread> pool;
    pool.reserve(workers);
    for (size_t w = 0; w < workers; ++w) {
      pool.emplace_back([&] {
        for (size_t i = next++; i < count; i = next++) one(i);
      });
    }
    for (std::thread& t : pool) t.join();
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

// ---------------------------------------------------------------- FiniteDifferenceGradients

// Offsets a, b from x_i at which F is evaluated; central: b = -a, one-sided: b = 2a.
struct FiniteDifferenceGradients::Stencil {
  enum Kind { Fixed, Central, OneSided } kind = Fixed;
  double a = 0.0, b = 0.0;
};

FiniteDifferenceGradients::FiniteDifferenceGradients(const NlpProblem& inner,
                                                     FiniteDifferenceOptions options)
    : BoundedForwardingProblem(inner), options_(options) {}

FiniteDifferenceGradients::FiniteDifferenceGradients(std::shared_ptr<const NlpProblem> inner,
                                                     FiniteDifferenceOptions options)
    : BoundedForwardingProblem(inner.get(), "FiniteDifferenceGradients"),
      owned_(std::move(inner)),
      options_(options) {}

FiniteDifferenceGradients::Stencil FiniteDifferenceGradients::stencil(int i, double xi) const {
  // cbrt(eps) balances truncation O(h^2) against rounding O(eps/h) for second-order formulas.
  static const double kRelStep = std::cbrt(std::numeric_limits<double>::epsilon());
  const double rel = options_.relative_step > 0.0 ? options_.relative_step : kRelStep;
  const double h = rel * std::max(1.0, std::abs(xi));
  // Solvers may sample slightly outside the bounds (Ipopt relaxes them by ~1e-8): no room then.
  const double up = std::max(0.0, bounds().x_hi[i] - xi);
  const double down = std::max(0.0, xi - bounds().x_lo[i]);
  const double central = std::min({h, up, down});
  const double one_sided = std::min(h, std::max(up, down) / 2.0);
  // Offsets are rounded to what x_i + offset can represent, so the divisor is the true step.
  auto exact = [xi](double offset) { return (xi + offset) - xi; };
  Stencil s;
  if (central >= one_sided && central > 0.0) {
    s = {Stencil::Central, exact(central), exact(-central)};
  } else if (one_sided > 0.0) {
    const double dir = up >= down ? 1.0 : -1.0;
    s = {Stencil::OneSided, exact(dir * one_sided), exact(2.0 * dir * one_sided)};
  }
  return s;
}

namespace {

// [f; g] as one vector, so a single formula differentiates the objective and all constraints.
Eigen::VectorXd stackedValues(const NlpEvaluation& e) {
  Eigen::VectorXd v(e.constraints.size() + 1);
  v << e.objective, e.constraints;
  return v;
}

}  // namespace

void FiniteDifferenceGradients::evaluate(const Eigen::VectorXd& x, bool want_gradients,
                                         NlpEvaluation& out) const {
  ++inner_evaluations_;
  inner().evaluate(x, false, out);
  out.has_gradients = false;
  if (!want_gradients || !out.ok) return;
  checkEvaluationShape(out, numVariables(), numConstraints(), false);
  differentiate(x, out);
}

void FiniteDifferenceGradients::differentiate(const Eigen::VectorXd& x, NlpEvaluation& out) const {
  const int n = numVariables();
  std::vector<Stencil> stencils(static_cast<size_t>(n));
  std::vector<Eigen::VectorXd> points;
  points.reserve(2 * size_t(n));
  for (int i = 0; i < n; ++i) {
    stencils[size_t(i)] = stencil(i, x[i]);
    if (stencils[size_t(i)].kind == Stencil::Fixed) continue;
    for (double offset : {stencils[size_t(i)].a, stencils[size_t(i)].b}) {
      points.push_back(x);
      points.back()[i] += offset;
    }
  }
  std::vector<NlpEvaluation> evals;
  inner_evaluations_ += long(points.size());
  evaluateBatch(inner(), points, false, evals, options_.threads);

  const Eigen::VectorXd f0 = stackedValues(out);
  Eigen::MatrixXd columns = Eigen::MatrixXd::Zero(f0.size(), n);  // column i: d[f; g]/dx_i
  size_t k = 0;
  for (int i = 0; i < n; ++i) {
    const Stencil& s = stencils[size_t(i)];
    if (s.kind == Stencil::Fixed) continue;
    const NlpEvaluation& ea = evals[k++];
    const NlpEvaluation& eb = evals[k++];
    if (ea.ok && eb.ok) {
      columns.col(i) = s.kind == Stencil::Central
                           ? Eigen::VectorXd((stackedValues(ea) - stackedValues(eb)) / (s.a - s.b))
                           : Eigen::VectorXd((4.0 * stackedValues(ea) - stackedValues(eb) - 3.0 * f0) / (2.0 * s.a));
    } else if (ea.ok || eb.ok) {  // first order from the surviving point keeps the solver going
      const double step = ea.ok ? s.a : s.b;
      columns.col(i) = (stackedValues(ea.ok ? ea : eb) - f0) / step;
    } else {
      out.ok = false;
      out.error = "finite differences for variable " + variableNames().at(size_t(i)) +
                  " failed on both sides: " + ea.error;
      return;
    }
  }
  out.gradient = columns.row(0).transpose();
  out.jacobian = columns.bottomRows(f0.size() - 1);
  out.has_gradients = true;
}

std::shared_ptr<const NlpProblem> withGradients(const NlpProblem& problem,
                                                FiniteDifferenceOptions options) {
  if (problem.providesGradients()) {
    return std::shared_ptr<const NlpProblem>(&problem, [](const NlpProblem*) {});
  }
  return std::make_shared<FiniteDifferenceGradients>(problem, options);
}

std::shared_ptr<const NlpProblem> withGradients(std::shared_ptr<const NlpProblem> problem,
                                                FiniteDifferenceOptions options) {
  if (problem && problem->providesGradients()) return problem;
  return std::make_shared<FiniteDifferenceGradients>(std::move(problem), options);
}

long modelEvaluations(const NlpProblem& used, long direct_calls) {
  const auto* fd = dynamic_cast<const FiniteDifferenceGradients*>(&used);
  return fd ? fd->innerEvaluations() : direct_calls;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace flexplan
