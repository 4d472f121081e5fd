// The sweep's plot (sweep_plot.cpp): a line over one key, a heat map over two.
#include "planning/studies/sweep.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/sweep_fixtures.hpp"

namespace flexplan {
namespace {

using namespace sweep_fixtures;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST_F(SweepRun, PlotDrawsLineAndHeatMap) {
  if (!haveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  const SweepReport two = runSweep(problem("yue2002-frm3"), smallArm(), armOptions("heat"));
  const SweepOptions o2 = armOptions("heat");
  const PlotReport heat = writeSweepPlot(two, o2.axes, false);
  EXPECT_TRUE(heat.warnings.empty()) << heat.warnings.front();
  EXPECT_TRUE(fs::exists(dir_ / "heat" / "sweep.png"));
  EXPECT_THAT(readFile(dir_ / "heat" / "sweep.gp"), HasSubstr("boxxyerror"));

  SweepOptions o1 = armOptions("line");
  o1.axes = {parseGridArgument("objective.type=peak_tip_deflection,rms_tip_deflection")};
  const SweepReport one = runSweep(problem("yue2002-frm3"), smallArm(), o1);
  const PlotReport line = writeSweepPlot(one, o1.axes, false);
  EXPECT_TRUE(line.warnings.empty()) << line.warnings.front();
  EXPECT_TRUE(fs::exists(dir_ / "line" / "sweep.png"));
  EXPECT_THAT(readFile(dir_ / "line" / "sweep.gp"),
              HasSubstr("\"rms_tip_deflection\" 1"));  // labelled tics
}

}  // namespace
}  // namespace flexplan
