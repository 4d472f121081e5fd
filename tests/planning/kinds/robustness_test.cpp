// The robustness study's generic writers: the CSV's columns and rows, the plot data per motion
// sorted by frequency ratio (failed variants left out), the 5 % line only with a reference, the
// worst residual per motion, and the query's checks.
#include "planning/kinds/robustness.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace flexplan {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

RobustnessReport twoMotionsTwoVariants() {
  RobustnessReport r;
  r.problem_name = "p";
  r.keys = {"robot.payload.mass"};
  r.motions = {"plan", "ZVD"};
  r.rows = {{"plan", {0.12}, 0.95, 2e-3, 1e-3, 2.0, true, ""},
            {"ZVD", {0.12}, 0.95, 3e-3, 4e-5, 2.4, true, ""},
            {"plan", {0.08}, 1.05, 2e-3, 2e-3, 2.0, true, ""},
            {"ZVD", {0.08}, 1.05, 3e-3, 1e-5, 2.4, false, "too much work, \"t\" = 1"}};
  r.reference_residual = 1e-3;
  return r;
}

TEST(Robustness, CsvHasTheKeysThenTheMeasuresInSiUnits) {
  const std::string csv = robustnessCsv(twoMotionsTwoVariants());
  EXPECT_EQ(csv.rfind("motion,robot.payload.mass,frequency_ratio,peak,residual,duration,ok,message\n", 0), 0u);
  EXPECT_THAT(csv, HasSubstr("plan,0.12,0.95,0.002,0.001,2,true,\n"));
  EXPECT_THAT(csv, HasSubstr("ZVD,0.08,1.05,0.003,1e-05,2.4,false,\"too much work, \"\"t\"\" = 1\"\n"));
}

TEST(Robustness, PlotDataIsPerMotionSortedByRatioWithoutFailedVariants) {
  const std::string data = robustnessData(twoMotionsTwoVariants());
  EXPECT_EQ(data, "# plan\n0.95 1\n1.05 2\n\n\n# ZVD\n0.95 0.04\n");
}

TEST(Robustness, TheFivePercentLineNeedsAReference) {
  RobustnessReport r = twoMotionsTwoVariants();
  EXPECT_THAT(robustnessPlotScript(r), HasSubstr("0.05 with lines"));
  EXPECT_THAT(robustnessPlotScript(r), HasSubstr("index 1 using 1:2 with linespoints title \"ZVD\""));
  r.reference_residual = NAN;
  EXPECT_THAT(robustnessPlotScript(r), Not(HasSubstr("5 %")));
}

TEST(Robustness, WorstResidualsSkipFailedVariants) {
  EXPECT_THAT(worstResiduals(twoMotionsTwoVariants()),
              ElementsAre("plan: worst residual 2 mm", "ZVD: worst residual 0.04 mm"));
}

TEST(Robustness, BadQueriesAreRefused) {
  RobustnessQuery q;
  EXPECT_THROW(q.validate(), std::invalid_argument);  // no plan
  q.plan_x = Eigen::VectorXd::Zero(3);
  EXPECT_NO_THROW(q.validate());
  q.modes = 3;
  EXPECT_THROW(q.validate(), std::invalid_argument);
  q.modes = 1;
  q.plan_label.clear();
  EXPECT_THROW(q.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
