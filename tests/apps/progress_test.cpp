// The solve's progress reporter (apps/progress.cpp): off, it prints nothing; on and not on a
// terminal, the last state is drawn only on a terminal at finish(); a stop request turns the
// solver callback's answer to false.
#include "apps/progress.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <string>

#include "apps/signals.hpp"

namespace flexplan::cli {
namespace {

HistoryEntry entry(int iteration, double objective) {
  HistoryEntry e;
  e.iteration = iteration;
  e.objective = objective;
  e.evaluations = 10L * iteration;
  return e;
}

TEST(ProgressReporter, DisabledPrintsNothingAndLetsTheSolverGoOn) {
  ::testing::internal::CaptureStderr();
  {
    ProgressReporter progress(false);
    for (int i = 1; i <= 100; ++i) EXPECT_TRUE(progress.update(entry(i, 1.0 / i)));
    progress.finish();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST(ProgressReporter, OffATerminalFinishAddsNothingAndUpdatesAreRateLimited) {
  // Under ctest stderr is a pipe: a plain line at most every ~5 s, none at finish().
  ::testing::internal::CaptureStderr();
  {
    ProgressReporter progress(true);
    for (int i = 1; i <= 1000; ++i) progress.update(entry(i, 1.0));
    progress.finish();
  }
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_LE(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

TEST(ProgressReporter, AStopRequestAsksTheSolverToStop) {
  ProgressReporter progress(false);
  ASSERT_TRUE(progress.update(entry(1, 2.0)));
  std::raise(SIGTERM);  // the handlers the reporter installed turn it into a stop request
  EXPECT_FALSE(progress.update(entry(2, 1.0)));
  EXPECT_TRUE(ProgressReporter::interrupted());
  installStopHandlers();  // clears the request again for the tests after this one
  EXPECT_TRUE(progress.update(entry(3, 0.5)));
}

}  // namespace
}  // namespace flexplan::cli
