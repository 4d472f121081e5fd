// Command-line value checks (apps/cli_checks.hpp): short "expected ..., got ..." messages, exit 2,
// and blank names refused instead of taken as "not given".
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "apps/cli_checks.hpp"
#include "support/flexplan_command.hpp"

namespace {

using flexplan::test::CommandRun;
using flexplan::test::FlexplanCommand;

TEST(EditDistance, CountsInsertionsDeletionsSubstitutionsAndSwaps) {
  using flexplan::cli::editDistance;
  EXPECT_EQ(editDistance("solve", "solve"), 0u);
  EXPECT_EQ(editDistance("slove", "solve"), 1u);  // two neighbours swapped: one typo
  EXPECT_EQ(editDistance("solv", "solve"), 1u);
  EXPECT_EQ(editDistance("solvee", "solve"), 1u);
  EXPECT_EQ(editDistance("salve", "solve"), 1u);
  EXPECT_EQ(editDistance("", "list"), 4u);
  EXPECT_EQ(editDistance("kitten", "sitting"), 3u);
}

TEST(NearestName, SuggestsATypoOfANameNotAnotherWord) {
  using flexplan::cli::nearestName;
  const std::vector<std::string> verbs = {"list", "check", "simulate", "solve", "sweep"};
  EXPECT_EQ(nearestName("slove", verbs), "solve");
  EXPECT_EQ(nearestName("chekc", verbs), "check");
  EXPECT_EQ(nearestName("simulat", verbs), "simulate");
  EXPECT_EQ(nearestName("frobnicate", verbs), "");
  EXPECT_EQ(nearestName("ls", verbs), "");  // two edits of a four-letter word is another word
}

TEST(UnknownSubcommand, NamesTheVerbsAndOnlyRefusesWhatNoneOfThemIs) {
  CLI::App app;
  app.add_subcommand("solve");
  app.add_subcommand("sweep");
  const auto message = [&](std::vector<const char*> argv) {
    argv.insert(argv.begin(), "flexplan");
    return flexplan::cli::unknownSubcommand(app, static_cast<int>(argv.size()), argv.data());
  };
  EXPECT_EQ(message({"slove", "p"}),
            "unknown command 'slove' (expected one of: solve, sweep); did you mean 'solve'?");
  EXPECT_EQ(message({"solve", "p"}), "");
  EXPECT_EQ(message({"--help"}), "");
  EXPECT_EQ(message({}), "");
}

TEST_F(FlexplanCommand, NegativeSeedIsRefusedInsteadOfWrapping) {
  for (const char* args : {"solve yue2002-frm3 --quiet --seed -1",
                           "check yue2002-frm3 --gradients --random 1 --seed -1",
                           "compare yue2002-frm3 --optimizers ga --quiet --seed -1"}) {
    const CommandRun r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find("expected a number >= 0, got \"-1\""), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("18446744073709551615"), std::string::npos) << r.err;
  }
}

TEST_F(FlexplanCommand, RangeErrorsAreShort) {
  const CommandRun r = run("simulate yue2002-frm3 --dt -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("expected a number > 0, got \"-1\""), std::string::npos) << r.err;
  EXPECT_LT(r.err.size(), 200u) << r.err;  // CLI11's own check printed the largest double in full
}

TEST_F(FlexplanCommand, BlankOptimizerIsBadInput) {
  for (const std::string& name : {std::string("''"), std::string("' '")}) {
    const CommandRun r = run("solve yue2002-frm3 --quiet --optimizer " + name);
    EXPECT_EQ(r.code, 2) << name << ": " << r.out;
    EXPECT_NE(r.err.find("expected a name"), std::string::npos) << r.err;
  }
}

TEST_F(FlexplanCommand, EmptyListEntriesAreRefusedNotDropped) {
  // CLI11's delimiter dropped the empty entry: "ga," ran the GA alone with exit 0.
  for (const char* args : {"compare yue2002-frm3 --quiet --optimizers ga,",
                           "compare yue2002-frm3 --quiet --optimizers ,ga",
                           "compare yue2002-frm3 --quiet --optimizers ga,,ipopt"}) {
    const CommandRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_NE(r.err.find("--optimizers"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("expected a value in every entry"), std::string::npos) << r.err;
  }
  // The number lists share the check: "0.1,,0.3" was two numbers.
  const CommandRun r = run("modes yue2002-frm3 --at 0.1,,0.3");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("--at"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("entry 2 is empty"), std::string::npos) << r.err;
  const CommandRun bad = run("modes yue2002-frm3 --at 0.1,x,0.3");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.err.find("expected a number, got \"x\""), std::string::npos) << bad.err;
}

}  // namespace
