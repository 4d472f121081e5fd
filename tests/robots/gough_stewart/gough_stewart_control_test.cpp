#include "planning/robots/gough_stewart/gough_stewart_control.hpp"
#include "planning/kinds/identification.hpp"
#include "planning/kinds/control.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace flexplan {
namespace {

GoughStewartParams palida(const ProblemSpec& /*spec*/) {
  return GoughStewartParams::palidaReconstruction();
}

/// A short, fast circle so the hook runs quickly.
GoughStewartCfcOptions shortCircle(const ProblemSpec& /*spec*/) {
  GoughStewartCfcOptions o;
  o.circle.radius = 0.05;
  o.circle.revolutions = 0.5;
  o.circle.ramp_time = 0.05;
  o.circle.peak_speed = 0.5;
  o.circle.dwell = 0.0;
  return o;
}

DataTable tableOf(const ControlledRun& run) {
  DataTable t;
  t.source = "run.csv";
  t.columns = run.columns;
  t.values = run.table;
  return t;
}

TEST(GoughStewartControl, RegistersControllersAndIdentification) {
  RobotKind kind;
  addGoughStewartControl(kind, palida, shortCircle);
  ASSERT_NE(kind.capability<ControlCapability>(), nullptr);
  EXPECT_EQ(kind.capability<ControlCapability>()->controllers, goughStewartControllerNames());
  ASSERT_NE(kind.capability<IdentificationCapability>(), nullptr);
  EXPECT_THROW(kind.capability<ControlCapability>()->simulate(ProblemSpec{}, "pid"), std::invalid_argument);
}

TEST(GoughStewartControl, RunTableMatchesColumnsAndRecordedForcesAreThePlantModel) {
  RobotKind kind;
  addGoughStewartControl(kind, palida, shortCircle);
  const ControlledRun run = kind.capability<ControlCapability>()->simulate(ProblemSpec{}, "cfc_friction");
  ASSERT_TRUE(run.ok) << run.message;
  EXPECT_EQ(run.table.cols(), static_cast<Eigen::Index>(run.columns.size()));
  EXPECT_GT(run.table.rows(), 100);
  EXPECT_LT(run.summary.at("peak_error").value(0, 0), 1e-4);
  // The recorded (pose, twist, twist rate, Q) are consistent with the model: identification on
  // them leaves no residual, whatever the excitation.
  IdentifyQuery query;
  query.data = tableOf(run);
  const IdentificationReport id = kind.capability<IdentificationCapability>()->identify(ProblemSpec{}, query);
  ASSERT_EQ(id.names.size(), 24u);
  EXPECT_LT(id.residual_rms, 1e-6);
}

TEST(GoughStewartControl, MissingColumnAndBadWeightsAreNamed) {
  RobotKind kind;
  addGoughStewartControl(kind, palida, shortCircle);
  IdentifyQuery query;
  query.data.source = "data.csv";
  query.data.columns = {"t", "x"};
  query.data.values = Eigen::MatrixXd::Zero(3, 2);
  try {
    kind.capability<IdentificationCapability>()->identify(ProblemSpec{}, query);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("data.csv: no column 'y'"), std::string::npos) << e.what();
  }
  const ControlledRun run = kind.capability<ControlCapability>()->simulate(ProblemSpec{}, "joint_pd");
  query.data = tableOf(run);
  query.weights = {1, 2, 3};
  EXPECT_THROW(kind.capability<IdentificationCapability>()->identify(ProblemSpec{}, query), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
