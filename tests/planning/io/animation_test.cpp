// The animated GIF of a record: one image per frame on fixed axes, 2-D or 3-D as the record
// says, obstacles and targets drawn, and a real GIF when gnuplot is there.
#include "planning/io/animation.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "planning/output/gnuplot.hpp"

namespace flexplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

RunRecord swinging(bool planar) {
  RunRecord r;
  r.planar = planar;
  for (int f = 0; f < 5; ++f) {
    Eigen::Matrix3Xd link(3, 2);
    link.col(0).setZero();
    link.col(1) << std::cos(0.3 * f), std::sin(0.3 * f), planar ? 0.0 : 0.5;
    r.frames.push_back({0.1 * f, {link}});
  }
  r.targets = {Eigen::Vector3d(1, 0, 0)};
  ObstacleSpec o;
  o.shape = ObstacleSpec::Shape::Cylinder;
  o.center = Eigen::Vector3d(2, 2, 0);
  o.radius = 0.5;
  r.obstacles = {o};
  return r;
}

fs::path freshDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("flexplan_animation_" + name + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Animation, PlanarScriptHasOneImagePerFrameOnFixedAxes) {
  const fs::path dir = freshDir("planar");
  AnimationOptions o;
  o.fps = 25;
  o.title = "swing";
  o.deflection_scale = 50;
  const std::string s = animationScript(dir, swinging(true), o);
  EXPECT_THAT(s, HasSubstr("set term gif animate delay 4 size 800,700"));
  EXPECT_THAT(s, HasSubstr("do for [i = 0:4]"));
  EXPECT_THAT(s, HasSubstr("times = \"0.000 0.100 0.200 0.300 0.400\""));
  EXPECT_THAT(s, HasSubstr("plot \"animation.dat\" index i"));
  EXPECT_THAT(s, HasSubstr("\"swing, deflection x50\""));
  EXPECT_THAT(s, HasSubstr("obstacles.dat"));  // the cylinder as a disc
  // The x range covers the obstacle's rim (2.5) and the links, padded.
  EXPECT_THAT(s, HasSubstr("set xrange [-0.2:2.7]"));
  fs::remove_all(dir);
}

TEST(Animation, SpatialRecordsAreDrawnIn3D) {
  const fs::path dir = freshDir("spatial");
  const std::string s = animationScript(dir, swinging(false), {});
  EXPECT_THAT(s, HasSubstr("splot \"animation.dat\" index i"));
  EXPECT_THAT(s, HasSubstr("set zrange"));
  fs::remove_all(dir);
}

TEST(Animation, WritesAGifWhenGnuplotIsThere) {
  const fs::path dir = freshDir("gif");
  const PlotReport report = writeAnimation(dir, swinging(true), {});
  if (!gnuplotFound(gnuplotCommand())) {
    ASSERT_EQ(report.warnings.size(), 1u);
    GTEST_SKIP() << "no gnuplot";
  }
  ASSERT_EQ(report.files, std::vector<std::string>{"animation.gif"})
      << (report.warnings.empty() ? "" : report.warnings[0]);
  std::ifstream in(dir / "animation.gif", std::ios::binary);
  std::string magic(6, '\0');
  in.read(magic.data(), 6);
  EXPECT_EQ(magic, "GIF89a");
  EXPECT_TRUE(fs::exists(dir / "animation.gp"));
  EXPECT_FALSE(fs::exists(dir / "animation.gif.tmp"));
  fs::remove_all(dir);
}

TEST(Animation, BadOptionsAndEmptyRecords) {
  AnimationOptions o;
  o.fps = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.file = "a.png";
  EXPECT_THROW(o.validate(), std::invalid_argument);
  const PlotReport none = writeAnimation(fs::temp_directory_path(), RunRecord{}, {});
  EXPECT_TRUE(none.files.empty());
  ASSERT_EQ(none.warnings.size(), 1u);
}

}  // namespace
}  // namespace flexplan
