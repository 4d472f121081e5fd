#pragma once
// Private to the sweep implementation (sweep*.cpp): what its parts share. Not part of the API.
//   sweep_grid.cpp    --grid arguments, cases, SweepOptions::validate
//   sweep_resume.cpp  sweep.csv (text, reading it back), sweep.json, resume / --fresh
//   sweep_runner.cpp  one case, and the run of the pending cases (-j, stop, progress)
//   sweep_plot.cpp    sweep.png
//   sweep.cpp         preparation and runSweep
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "planning/spec/problem_spec.hpp"
#include "planning/studies/sweep.hpp"

namespace flexplan::sweep_detail {

/// Every case's document loaded and posed before anything runs.
struct PreparedSweep {
  std::string problem_name;
  std::string base_hash;
  std::vector<std::string> keys;
  std::vector<SweepCase> cases;
  std::vector<ProblemSpec> specs;  ///< one per case
  std::filesystem::path dir;
};

// sweep_grid.cpp

/// The whole of `text` (blanks around it ignored) as a finite number, else empty.
std::optional<double> parseNumber(const std::string& text);

// sweep.cpp

/// Every case loaded and posed (runSweep's preparation); throws for bad input.
PreparedSweep prepare(const std::string& path, const std::vector<std::string>& base_overrides,
                      const SweepOptions& options);

// sweep_resume.cpp

/// The file's bytes; empty when it cannot be read.
std::string readText(const std::filesystem::path& path);
/// Solved, Feasible or simulated.
bool isSuccessStatus(const std::string& status);
/// Rewrites sweep.csv in `dir` (atomically) with the finished `rows`, in the given order.
void writeSweepCsv(const std::filesystem::path& dir, const std::vector<std::string>& keys,
                   const std::vector<SweepRow>& rows, bool rank_column);
/// Resumes, starts fresh or refuses, per the manifest in the sweep directory; writes the new one
/// (the identity of this sweep: `problem_path`, `base_overrides` and the options). Returns one
/// entry per case, set for the cases an earlier run finished.
std::vector<std::optional<SweepRow>> openSweepDir(const PreparedSweep& p, const SweepOptions& o,
                                                  const std::string& problem_path,
                                                  const std::vector<std::string>& base_overrides,
                                                  std::vector<std::string>& notes);

// sweep_runner.cpp

/// Writes sweep.csv with the finished `rows`, runs the others (options.jobs at once) and
/// reports what is finished; rethrows the first fatal error.
SweepReport runCases(const PreparedSweep& p, const SweepOptions& o,
                     const SweepProgressCallback& progress, const SweepStopRequest& stop,
                     std::vector<std::optional<SweepRow>> rows);

}  // namespace flexplan::sweep_detail
