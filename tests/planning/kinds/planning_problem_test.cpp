// What PlanningProblem derives from variables() and the spec (bounds, names, start point with
// initial_guess applied by name), the drawing options and frame times, and the per-joint helpers.
#include "planning/kinds/planning_problem.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace flexplan {
namespace {

using ::testing::ElementsAre;

/// A problem whose decision variables are given; evaluate() and record() are not used here.
class FixedVariables : public PlanningProblem {
 public:
  FixedVariables(ProblemSpec spec, std::vector<DecisionVariable> vars)
      : PlanningProblem(std::move(spec)), vars_(std::move(vars)) {}
  const std::vector<DecisionVariable>& variables() const override { return vars_; }
  RunRecord record(const Eigen::VectorXd&) const override { return {}; }
  int numConstraints() const override { return 0; }
  void evaluate(const Eigen::VectorXd&, bool, NlpEvaluation&) const override {}

 private:
  std::vector<DecisionVariable> vars_;
};

std::vector<DecisionVariable> threeVariables() {
  return {{"via1.q1", "rad", "", -1.0, 1.0, 0.25},
          {"via1.q2", "rad", "", -kInfinity, 2.0, -0.5},
          {"T1", "s", "", 0.2, 5.0, 1.0}};
}

ProblemSpec named(const std::string& name, std::map<std::string, double> initial_guess = {}) {
  ProblemSpec spec;
  spec.name = name;
  spec.initial_guess = std::move(initial_guess);
  return spec;
}

std::string startPointError(const PlanningProblem& p) {
  try {
    p.startPoint();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(PlanningProblem, BoundsNamesAndDefaultStartComeFromTheVariables) {
  const FixedVariables p(named("arm"), threeVariables());
  EXPECT_EQ(p.name(), "arm");
  EXPECT_EQ(p.numVariables(), 3);
  EXPECT_EQ(p.lowerBounds(), Eigen::Vector3d(-1.0, -kInfinity, 0.2));
  EXPECT_EQ(p.upperBounds(), Eigen::Vector3d(1.0, 2.0, 5.0));
  EXPECT_EQ(p.startPoint(), Eigen::Vector3d(0.25, -0.5, 1.0));
  EXPECT_THAT(p.variableNames(), ElementsAre("via1.q1", "via1.q2", "T1"));
}

TEST(PlanningProblem, InitialGuessReplacesStartsByName) {
  const FixedVariables p(named("arm", {{"T1", 2.5}, {"via1.q1", -0.75}}), threeVariables());
  EXPECT_EQ(p.startPoint(), Eigen::Vector3d(-0.75, -0.5, 2.5));
  // startPoint() does not clamp: a guess outside the bounds is passed on as written.
  const FixedVariables outside(named("arm", {{"via1.q2", 9.0}}), threeVariables());
  EXPECT_EQ(outside.startPoint()[1], 9.0);
}

TEST(PlanningProblem, UnknownInitialGuessNameListsTheVariables) {
  const FixedVariables p(named("arm", {{"via1.q3", 0.1}}), threeVariables());
  EXPECT_EQ(startPointError(p),
            "initial_guess.via1.q3: no decision variable of that name; the variables are: via1.q1, "
            "via1.q2, T1");
  const FixedVariables none(named("empty", {{"x", 0.0}}), {});
  EXPECT_EQ(startPointError(none),
            "initial_guess.x: no decision variable of that name; the variables are: (none)");
  const FixedVariables empty(named("empty"), {});
  EXPECT_EQ(empty.startPoint().size(), 0);
  EXPECT_EQ(empty.lowerBounds().size(), 0);
}

TEST(DrawingOptions, ValidateNamesTheBadValue) {
  const auto error = [](double frame_rate, double deflection_scale) -> std::string {
    try {
      DrawingOptions{frame_rate, deflection_scale}.validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return {};
  };
  EXPECT_EQ(error(0.0, 1.0), "");
  EXPECT_EQ(error(30.0, 50.0), "");
  EXPECT_EQ(error(-1.0, 1.0), "drawing: expected a frame rate >= 0 Hz, got -1.000000");
  EXPECT_EQ(error(kInfinity, 1.0), "drawing: expected a frame rate >= 0 Hz, got inf");
  EXPECT_THAT(error(std::nan(""), 1.0), ::testing::HasSubstr("expected a frame rate >= 0 Hz"));
  EXPECT_EQ(error(10.0, 0.0), "drawing: expected a deflection scale > 0, got 0.000000");
  EXPECT_EQ(error(10.0, -2.0), "drawing: expected a deflection scale > 0, got -2.000000");
  EXPECT_THAT(error(10.0, kInfinity), ::testing::HasSubstr("expected a deflection scale > 0"));
}

TEST(PlanningProblem, SetDrawingValidatesAndKeepsTheOldOptionsOnFailure) {
  FixedVariables p(named("arm"), threeVariables());
  EXPECT_EQ(p.drawing().frame_rate, 0.0);
  EXPECT_EQ(p.drawing().deflection_scale, 1.0);
  p.setDrawing({25.0, 10.0});
  EXPECT_EQ(p.drawing().frame_rate, 25.0);
  EXPECT_EQ(p.drawing().deflection_scale, 10.0);
  EXPECT_THROW(p.setDrawing({-5.0, 1.0}), std::invalid_argument);
  EXPECT_EQ(p.drawing().frame_rate, 25.0);
}

TEST(PlanningProblem, FrameTimesAreSnapshotsOverTheMotionWithoutAFrameRate) {
  const FixedVariables p(named("arm"), threeVariables());
  EXPECT_THAT(p.frameTimes(5, 2.0, 3.0), ElementsAre(0.0, 0.5, 1.0, 1.5, 2.0));
  EXPECT_THAT(p.frameTimes(1, 2.0, 3.0), ElementsAre(0.0));
  EXPECT_TRUE(p.frameTimes(0, 2.0, 3.0).empty());
}

TEST(PlanningProblem, FrameTimesFollowTheFrameRateToTheRecordEnd) {
  FixedVariables p(named("arm"), threeVariables());
  p.setDrawing({4.0, 1.0});
  // Every 0.25 s of the whole record (snapshots and the motion's end are ignored), then its end.
  EXPECT_THAT(p.frameTimes(3, 0.5, 1.1), ElementsAre(0.0, 0.25, 0.5, 0.75, 1.0, 1.1));
  // An end on the grid appears once.
  EXPECT_THAT(p.frameTimes(3, 0.5, 1.0), ElementsAre(0.0, 0.25, 0.5, 0.75, 1.0));
  EXPECT_THAT(p.frameTimes(3, 0.5, 0.0), ElementsAre(0.0));
}

TEST(JointName, NumbersJointsFromOne) {
  EXPECT_EQ(jointName("q", 0), "q1");
  EXPECT_EQ(jointName("tau", 2), "tau3");
  EXPECT_EQ(jointName("qdd", 11), "qdd12");
}

TEST(LimitOr, GivesTheJointsLimitOrTheFallbackForNone) {
  const std::vector<std::pair<double, double>> limits{{-1.0, 1.0}, {-2.0, 3.0}};
  EXPECT_EQ(limitOr(limits, 1, {-9.0, 9.0}), (std::pair<double, double>{-2.0, 3.0}));
  EXPECT_EQ(limitOr({}, 1, {-9.0, 9.0}), (std::pair<double, double>{-9.0, 9.0}));
}

TEST(AddJointColumnLimits, AddsTheLimitedQuantitiesOfEveryJoint) {
  JointLimits limits;
  limits.q = {{-3.0, 3.0}, {-1.0, 2.0}};
  limits.qdd = {{-40.0, 40.0}, {-30.0, 30.0}};
  limits.tau = {3.5, 2.5};  // qd has no limits
  RunRecord record;
  record.column_limits["tip_deflection"] = {0.0, 0.01};  // kept
  addJointColumnLimits(limits, 2, record);
  using Limits = std::map<std::string, std::pair<double, double>>;
  EXPECT_EQ(record.column_limits, (Limits{{"q1", {-3.0, 3.0}},
                                          {"q2", {-1.0, 2.0}},
                                          {"qdd1", {-40.0, 40.0}},
                                          {"qdd2", {-30.0, 30.0}},
                                          {"tau1", {-3.5, 3.5}},
                                          {"tau2", {-2.5, 2.5}},
                                          {"tip_deflection", {0.0, 0.01}}}));

  RunRecord unlimited;
  addJointColumnLimits(JointLimits{}, 3, unlimited);
  EXPECT_TRUE(unlimited.column_limits.empty());
}

TEST(PlanarPolyline, LiftsPointsToZeroHeight) {
  Eigen::Matrix2Xd xy(2, 3);
  xy << 0.0, 0.5, 1.0,  //
      -1.0, 2.0, 0.25;
  const Eigen::Matrix3Xd lifted = planarPolyline(xy);
  ASSERT_EQ(lifted.cols(), 3);
  EXPECT_EQ(Eigen::Matrix2Xd(lifted.topRows<2>()), xy);
  EXPECT_TRUE(lifted.row(2).isZero(0.0));
  EXPECT_EQ(planarPolyline(Eigen::Matrix2Xd(2, 0)).cols(), 0);
  EXPECT_EQ(planarPoint(Eigen::Vector2d(0.5, -0.5)), Eigen::Vector3d(0.5, -0.5, 0.0));
}

}  // namespace
}  // namespace flexplan
