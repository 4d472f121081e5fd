#include "planning/nlp/nlp_tools.hpp"

#include <gtest/gtest.h>

#include "support/test_problems.hpp"

#include <atomic>
#include <cmath>
#include <stdexcept>

namespace flexplan {
namespace {

// Hock–Schittkowski 71 with analytic derivatives; counts evaluations and can refuse gradients,
using testing::Hs71;

// ----------------------------------------------------------------------------- EvaluationCache

TEST(EvaluationCache, ValuesThenGradientsAtOneXCostOneEvaluationWithGradients) {
  Hs71 p;
  EvaluationCache cache(p);
  const Eigen::Vector4d x(1.5, 4, 4, 1.5);
  cache.get(x, false);  // f
  cache.get(x, false);  // g
  EXPECT_EQ(cache.evaluations(), 1);
  EXPECT_EQ(cache.gradientEvaluations(), 0);
  const NlpEvaluation& e = cache.get(x, true);  // ∇f: the values-only evaluation cannot serve
  EXPECT_TRUE(e.has_gradients);
  cache.get(x, true);   // ∂g/∂x
  cache.get(x, false);  // f again
  EXPECT_EQ(cache.evaluations(), 2);
  EXPECT_EQ(cache.gradientEvaluations(), 1);
  EXPECT_EQ(p.calls, 2);
  EXPECT_EQ(p.gradient_calls, 1);
}

TEST(EvaluationCache, GradientsFirstServeEverythingAtThatX) {
  Hs71 p;
  EvaluationCache cache(p);
  const Eigen::Vector4d x(1.5, 4, 4, 1.5);
  cache.get(x, true);
  cache.get(x, false);
  cache.get(x, false);
  cache.get(x, true);
  EXPECT_EQ(cache.evaluations(), 1);
  EXPECT_EQ(cache.gradientEvaluations(), 1);
  EXPECT_FALSE(cache.lastWasMiss());
}

TEST(EvaluationCache, AnyChangeOfXReevaluates) {
  Hs71 p;
  EvaluationCache cache(p);
  Eigen::Vector4d x(1.5, 4, 4, 1.5);
  cache.get(x, false);
  x[2] = std::nextafter(x[2], 10.0);
  EXPECT_DOUBLE_EQ(cache.get(x.data(), false).constraints[0], x.prod());
  EXPECT_TRUE(cache.lastWasMiss());
  EXPECT_EQ(cache.evaluations(), 2);
}

TEST(EvaluationCache, DoesNotRetryAFailedEvaluation) {
  Hs71 p;
  p.fail_above = 2.0;
  EvaluationCache cache(p);
  const Eigen::Vector4d x(3, 3, 3, 3);
  EXPECT_FALSE(cache.get(x, false).ok);
  EXPECT_FALSE(cache.get(x, true).ok);
  EXPECT_EQ(cache.evaluations(), 1);
}

class WrongSize : public Hs71 {
  void evaluate(const Eigen::VectorXd&, bool, NlpEvaluation& out) const override {
    out.constraints = Eigen::VectorXd::Zero(5);
  }
};

TEST(EvaluationCache, WrongSizedResultIsALogicError) {
  WrongSize p;
  EvaluationCache cache(p);
  EXPECT_THROW(cache.get(Eigen::Vector4d(2, 2, 2, 2), false), std::logic_error);
}

// ------------------------------------------------------------------ FiniteDifferenceGradients

void expectGradientsClose(const NlpEvaluation& fd, const NlpEvaluation& exact, double rel) {
  ASSERT_TRUE(fd.has_gradients);
  for (Eigen::Index i = 0; i < exact.gradient.size(); ++i) {
    EXPECT_NEAR(fd.gradient[i], exact.gradient[i], rel * std::max(1.0, std::abs(exact.gradient[i]))) << i;
  }
  for (Eigen::Index r = 0; r < exact.jacobian.rows(); ++r) {
    for (Eigen::Index c = 0; c < exact.jacobian.cols(); ++c) {
      EXPECT_NEAR(fd.jacobian(r, c), exact.jacobian(r, c), rel * std::max(1.0, std::abs(exact.jacobian(r, c))))
          << r << "," << c;
    }
  }
}

NlpEvaluation exactAt(const Eigen::VectorXd& x) {
  Hs71 p;
  NlpEvaluation e;
  p.evaluate(x, true, e);
  return e;
}

TEST(FiniteDifferenceGradients, MatchAnalyticGradientsInside) {
  Hs71 inner;
  inner.gradients = false;
  const FiniteDifferenceGradients fd(inner);
  const Eigen::Vector4d x(1.3, 4.2, 3.7, 1.9);
  NlpEvaluation e;
  fd.evaluate(x, true, e);
  expectGradientsClose(e, exactAt(x), 1e-6);
  EXPECT_DOUBLE_EQ(e.objective, exactAt(x).objective);
}

TEST(FiniteDifferenceGradients, OneSidedAtBoundsStayInsideAndStayAccurate) {
  struct Recording : Hs71 {
    mutable std::atomic<bool> outside{false};
    void evaluate(const Eigen::VectorXd& x, bool g, NlpEvaluation& out) const override {
      if ((x.array() < 1.0).any() || (x.array() > 5.0).any()) outside = true;
      Hs71::evaluate(x, g, out);
    }
  } inner;
  inner.gradients = false;
  const FiniteDifferenceGradients fd(inner);
  const Eigen::Vector4d x(1.0, 5.0, 1.0 + 1e-7, 3.0);  // on the lower, on the upper, next to lower
  NlpEvaluation e;
  fd.evaluate(x, true, e);
  EXPECT_FALSE(inner.outside);
  expectGradientsClose(e, exactAt(x), 1e-6);
}

TEST(FiniteDifferenceGradients, OneEvaluationPerPerturbedPointServesFAndG) {
  Hs71 inner;
  inner.gradients = false;
  const FiniteDifferenceGradients fd(inner);
  NlpEvaluation e;
  fd.evaluate(Eigen::Vector4d(2, 3, 3, 2), true, e);
  EXPECT_EQ(inner.calls, 1 + 2 * 4);
  EXPECT_EQ(fd.innerEvaluations(), 9);
  fd.evaluate(Eigen::Vector4d(2, 3, 3, 2), false, e);  // values only: no perturbation
  EXPECT_EQ(inner.calls, 10);
  EXPECT_FALSE(e.has_gradients);
}

TEST(FiniteDifferenceGradients, ParallelEqualsSerialBitForBit) {
  Hs71 inner;
  inner.gradients = false;
  const FiniteDifferenceGradients serial(inner), parallel(inner, {4});
  const Eigen::Vector4d x(1.7, 2.9, 3.1, 4.4);
  NlpEvaluation a, b;
  serial.evaluate(x, true, a);
  parallel.evaluate(x, true, b);
  EXPECT_EQ(a.gradient, b.gradient);
  EXPECT_EQ(a.jacobian, b.jacobian);
}

TEST(FiniteDifferenceGradients, FixedVariableGetsZeroAndFailuresDegradeGracefully) {
  struct Pinned : Hs71 {
    Eigen::VectorXd lowerBounds() const override { return Eigen::Vector4d(1, 1, 2, 1); }
    Eigen::VectorXd upperBounds() const override { return Eigen::Vector4d(5, 5, 2, 5); }
  } inner;
  inner.gradients = false;
  inner.fail_above = 2.0;  // x0 = 2: the +h point fails, the -h point survives
  const FiniteDifferenceGradients fd(inner);
  const Eigen::Vector4d x(2.0, 3, 2, 3);
  NlpEvaluation e;
  fd.evaluate(x, true, e);
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_EQ(e.gradient[2], 0.0);
  EXPECT_EQ(e.jacobian.col(2).norm(), 0.0);
  EXPECT_NEAR(e.gradient[0], exactAt(x).gradient[0], 1e-3);  // first order
  EXPECT_NEAR(e.gradient[1], exactAt(x).gradient[1], 1e-6);
}

TEST(FiniteDifferenceGradients, BaseFailureIsReported) {
  Hs71 inner;
  inner.gradients = false;
  inner.fail_above = 2.0;
  const FiniteDifferenceGradients fd(inner);
  NlpEvaluation e;
  fd.evaluate(Eigen::Vector4d(3, 3, 3, 3), true, e);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(inner.calls, 1);
}

TEST(WithGradients, KeepsAProblemWithGradientsAndWrapsOneWithout) {
  Hs71 analytic, values_only;
  values_only.gradients = false;
  EXPECT_EQ(withGradients(analytic).get(), &analytic);
  const auto wrapped = withGradients(values_only);
  ASSERT_NE(dynamic_cast<const FiniteDifferenceGradients*>(wrapped.get()), nullptr);
  EXPECT_TRUE(wrapped->providesGradients());
  EXPECT_EQ(wrapped->numConstraints(), 2);
  EXPECT_EQ(wrapped->constraintLower(), values_only.constraintLower());
  NlpEvaluation e;
  wrapped->evaluate(Eigen::Vector4d(2, 2, 2, 2), true, e);
  EXPECT_EQ(modelEvaluations(*wrapped, 1), 9);
  EXPECT_EQ(modelEvaluations(analytic, 1), 1);

  auto owned = std::make_shared<Hs71>();
  owned->gradients = false;
  const auto shared = withGradients(std::shared_ptr<const NlpProblem>(owned));
  owned.reset();  // the decorator keeps it alive
  shared->evaluate(Eigen::Vector4d(2, 2, 2, 2), true, e);
  EXPECT_TRUE(e.has_gradients);
}

// ---------------------------------------------------------------------------- batch, checks

TEST(EvaluateBatch, ThreadCountDoesNotChangeResultsAndExceptionsSurface) {
  Hs71 p;
  std::vector<Eigen::VectorXd> xs;
  for (int i = 0; i < 20; ++i) xs.push_back(Eigen::Vector4d(1 + 0.1 * i, 2, 3, 4));
  std::vector<NlpEvaluation> serial, parallel;
  evaluateBatch(p, xs, true, serial, 1);
  evaluateBatch(p, xs, true, parallel, 3);
  ASSERT_EQ(parallel.size(), xs.size());
  for (size_t i = 0; i < xs.size(); ++i) {
    EXPECT_EQ(serial[i].objective, parallel[i].objective);
    EXPECT_EQ(serial[i].jacobian, parallel[i].jacobian);
  }
  struct Throwing : Hs71 {
    void evaluate(const Eigen::VectorXd& x, bool g, NlpEvaluation& out) const override {
      if (x[0] > 2) throw std::runtime_error("model exploded");
      Hs71::evaluate(x, g, out);
    }
  } bad;
  EXPECT_THROW(evaluateBatch(bad, xs, false, serial, 3), std::runtime_error);
}

TEST(CheckProblem, ReportsSizesAndEmptyRanges) {
  Hs71 good;
  EXPECT_EQ(checkProblem(good), "");
  struct BadStart : Hs71 {
    Eigen::VectorXd startPoint() const override { return Eigen::Vector3d(1, 1, 1); }
  } bad_start;
  EXPECT_NE(checkProblem(bad_start).find("startPoint"), std::string::npos);
  struct Crossed : Hs71 {
    Eigen::VectorXd constraintLower() const override { return Eigen::Vector2d(25, 41); }
  } crossed;
  EXPECT_NE(checkProblem(crossed).find("g1"), std::string::npos);
}

TEST(ProblemBounds, ViolationMatchesMaxViolation) {
  Hs71 p;
  NlpEvaluation e;
  const Eigen::Vector4d x(0.5, 4, 4, 6);
  p.evaluate(x, false, e);
  EXPECT_DOUBLE_EQ(ProblemBounds::of(p).violation(x, e), maxViolation(p, x, e));
  EXPECT_GT(maxViolation(p, x, e), 0.0);
}

}  // namespace
}  // namespace flexplan
