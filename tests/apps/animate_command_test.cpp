// flexplan animate and solve --animate: a GIF of the run folder's plan (deflection magnified),
// bad run folders refused with exit code 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "support/flexplan_command.hpp"

namespace {

namespace fs = std::filesystem;
using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;
using ::testing::HasSubstr;

class AnimateCommand : public FlexplanCommand {};

const std::string kCoarse =
    " --set robot.links[0].elements=1 --set robot.links[1].elements=1 --set "
    "robot.links[2].elements=1"
    " --set simulation.output_dt=0.01";

bool hasGnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

TEST_F(AnimateCommand, AnimatesARunFolderIncludingTheSettlingWindow) {
  ASSERT_EQ(run("simulate yue2002-frm3 --out run" + kCoarse).code, 0);
  const CommandRun r = run("animate run --fps 10 --scale 40");
  const std::string script = readFile(dir_ / "run" / "animation.gp");
  // 2 s of motion + the 1 s settling window at 10 images per second: 31 images.
  EXPECT_THAT(script, HasSubstr("do for [i = 0:30]"));
  EXPECT_THAT(script, HasSubstr("deflection x40"));
  if (!hasGnuplot()) GTEST_SKIP() << "no gnuplot";
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("animation.gif (31 images)"));
  EXPECT_EQ(readFile(dir_ / "run" / "animation.gif").substr(0, 6), "GIF89a");
}

TEST_F(AnimateCommand, SolveWritesItIntoTheRunFolder) {
  const CommandRun r =
      run("solve diffdrive-parking --optimizer ga --quiet --out s --animate --fps 5"
          " --set optimizer.options.population=4 --set optimizer.options.generations=1"
          " --set optimizer.options.threads=1");
  ASSERT_LE(r.code, 1) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "s" / "animation.gp"));
  EXPECT_THAT(readFile(dir_ / "s" / "animation.gp"), HasSubstr("obstacles.dat"));
}

}  // namespace
