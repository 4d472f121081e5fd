#include "planning/robots/accuracy.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace flexplan {
namespace {

TEST(AccuracyQuery, ValidateRefusesContradictoryQueries) {
  AccuracyQuery q;
  EXPECT_NO_THROW(q.validate());
  q.samples = -1;
  EXPECT_THROW(q.validate(), std::invalid_argument);
  q.samples = 3;
  q.q = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(q.validate(), std::invalid_argument);
  q.q.reset();
  q.robots = 0;
  EXPECT_THROW(q.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
