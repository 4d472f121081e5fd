// `mpirun -np 3 flexplan sweep|compare`: the same tables as serially, failing and dying ranks.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/flexplan_command.hpp"

namespace flexplan::test {
namespace {

std::vector<std::vector<std::string>> csvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::istringstream f(line);
    for (std::string field; std::getline(f, field, ',');) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

/// sweep.csv without wall_s, and without the rank column when `ranked`: what must equal.
std::string comparable(const std::string& csv, bool ranked) {
  std::string out;
  for (std::vector<std::string> row : csvRows(csv)) {
    if (ranked) row.pop_back();
    row.erase(row.end() - 2);  // wall_s, before folder
    for (const std::string& f : row) out += f + ",";
    out += "\n";
  }
  return out;
}

class MpiSweep : public FlexplanCommand {
 protected:
  void SetUp() override {
#ifndef FLEXPLAN_TEST_MPIEXEC
    GTEST_SKIP() << "flexplan was built without MPI (libopenmpi-dev not found, or no mpirun): "
                    "MPI sweep and compare tests skipped";
#endif
    FlexplanCommand::SetUp();
  }

  /// `flexplan <args>` on 3 ranks, with `env` (shell words) set.
  CommandRun mpirun(const std::string& args, const std::string& env = "") const {
#ifdef FLEXPLAN_TEST_MPIEXEC
    return run(args, std::string(FLEXPLAN_TEST_MPIEXEC) +
                         " --oversubscribe --allow-run-as-root -np 3" +
                         (env.empty() ? "" : " -x " + env));
#else
    return run(args);
#endif
  }
};

TEST_F(MpiSweep, ThreeRanksWriteTheSerialTableWithARankColumn) {
  const CommandRun serial = run(armSweep("serial"));
  ASSERT_EQ(serial.code, 0) << serial.err;
  const CommandRun mpi = mpirun(armSweep("mpi"));
  ASSERT_EQ(mpi.code, 0) << mpi.err;
  const std::string csv = readFile(dir_ / "mpi" / "sweep.csv");
  EXPECT_EQ(comparable(csv, true), comparable(readFile(dir_ / "serial" / "sweep.csv"), false));
  const auto rows = csvRows(csv);
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_EQ(rows[0].back(), "rank");
  std::set<std::string> ranks;
  for (std::size_t i = 1; i < rows.size(); ++i) ranks.insert(rows[i].back());
  for (const std::string& r : ranks) EXPECT_TRUE(r == "0" || r == "1" || r == "2") << r;
  EXPECT_EQ(nlohmann::json::parse(readFile(dir_ / "mpi" / "sweep.json"))["ranks"], 3);
  for (int c = 0; c < 8; ++c)
    EXPECT_TRUE(fs::exists(dir_ / "mpi" / "cases" / ("000" + std::to_string(c)) / "summary.json"));
  // Only rank 0 reports.
  EXPECT_EQ(mpi.out.find("sweep folder:"), mpi.out.rfind("sweep folder:"));
}

TEST_F(MpiSweep, ACaseFailingOnARankIsAFailedRowAndResumeRunsItAgain) {
  const CommandRun faulty = mpirun(armSweep("s"), "FLEXPLAN_MPI_FAULT=throw:2");
  EXPECT_EQ(faulty.code, 1) << faulty.err;  // ran, but some cases did not succeed
  EXPECT_NE(faulty.err.find("failed on rank 2: injected fault"), std::string::npos) << faulty.err;
  const auto rows = csvRows(readFile(dir_ / "s" / "sweep.csv"));
  ASSERT_EQ(rows.size(), 9u);  // every case has its row: the job went on
  int failed = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const bool on_two = rows[i].back() == "2";
    failed += on_two;
    EXPECT_EQ(rows[i][3] == "failed", on_two) << rows[i][0];
  }
  EXPECT_GE(failed, 1);
  const CommandRun resumed = mpirun(armSweep("s"));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find(std::string("(").append(std::to_string(8 - failed)).append(" resumed")), std::string::npos)
      << resumed.out;
  ASSERT_EQ(run(armSweep("serial")).code, 0);
  EXPECT_EQ(comparable(readFile(dir_ / "s" / "sweep.csv"), true),
            comparable(readFile(dir_ / "serial" / "sweep.csv"), false));
}

