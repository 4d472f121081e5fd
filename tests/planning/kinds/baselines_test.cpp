// The generic baseline table and overlay writers: the kind's columns, scaled and formatted, one
// row per motion, the plotted runs only in the overlay.
#include "planning/kinds/baselines.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace flexplan {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

BaselineReport report() {
  BaselineReport r;
  r.problem_name = "p";
  r.columns = {{"peak", "peak [mm]", 1e3, "{:.2f}"}, {"duration", "duration [s]"}};
  r.signal_label = "tip [mm]";
  BaselineRun a;
  a.name = "quintic";
  a.description = "straight";
  a.values = {0.00712, 2.0};
  a.t = Eigen::Vector2d(0.0, 1.0);
  a.signal = Eigen::Vector2d(0.0, 7.12);
  BaselineRun b = a;
  b.name = "ZV@start";
  b.values = {0.0015, NAN};
  b.limits_respected = false;
  b.violations = "tau1 4 > 3.5";
  b.plotted = false;
  r.runs = {a, b};
  r.notes = {"modes: 3 Hz"};
  r.shaded = std::pair<double, double>{2.0, 3.0};
  return r;
}

TEST(Baselines, MarkdownHasTheColumnsScaledAndTheLimits) {
  const std::string md = baselineMarkdown(report());
  EXPECT_THAT(md, HasSubstr("| motion | peak [mm] | duration [s] | limits respected | how |"));
  EXPECT_THAT(md, HasSubstr("| quintic | 7.12 | 2 | yes | straight |"));
  EXPECT_THAT(md, HasSubstr("| ZV@start | 1.50 | — | no: tau1 4 > 3.5 | straight |"));
  EXPECT_THAT(md, HasSubstr("- modes: 3 Hz"));
}

TEST(Baselines, CsvKeepsTheUnscaledValues) {
  const std::string csv = baselineCsv(report());
  EXPECT_THAT(csv, HasSubstr("name,peak,duration,ok,limits_respected,violations,description\n"));
  EXPECT_THAT(csv, HasSubstr("quintic,0.00712,2,true,true,\"\",\"straight\"\n"));
  EXPECT_THAT(csv, HasSubstr("ZV@start,0.0015,nan,true,false,\"tau1 4 > 3.5\""));
}

TEST(Baselines, OverlayDrawsThePlottedRunsFromTheirBlocks) {
  const BaselineReport r = report();
  const std::string data = baselineSignalData(r);
  EXPECT_THAT(data, HasSubstr("# quintic\n0 0\n1 7.12\n\n\n# ZV@start\n"));
  const std::string script = baselinePlotScript(r);
  EXPECT_THAT(script,
              HasSubstr("\"baselines.dat\" index 0 using 1:2 with lines lw 2 title \"quintic\""));
  EXPECT_THAT(script, Not(HasSubstr("index 1")));
  EXPECT_THAT(script, HasSubstr("set object 1 rect from 2, graph 0 to 3, graph 1"));
}

TEST(Baselines, QueryIsValidated) {
  BaselineQuery q;
  q.modes = 3;
  EXPECT_THROW(q.validate(), std::invalid_argument);
  q.modes = 2;
  EXPECT_NO_THROW(q.validate());
}

}  // namespace
}  // namespace flexplan
