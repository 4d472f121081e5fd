#pragma once
// Building blocks shared by the solver adapters (ipopt_solver, nlopt_solver, ga_solver):
// bounds fetched once, problem checks, a per-solve evaluation cache, finite-difference gradients
// and parallel batch evaluation.
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/nlp/forwarding_problem.hpp"
#include "planning/nlp/nlp.hpp"

namespace flexplan {

/// What is wrong with the problem's sizes and bounds (n >= 1, m >= 0, every vector sized right,
/// no NaN, lo <= hi, no bound lo = +inf or hi = -inf); empty when the problem is usable.
std::string checkProblem(const NlpProblem& problem);

/// Throws std::logic_error when an evaluation that reports ok has vectors of the wrong size:
/// that is a bug in the problem, not a bad x, so it must not be mistaken for a failed evaluation.
void checkEvaluationShape(const NlpEvaluation& eval, int n, int m, bool want_gradients);

/// Per-solve, single-threaded cache of the latest evaluation, keyed on the exact x. Solvers that
/// ask for f, g, ∇f and ∂g/∂x in separate callbacks at one x (Ipopt, NLopt) get one evaluate()
/// call per x, plus one more with gradients when they ask for gradients only after the values.
class EvaluationCache {
 public:
  /// The problem must outlive the cache.
  explicit EvaluationCache(const NlpProblem& problem);

  /// The evaluation at x; evaluates only when x differs (bitwise values) from the cached point or
  /// gradients are needed and the cached evaluation has none (a failed one is not retried). The reference stays valid until the
  /// next get(). Throws what evaluate() throws, and std::logic_error for a wrongly sized result.
  const NlpEvaluation& get(const Eigen::VectorXd& x, bool need_gradients);
  /// Same for a raw array of n values (the C callbacks' view of x), without copying on a hit.
  const NlpEvaluation& get(const double* x, bool need_gradients);

  /// The cached evaluation if it was made at exactly x (n values), else nullptr; never evaluates.
  const NlpEvaluation* find(const double* x) const;

  long evaluations() const { return evaluations_; }
  long gradientEvaluations() const { return gradient_evaluations_; }
  /// True when the latest get() called evaluate() (adapters record history per new evaluation).
  bool lastWasMiss() const { return last_was_miss_; }
  const Eigen::VectorXd& cachedX() const { return x_; }

 private:
  const NlpProblem& problem_;
  int n_, m_;
  Eigen::VectorXd x_;
  NlpEvaluation eval_;
  bool valid_ = false;
  bool last_was_miss_ = false;
  long evaluations_ = 0;
  long gradient_evaluations_ = 0;
};

/// Evaluates xs[i] into out[i] (resized to xs.size()) on up to `threads` threads (<= 1: serial).
/// Results depend only on the index, never on scheduling. Wrongly sized results and exceptions
/// thrown by evaluate() are rethrown here, the one of the lowest index first.
void evaluateBatch(const NlpProblem& problem, const std::vector<Eigen::VectorXd>& xs,
                   bool want_gradients, std::vector<NlpEvaluation>& out, int threads);

struct FiniteDifferenceOptions {
  int threads = 1;   ///< evaluate the perturbed points on this many threads (1: serial)
  /// Relative step h_i / max(1, |x_i|); <= 0 means cbrt(eps) ≈ 6e-6, right for smooth,
  /// exactly computed functions. Functions with adaptive-integrator noise δ need ≈ cbrt(δ).
  double relative_step = 0.0;
};

/// Decorator supplying ∇f and ∂g/∂x by finite differences of another problem's values; everything
/// else is forwarded. Per variable: central differences with h_i = relative_step·max(1, |x_i|); where a
/// bound leaves less room than h_i on one side, the second-order one-sided formula
/// (-3F(x) + 4F(x+h) - F(x+2h)) / 2h towards the roomier side; a variable with lo = hi gets 0.
/// Each perturbed point is evaluated once and serves f and all of g. If one perturbed evaluation
/// fails, a first-order difference with the remaining one is used; if both fail, ok = false.
/// The inner bounds are read once, at construction. Thread-safe when the inner problem is.
class FiniteDifferenceGradients final : public BoundedForwardingProblem {
 public:
  /// Non-owning: `inner` must outlive the decorator.
  explicit FiniteDifferenceGradients(const NlpProblem& inner, FiniteDifferenceOptions options = {});
  explicit FiniteDifferenceGradients(std::shared_ptr<const NlpProblem> inner,
                                     FiniteDifferenceOptions options = {});

  bool providesGradients() const override { return true; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override;

  /// evaluate() calls made on the inner problem so far (base and perturbed points).
  long innerEvaluations() const { return inner_evaluations_.load(); }

 private:
  struct Stencil;
  Stencil stencil(int i, double xi) const;
  void differentiate(const Eigen::VectorXd& x, NlpEvaluation& out) const;

  std::shared_ptr<const NlpProblem> owned_;
  FiniteDifferenceOptions options_;
  mutable std::atomic<long> inner_evaluations_{0};
};

/// The problem itself (not owned: it must outlive the result) when it provides gradients, else a
/// FiniteDifferenceGradients around it.
std::shared_ptr<const NlpProblem> withGradients(const NlpProblem& problem,
                                                FiniteDifferenceOptions options = {});
std::shared_ptr<const NlpProblem> withGradients(std::shared_ptr<const NlpProblem> problem,
                                                FiniteDifferenceOptions options = {});

/// Model evaluations behind a solver's `direct_calls` evaluate() calls on `used` (what withGradients
/// returned): the inner count when `used` is a finite-difference decorator, else direct_calls.
long modelEvaluations(const NlpProblem& used, long direct_calls);

/// Seconds since `start` on the steady clock.
double secondsSince(std::chrono::steady_clock::time_point start);

}  // namespace flexplan
