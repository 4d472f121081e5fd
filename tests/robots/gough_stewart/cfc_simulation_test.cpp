#include "planning/robots/gough_stewart/cfc_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace flexplan {
namespace {

const GoughStewartParams& palida() {
  static const GoughStewartParams p = GoughStewartParams::palidaReconstruction();
  return p;
}

GoughStewartCfcResult run(GoughStewartController c, double speed = 1.0, double mass_scale = 1.0,
                     double sample_time = 5e-4) {
  GoughStewartCfcOptions o;
  o.controller = c;
  o.circle.peak_speed = speed;
  o.plant_mass_scale = mass_scale;
  o.sample_time = sample_time;
  GoughStewartCfcResult r = simulateGoughStewartCfc(palida(), o);
  EXPECT_TRUE(r.ok) << r.message;
  return r;
}

/// The three controllers on the 1 m/s circle, exact plant; simulated once.
const std::map<GoughStewartController, GoughStewartCfcResult>& nominal() {
  static const auto results = [] {
    std::map<GoughStewartController, GoughStewartCfcResult> m;
    for (auto c : {GoughStewartController::JointPd, GoughStewartController::CfcRigid,
                   GoughStewartController::CfcFriction}) {
      m[c] = run(c);
    }
    return m;
  }();
  return results;
}

TEST(GoughStewartCfc, CircleDerivativesMatchFiniteDifferences) {
  GoughStewartCircle c;
  const double h = 1e-6;
  for (double t : {0.05, 0.2, 0.31, 0.5, 0.75, 0.9}) {
    const GoughStewartDesired d = circleDesired(c, t), p = circleDesired(c, t + h),
                         m = circleDesired(c, t - h);
    EXPECT_LT(((p.position - m.position) / (2 * h) - d.twist.head<3>()).norm(), 1e-6) << t;
    EXPECT_LT(((p.twist - m.twist) / (2 * h) - d.twist_rate).norm(), 1e-5) << t;
  }
}

TEST(GoughStewartCfc, CircleIsClosedRestToRestWithThePeakSpeed) {
  GoughStewartCircle c;
  const GoughStewartDesired start = circleDesired(c, 0.0), end = circleDesired(c, c.duration());
  EXPECT_LT((start.position - end.position).norm(), 1e-12);
  EXPECT_EQ(end.twist.norm(), 0.0);
  EXPECT_NEAR(circleDesired(c, 0.5).twist.norm(), 1.0, 1e-12);
  // The plane is the x–y plane turned by 30° about x: a quarter turn rises by r sin 30°.
  const double quarter =  // just after the ramp, which covers v T_r / 2 < π r / 2
      c.ramp_time +
      (0.5 * 3.14159265358979323846 * c.radius - 0.5 * c.peak_speed * c.ramp_time) / c.peak_speed;
  EXPECT_NEAR(circleDesired(c, quarter).position.z() - c.centre.z(),
              c.radius * std::sin(c.inclination), 1e-9);
}

TEST(GoughStewartCfc, OptionsRejectBadValuesNamingTheField) {
  GoughStewartCfcOptions o;
  o.sample_time = -1;
  EXPECT_THROW(
      {
        try {
          o.validate();
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("sample_time"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  o = {};
  o.circle.ramp_time = 10.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  EXPECT_THROW(goughStewartControllerFromString("pid"), std::invalid_argument);
  EXPECT_EQ(goughStewartControllerFromString("cfc_rigid"), GoughStewartController::CfcRigid);
}

TEST(GoughStewartCfc, ExactModelWithFrictionFeedforwardTracksAlmostPerfectly) {
  const auto& r = nominal().at(GoughStewartController::CfcFriction);
  EXPECT_LT(r.peak_error, 2e-5);
  EXPECT_LT(r.peak_error, 0.05 * nominal().at(GoughStewartController::CfcRigid).peak_error);
}

TEST(GoughStewartCfc, FrictionCompensationCutsTheErrorsMarkedly) {
  const double rigid = nominal().at(GoughStewartController::CfcRigid).rms_error;
  EXPECT_LT(nominal().at(GoughStewartController::CfcFriction).rms_error, 0.2 * rigid);
  // Still with a 20 % mass error in the plant.
  const double mismatched = run(GoughStewartController::CfcFriction, 1.0, 1.2).rms_error;
  EXPECT_LT(mismatched, 0.5 * rigid);
}

TEST(GoughStewartCfc, RigidBodyFeedforwardHelpsMostlyInTheAccelerationPhases) {
  const auto& pd = nominal().at(GoughStewartController::JointPd);
  const auto& rigid = nominal().at(GoughStewartController::CfcRigid);
  EXPECT_LT(rigid.rms_error, pd.rms_error);
  // Mean error reduction where the desired acceleration is high vs where it is low (start,
  // dwell, the smoothstep's flat ends): the feedforward's inertial part matters where a is large.
  const GoughStewartCircle c;
  double peak = 0.0;
  for (double t : pd.t) peak = std::max(peak, circleDesired(c, t).twist_rate.norm());
  double high = 0.0, low = 0.0;
  int n_high = 0, n_low = 0;
  for (std::size_t k = 0; k < pd.t.size(); ++k) {
    const double a = circleDesired(c, pd.t[k]).twist_rate.norm();
    const double gain = pd.errors[k].norm() - rigid.errors[k].norm();
    if (a > 0.6 * peak) high += gain, ++n_high;
    if (a < 0.2 * peak) low += gain, ++n_low;
  }
  ASSERT_GT(n_high, 0);
  ASSERT_GT(n_low, 0);
  EXPECT_GT(high / n_high, 1.5 * (low / n_low));
}

TEST(GoughStewartCfc, ErrorsGrowWithSpeed) {
  const double slow = run(GoughStewartController::CfcRigid, 0.5).peak_error;
  EXPECT_LT(slow, nominal().at(GoughStewartController::CfcRigid).peak_error);
}

TEST(GoughStewartCfc, ZeroOrderHoldAtTheSampleTime) {
  const auto& fine = nominal().at(GoughStewartController::CfcFriction);
  ASSERT_GT(fine.t.size(), 2u);
  for (std::size_t k = 1; k < fine.t.size(); ++k)
    EXPECT_NEAR(fine.t[k] - fine.t[k - 1], 5e-4, 1e-15);
  // A held force lags the motion: the exact-model error comes from the hold and shrinks with it.
  const double coarse = run(GoughStewartController::CfcFriction, 1.0, 1.0, 2e-3).peak_error;
  EXPECT_GT(coarse, 2.0 * fine.peak_error);
}

TEST(GoughStewartCfc, ColumnsMatchTheRecord) {
  const auto cols = goughStewartCfcColumns();
  EXPECT_EQ(cols.size(), 1u + 8u * 6u);
  EXPECT_EQ(cols.front(), "t");
  EXPECT_EQ(cols.back(), "Qf6");
}

}  // namespace
}  // namespace flexplan
