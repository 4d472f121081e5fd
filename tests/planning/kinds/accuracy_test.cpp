// The accuracy verb's query and tables (generic over kinds).
#include "planning/kinds/accuracy.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace flexplan {
namespace {

TEST(AccuracyQuery, AtMostOneSource) {
  AccuracyQuery q;
  EXPECT_NO_THROW(q.validate());  // the kind's default study
  q.grid = true;
  EXPECT_NO_THROW(q.validate());
  q.samples = 3;
  EXPECT_THROW(q.validate(), std::invalid_argument);
  q.grid = false;
  q.robots = 0;
  EXPECT_THROW(q.validate(), std::invalid_argument);
}

TEST(AccuracyQuery, ValidateRefusesContradictoryQueries) {
  AccuracyQuery q;
  q.samples = -1;
  EXPECT_THROW(q.validate(), std::invalid_argument);
  q.samples = 3;
  q.q = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(q.validate(), std::invalid_argument);
  q.q.reset();
  EXPECT_NO_THROW(q.validate());
}

TEST(AccuracyTable, MarkdownAndCsv) {
  AccuracyTable t;
  t.columns = {"dof", "a", "b"};
  t.row_labels = {"x", "y"};
  t.values = Eigen::Matrix2d{{1.0, 2.5}, {-3.0, 0.125}};
  EXPECT_EQ(t.markdown(),
            "| dof | a | b |\n|:---|---:|---:|\n| x | 1 | 2.5 |\n| y | -3 | 0.125 |\n");
  EXPECT_EQ(t.csv(), "dof,a,b\nx,1,2.5\ny,-3,0.125\n");
}

}  // namespace
}  // namespace flexplan