TEST_F(MpiSweep, ARankThatDiesEndsTheJobWithAnErrorAndARerunResumes) {
  const CommandRun dying = mpirun(armSweep("s"), "FLEXPLAN_MPI_FAULT=die:1");
  EXPECT_NE(dying.code, 0);
  const CommandRun rerun = mpirun(armSweep("s"));
  ASSERT_EQ(rerun.code, 0) << rerun.err;
  ASSERT_EQ(run(armSweep("serial")).code, 0);
  EXPECT_EQ(comparable(readFile(dir_ / "s" / "sweep.csv"), true),
            comparable(readFile(dir_ / "serial" / "sweep.csv"), false));
  // A serial run resumes a distributed one (and keeps its rows).
  const CommandRun serial_resume = run(armSweep("s"));
  ASSERT_EQ(serial_resume.code, 0) << serial_resume.err;
  EXPECT_NE(serial_resume.out.find("(8 resumed"), std::string::npos) << serial_resume.out;
}

// ----------------------------------------------------------------------------------- compare

/// Three optimizers, `runs` runs each, on the parking problem with a small budget, into `out`.
std::string parkingCompare(const std::string& out, int runs = 2) {
  return "compare diffdrive-parking --optimizers nlopt:LN_COBYLA,ga,nlopt:LD_SLSQP --runs " +
         std::to_string(runs) + " --budget evaluations=25 --option ga:population=8 --quiet --out " +
         out;
}

/// compare.csv without wall_s and the rank column: what must equal the serial table.
std::string comparableRuns(const std::string& csv) {
  std::string out;
  const auto rows = csvRows(csv);
  if (rows.empty()) return out;
  std::vector<bool> keep;
  for (const std::string& name : rows[0]) keep.push_back(name != "wall_s" && name != "rank");
  for (const auto& row : rows) {
    for (std::size_t j = 0; j < row.size() && j < keep.size(); ++j)
      if (keep[j]) out += row[j] + ",";
    out += "\n";
  }
  return out;
}

using MpiCompare = MpiSweep;

TEST_F(MpiCompare, ThreeRanksWriteTheSerialTablesWithARankColumn) {
  const CommandRun serial = run(parkingCompare("serial"));
  ASSERT_EQ(serial.code, 0) << serial.err;
  const CommandRun mpi = mpirun(parkingCompare("mpi"));
  ASSERT_EQ(mpi.code, 0) << mpi.err;
  const std::string csv = readFile(dir_ / "mpi" / "compare.csv");
  EXPECT_EQ(comparableRuns(csv), comparableRuns(readFile(dir_ / "serial" / "compare.csv")));
  EXPECT_FALSE(readFile(dir_ / "mpi" / "compare_history.csv").empty());
  const auto rows = csvRows(csv);
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_EQ(rows[0].back(), "rank");
  std::set<std::string> ranks;
  for (std::size_t i = 1; i < rows.size(); ++i) ranks.insert(rows[i].back());
  for (const std::string& r : ranks) EXPECT_TRUE(r == "0" || r == "1" || r == "2") << r;
  EXPECT_GE(ranks.size(), 2u) << "the runs were not spread";
  EXPECT_NE(readFile(dir_ / "mpi" / "compare.md").find("distributed over 3 MPI ranks"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "mpi" / "compare_profile.png") ||
              mpi.err.find("gnuplot") != std::string::npos);
  EXPECT_EQ(mpi.out.find("outputs:"), mpi.out.rfind("outputs:"));  // only rank 0 reports
}

