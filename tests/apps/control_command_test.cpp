// flexplan simulate --controller, run as a user runs it: kinds without controllers refuse it.
#include <gtest/gtest.h>

#include <string>

#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;

class ControlCommand : public FlexplanCommand {};

TEST_F(ControlCommand, KindWithoutControllersRefusesWithExitTwo) {
  const CommandRun r = run("simulate puma-point-to-point --controller joint_pd");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--controller: not available for robot.type serial_chain"),
            std::string::npos)
      << r.err;
}

TEST_F(ControlCommand, ControllerIsNotCombinedWithAGoal) {
  const CommandRun r = run("simulate puma-point-to-point --controller joint_pd --x 1");
  EXPECT_EQ(r.code, 2);
}

}  // namespace
