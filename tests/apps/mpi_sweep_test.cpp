// `mpirun -np 3 flexplan sweep`: the same table as a serial sweep, failing and dying ranks.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/flexplan_command.hpp"

namespace flexplan::test {
namespace {

/// The seed arm simulated at its start point over 8 cases (1 element per link), into `out`.
std::string armSweep(const std::string& out) {
  std::string s =
      "sweep yue2002-frm3 --simulate --quiet --grid robot.payload.mass=0.05,0.1,0.15,0.2"
      " --grid robot.damping.beta=0,1e-3 --set simulation.output_dt=0.01 --out " +
      out;
  for (int i = 0; i < 3; ++i) s += " --set 'robot.links[" + std::to_string(i) + "].elements=1'";
  return s;
}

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
    GTEST_SKIP()
        << "flexplan was built without MPI (libopenmpi-dev not found): MPI sweep tests skipped";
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
  EXPECT_NE(resumed.out.find("(" + std::to_string(8 - failed) + " resumed"), std::string::npos)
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

}  // namespace
}  // namespace flexplan::test