TEST_F(MpiCompare, ARunFailingOnARankIsReportedAndTheJobGoesOn) {
  const CommandRun faulty = mpirun(parkingCompare("c"), "FLEXPLAN_MPI_FAULT=throw:2");
  EXPECT_NE(faulty.err.find("failed on rank 2: injected fault"), std::string::npos) << faulty.err;
  const auto rows = csvRows(readFile(dir_ / "c" / "compare.csv"));
  ASSERT_EQ(rows.size(), 7u);  // every run has its row: the job went on
  int failed = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const bool on_two = rows[i].back() == "2";
    failed += on_two;
    EXPECT_EQ(rows[i][5] == "SolverError", on_two) << rows[i][0] << " run " << rows[i][1];
  }
  EXPECT_GE(failed, 1);
  // Exit code as serially: 0 when some run is feasible, 1 when none is.
  bool feasible = false;
  for (std::size_t i = 1; i < rows.size(); ++i) feasible = feasible || rows[i][7] == "true";
  EXPECT_EQ(faulty.code, feasible ? 0 : 1) << faulty.err;
}

// OpenMPI 4 ends the whole job when a rank exits; the runs rank 0 had received are in the
// tables. Rank 1 dies on its second run (of 12, so it gets a second): its first was recorded
// before it was handed another.
TEST_F(MpiCompare, ARankThatDiesEndsTheJobAndTheFinishedRunsStayWritten) {
  const CommandRun dying = mpirun(parkingCompare("d", 4), "FLEXPLAN_MPI_FAULT=die:1:1");
  EXPECT_NE(dying.code, 0);
  const CommandRun serial = run(parkingCompare("serial", 4));
  ASSERT_EQ(serial.code, 0) << serial.err;
  const auto kept = csvRows(comparableRuns(readFile(dir_ / "d" / "compare.csv")));
  const std::string all = comparableRuns(readFile(dir_ / "serial" / "compare.csv"));
  ASSERT_GE(kept.size(), 2u) << "no finished run was kept";
  EXPECT_LT(kept.size(), 13u);
  for (const auto& row : kept) {
    std::string line;
    for (const std::string& f : row) line += f + ",";
    EXPECT_NE(all.find(line + "\n"), std::string::npos) << line;  // each kept row is the serial one
  }
}

// ------------------------------------------------------------------------------------- solve

std::string parkingGa(const std::string& out) {
  return "solve diffdrive-parking --optimizer ga --quiet --set "
         "'optimizer.options={population: 12, generations: 4, islands: 2, threads: 1}' --out " +
         out;
}

using MpiSolve = MpiSweep;

// Each generation is evaluated in three shares, one per rank: the run equals the one-rank run.
TEST_F(MpiSolve, TheGaSharesItsGenerationsAndGivesTheOneRankRun) {
  const CommandRun serial = run(parkingGa("one"));
  const CommandRun mpi = mpirun(parkingGa("three"));
  ASSERT_EQ(mpi.code, serial.code) << mpi.err;
  auto summary = [&](const std::string& folder) {
    nlohmann::json j = nlohmann::json::parse(readFile(dir_ / folder / "summary.json"));
    j.erase("wall_time_s");
    j["simulation"].erase("wall_time_s");
    j.erase("command");
    return j;
  };
  EXPECT_EQ(summary("three"), summary("one"));
  EXPECT_GT(summary("one")["evaluations"].get<long>(), 12);
  // Rank 2 evaluates a share of every generation: a fault there is the run's error.
  const CommandRun faulty = mpirun(parkingGa("f"), "FLEXPLAN_MPI_FAULT=throw:2:1");
  EXPECT_NE(faulty.code, 0);
  EXPECT_NE(faulty.err.find("rank 2: injected fault"), std::string::npos) << faulty.err;
}

}  // namespace
}  // namespace flexplan::test
