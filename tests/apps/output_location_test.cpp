// The output folder is made ready before any work (apps/output_location.hpp): a path that cannot
// be a folder is refused up front with exit 2, and two runs writing one folder are refused.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;
using flexplan::test::readFile;
namespace fs = std::filesystem;

/// A solve that would take a long time: refusals must come before it starts.
const std::string kSlowSolve =
    "solve yue2002-frm3 --optimizer ga --quiet --set optimizer.options.generations=100000"
    " --set optimizer.options.threads=1";

TEST_F(FlexplanCommand, SolveOutIntoAnExistingFileIsRefusedBeforeSolving) {
  std::ofstream(dir_ / "taken") << "not a folder\n";
  const CommandRun r = run(kSlowSolve + " --out taken");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out taken: expected a folder, but it is an existing file"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(readFile(dir_ / "taken"), "not a folder\n");
  EXPECT_EQ(r.out.find("status"), std::string::npos) << r.out;  // nothing was solved
}

TEST_F(FlexplanCommand, OutBelowAFileNamesTheFileInTheWay) {
  std::ofstream(dir_ / "taken") << "x";
  for (const std::string& verb : {kSlowSolve, std::string("simulate yue2002-frm3"),
                                  std::string("compare yue2002-frm3 --optimizers ga --quiet")}) {
    const CommandRun r = run(verb + " --out taken/run");
    EXPECT_EQ(r.code, 2) << verb << ": " << r.err;
    EXPECT_NE(r.err.find("cannot create the folder: taken is a file"), std::string::npos) << r.err;
  }
}

TEST_F(FlexplanCommand, ASecondRunIntoALockedFolderIsRefused) {
  fs::create_directories(dir_ / "busy");
  const int fd = ::open((dir_ / "busy").c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // as a running flexplan holds it
  const CommandRun r = run(kSlowSolve + " --out busy");
  ::close(fd);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("another flexplan run is writing this folder"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir_ / "busy"));
}

TEST_F(FlexplanCommand, TheLockIsReleasedWhenTheRunEnds) {
  for (int i = 0; i < 2; ++i) {
    const CommandRun r = run("simulate yue2002-frm3 -q --out sim --set simulation.output_dt=0.01");
    EXPECT_EQ(r.code, 0) << r.err;
  }
  EXPECT_TRUE(fs::exists(dir_ / "sim" / "summary.json"));
}

}  // namespace
