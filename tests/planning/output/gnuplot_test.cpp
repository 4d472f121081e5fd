#include "planning/output/gnuplot.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "support/scoped_env.hpp"

namespace flexplan {
namespace {
namespace fs = std::filesystem;

using testing::ScopedEnv;

class GnuplotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("flexplan_gnuplot_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string read(const std::string& name) const {
    std::ifstream in(dir_ / name, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }

  bool anyTmpLeft() const {
    for (const auto& entry : fs::directory_iterator(dir_))
      if (entry.path().extension() == ".tmp") return true;
    return false;
  }

  static GnuplotScriptOptions options() {
    return {"test.gp", "# test plots\n", "  set datafile separator \",\"\n"};
  }

  fs::path dir_;
};

TEST(Gnuplot, GpStringEscapesQuotesAndBackslashesAndFlattensNewlines) {
  EXPECT_EQ(gpString("plain"), "\"plain\"");
  EXPECT_EQ(gpString("say \"hi\""), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(gpString("C:\\dir"), "\"C:\\\\dir\"");
  EXPECT_EQ(gpString("two\nlines"), "\"two lines\"");
}

TEST(Gnuplot, ShellQuotedSurvivesTheShell) {
  EXPECT_EQ(shellQuoted("it's"), "'it'\\''s'");
  const std::string awkward = "a 'b' \"c\" $HOME `x` \\ ; d";
  const auto [status, output] = runCommand("printf %s " + shellQuoted(awkward));
  EXPECT_EQ(status, 0);
  EXPECT_EQ(output, awkward);
}

TEST(Gnuplot, CommandComesFromTheEnvironment) {
  {
    const ScopedEnv env("FLEXPLAN_GNUPLOT", "/opt/gp/bin/gnuplot");
    EXPECT_EQ(gnuplotCommand(), "/opt/gp/bin/gnuplot");
  }
  const ScopedEnv empty("FLEXPLAN_GNUPLOT", "");
  EXPECT_EQ(gnuplotCommand(), "gnuplot");
}

TEST(Gnuplot, RunCommandReportsStatusAndJoinsStderr) {
  const auto [status, output] = runCommand("sh -c 'echo out; echo err >&2; exit 3'");
  EXPECT_NE(status, 0);
  EXPECT_EQ(output, "out\nerr\n");
}

TEST(Gnuplot, OptionsValidateFileAndHeader) {
  EXPECT_NO_THROW((GnuplotScriptOptions{"plots.gp", "# a\n# b\n", ""}.validate()));
  EXPECT_THROW((GnuplotScriptOptions{"", "", ""}.validate()), std::invalid_argument);
  EXPECT_THROW((GnuplotScriptOptions{"sub/plots.gp", "", ""}.validate()), std::invalid_argument);
  EXPECT_THROW((GnuplotScriptOptions{"plots.gp", "not a comment\n", ""}.validate()),
               std::invalid_argument);
  EXPECT_THROW((GnuplotScriptOptions{"plots.gp", "# no newline", ""}.validate()),
               std::invalid_argument);
}

TEST(Gnuplot, FigureBlockSelectsAndSizesTheFigure) {
  const std::string block = gnuplotFigureBlock({"fig", "  plot x\n", 300, 200}, "  set grid\n");
  EXPECT_EQ(block,
            "if (figure eq \"all\" || figure eq \"fig\") {\n  reset\n  set grid\n"
            "  set terminal pngcairo noenhanced size 300,200 font \"sans,10\"\n"
            "  set output \"fig.png.tmp\"\n  plot x\n  unset output\n}\n");
}

TEST_F(GnuplotTest, MissingGnuplotIsAWarningAndTheScriptIsStillWritten) {
  const ScopedEnv env("FLEXPLAN_GNUPLOT", "/nonexistent/gnuplot");
  PlotReport report;
  EXPECT_NO_THROW(report = drawGnuplotFigures(dir_, options(), {{"a", "  plot x\n"}, {}}));
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_EQ(report.warnings[0], "/nonexistent/gnuplot not found: no plots written");
  EXPECT_TRUE(report.files.empty());
  const std::string script = read("test.gp");
  EXPECT_EQ(script.rfind("# test plots\nif (!exists(\"figure\")) figure = \"all\"\n", 0), 0u);
  EXPECT_NE(script.find("figure eq \"a\""), std::string::npos);
}

TEST_F(GnuplotTest, NoNamedFigureWritesNothing) {
  const PlotReport report = drawGnuplotFigures(dir_, options(), {{}, {}});
  EXPECT_TRUE(report.warnings.empty());
  EXPECT_FALSE(fs::exists(dir_ / "test.gp"));
}

TEST_F(GnuplotTest, FailingGnuplotIsAWarningPerFigure) {
  const ScopedEnv env("FLEXPLAN_GNUPLOT", "false");  // exists, always fails
  const PlotReport report =
      drawGnuplotFigures(dir_, options(), {{"a", "  plot x\n"}, {"b", "  plot x\n"}});
  ASSERT_EQ(report.warnings.size(), 2u);
  EXPECT_EQ(report.warnings[0], "gnuplot failed on a.png: ");
  EXPECT_EQ(report.warnings[1], "gnuplot failed on b.png: ");
  EXPECT_TRUE(report.files.empty());
  EXPECT_FALSE(anyTmpLeft());
}

TEST_F(GnuplotTest, DrawsARealPlotAndKeepsTheOtherFiguresWhenOneFails) {
  if (!gnuplotFound("gnuplot")) GTEST_SKIP() << "gnuplot is not installed";
  const ScopedEnv env("FLEXPLAN_GNUPLOT", "gnuplot");
  const PlotReport report = drawGnuplotFigures(
      dir_, options(), {{"good", "  plot x with lines\n", 120, 80}, {"bad", "  plot nosuchvar\n"}});
  ASSERT_EQ(report.files.size(), 1u);
  EXPECT_EQ(report.files[0], "good.png");
  EXPECT_EQ(read("good.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("gnuplot failed on bad.png: "), std::string::npos);
  EXPECT_NE(report.warnings[0].find("nosuchvar"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "bad.png"));
  EXPECT_FALSE(anyTmpLeft());
}

}  // namespace
}  // namespace flexplan
