// The decorator bases (forwarding_problem.hpp): a decorator that overrides one method answers
// every other exactly as the inner problem, the bounded base reads the bounds once, and a null
// inner problem is refused with the decorator's name.
#include "planning/nlp/forwarding_problem.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "support/test_problems.hpp"

namespace flexplan {
namespace {

class ShiftedStart final : public ForwardingProblem {
 public:
  using ForwardingProblem::ForwardingProblem;
  Eigen::VectorXd startPoint() const override { return inner().startPoint().array() + 0.5; }
};

/// Counts how often its bounds are read.
class CountingHs71 final : public testing::Hs71 {
 public:
  Eigen::VectorXd lowerBounds() const override {
    ++reads;
    return testing::Hs71::lowerBounds();
  }
  mutable int reads = 0;
};

TEST(ForwardingProblem, ForwardsEverythingItDoesNotOverride) {
  const testing::Hs71 inner;
  const ShiftedStart shifted(inner);
  EXPECT_EQ(shifted.name(), inner.name());
  EXPECT_EQ(shifted.numVariables(), inner.numVariables());
  EXPECT_EQ(shifted.numConstraints(), inner.numConstraints());
  EXPECT_EQ(shifted.lowerBounds(), inner.lowerBounds());
  EXPECT_EQ(shifted.upperBounds(), inner.upperBounds());
  EXPECT_EQ(shifted.constraintLower(), inner.constraintLower());
  EXPECT_EQ(shifted.constraintUpper(), inner.constraintUpper());
  EXPECT_EQ(shifted.variableNames(), inner.variableNames());
  EXPECT_EQ(shifted.constraintNames(), inner.constraintNames());
  EXPECT_EQ(shifted.providesGradients(), inner.providesGradients());
  EXPECT_EQ(shifted.startPoint(), (inner.startPoint().array() + 0.5).matrix());
  EXPECT_EQ(&shifted.inner(), &inner);
  const Eigen::VectorXd x = inner.startPoint();
  NlpEvaluation a, b;
  inner.evaluate(x, true, a);
  shifted.evaluate(x, true, b);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.constraints, b.constraints);
  EXPECT_EQ(a.gradient, b.gradient);
}

TEST(BoundedForwardingProblem, ReadsTheBoundsOnceAndAnswersFromTheCopy) {
  const CountingHs71 inner;
  const BoundedForwardingProblem bounded(inner);
  EXPECT_EQ(inner.reads, 1);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(bounded.lowerBounds(), inner.testing::Hs71::lowerBounds());
  EXPECT_EQ(inner.reads, 1);
  EXPECT_EQ(bounded.bounds().x_hi, inner.upperBounds());
}

TEST(ForwardingProblem, ANullInnerProblemIsRefusedNamingTheDecorator) {
  try {
    const ForwardingProblem p(nullptr, "MyDecorator");
    FAIL() << "a null inner problem was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "MyDecorator: null inner problem");
  }
}

}  // namespace
}  // namespace flexplan
