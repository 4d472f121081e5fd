// flexplan identify, run as a user runs it: kinds without identification refuse it, and the data
// file is required.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;

class IdentifyCommand : public FlexplanCommand {};

TEST_F(IdentifyCommand, KindWithoutIdentificationRefusesWithExitTwo) {
  const CommandRun r = run("identify puma-point-to-point --data nonexistent.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("identify: not available for robot.type serial_chain"), std::string::npos)
      << r.err;
}

TEST_F(IdentifyCommand, DataIsRequired) { EXPECT_EQ(run("identify puma-point-to-point").code, 2); }

TEST_F(IdentifyCommand, ASecondRunIntoALockedFolderIsRefusedBeforeReadingTheData) {
  // --out was written without a lock after the fit: two runs into one folder replaced each
  // other's files. The data file is missing here: the folder must be refused before it is read.
  const flexplan::test::FolderLock busy(dir_ / "busy");
  ASSERT_TRUE(busy.locked());
  const CommandRun r = run("identify palida-circle --data missing.csv --out busy");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out busy: another flexplan run is writing this folder"), std::string::npos)
      << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(dir_ / "busy"));
}

TEST_F(IdentifyCommand, BadDataFileNamesFileLineAndColumn) {
  std::ofstream(dir_ / "bad.csv") << "t,x,y\n0,1,2\n1,oops,3\n";
  const CommandRun r = run("identify palida-circle --data bad.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.csv:3:2 (x): expected a finite number, got 'oops'"), std::string::npos)
      << r.err;
  std::ofstream(dir_ / "short.csv") << "t,x\n0,1\n";
  const CommandRun missing = run("identify palida-circle --data short.csv");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no column 'y'"), std::string::npos) << missing.err;
}

}  // namespace
