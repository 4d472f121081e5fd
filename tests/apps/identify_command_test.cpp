// flexplan identify, run as a user runs it: kinds without identification refuse it, and the data
// file is required.
#include <gtest/gtest.h>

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

}  // namespace
