#pragma once
// Parameter sweeps (`flexplan sweep`): one problem file solved (or simulated at its
// start point) once per case, a case being one value for each swept key path, applied as a
// --set override after the base overrides.
//
// Cases. Axes a_1..a_k with values v_j[0..len_j-1]. Product: every combination, the last axis
// fastest (case index = Σ_j i_j · Π_{l>j} len_l, as nested loops in the order of the axes);
// zip: case i takes v_j[i] of every axis (all len_j equal). Case ids are the index zero-padded
// ("0007"); a case's run folder is <dir>/cases/<id>/ (run_output.hpp: summary.json,
// trajectory.csv, history.csv for solves, plots when asked).
//
// Files in the sweep directory, each written atomically (temp file + rename):
//   sweep.json  what was swept: problem hash (file + base overrides + optimizer), mode, zip and
//               the axes. Written before the first case; the identity used to resume. Also the
//               rank count of a distributed run ("ranks"; not part of the identity).
//   sweep.csv   case,<key 1>..<key k>,status,objective,violation,evaluations,wall_s,folder[,rank]; one
//               row per FINISHED case, always in case order, rewritten after every finished case
//               and only after that case's run folder is complete. folder is relative to dir.
//   sweep.png   --plot: objective over one swept key (line) or two (heat map), with gnuplot.
//
// Resume. Rerunning the same sweep (same sweep.json) skips the cases that have a row in
// sweep.csv and a summary.json in their folder; the others run again, in a folder cleared first
// (so files a killed run left behind do not survive). A sweep.json that differs (another grid,
// mode, problem file, --set or optimizer) is refused with std::invalid_argument saying what
// differs; SweepOptions::fresh discards the old results instead. -j, plots and quiet never
// change the identity.
//
// Parallel cases: SweepOptions::jobs threads, each taking the next case in order; rows,
// folders and numbers do not depend on jobs (every solver is deterministic for a seed and
// independent of its thread count). With jobs > 1 each case runs its optimizer single-threaded
// (fd_threads = 1 for Ipopt and NLopt, threads = 1 for the GA), so the machine is not
// oversubscribed; summary.json records the options as resolved from the file and overrides.
// Ipopt 3.11 calls MUMPS, which is not thread-safe: parallel Ipopt cases take turns inside
// Ipopt and overlap only in their model evaluations (the simulations, nearly all the time).
//
// Distributed cases (SweepOptions::remote, set by the MPI front end): ranks 1..R-1 of the job
// run cases too, each handed the next pending case as soon as it is free (a dynamic queue);
// this process (rank 0) runs cases as well and alone writes sweep.json and sweep.csv, so rows
// and numbers equal a serial run's; the `rank` column says which rank ran each case (0
// serially, when the column is left out). Every rank writes its own cases' run folders (a shared file system). A case that
// fails on any rank (an exception) becomes a row with status "failed" and a note; it has no
// summary.json, so a resume runs it again.
//
// Stopping: `stop` is polled before each case starts and on every solver progress report;
// once it returns true no case starts, running solves are asked to stop, and what they return
// is NOT recorded (they run again on resume). A --simulate case in flight is finished.
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planning/io/run_output.hpp"

namespace flexplan {

/// One swept key path and its values, each a YAML value applied as "key=value" (--set syntax).
struct SweepAxis {
  enum class Spacing { List, Linear, Log };
  std::string key;                  ///< e.g. "robot.links[0].length"
  std::vector<std::string> values;  ///< >= 1, verbatim YAML
  Spacing spacing = Spacing::List;  ///< how the values were given (plots use a log axis for Log)
};

/// Parses one --grid argument:
///   KEY=V1,V2,...     values verbatim (commas inside [], {} or quotes do not split)
///   KEY=LO:HI:N       N >= 2 values LO + (HI - LO) i / (N - 1), both ends included
///   KEY=LO:HI:N:log   N >= 2 values LO (HI / LO)^(i / (N - 1)); LO, HI > 0
/// Range values are written with 12 significant digits. Throws std::invalid_argument quoting
/// the argument and saying what was expected.
SweepAxis parseGridArgument(const std::string& argument);

struct SweepCase {
  int index = 0;                       ///< 0-based position in case order
  std::string id;                      ///< run-folder name: index zero-padded to >= 4 digits
  std::vector<std::string> values;     ///< one per axis (axis order)
  std::vector<std::string> overrides;  ///< "key=value", one per axis
};

/// The cases of the axes, in case order (header comment). Throws std::invalid_argument for no
/// axes, an axis without values, zip with unequal lengths (the message lists every length) or
/// more than 100 000 cases.
std::vector<SweepCase> sweepCases(const std::vector<SweepAxis>& axes, bool zip);

/// One finished case: a row of sweep.csv.
struct SweepRow {
  SweepCase sweep_case;
  std::string status;    ///< toString(SolveStatus), or "simulated" / "failed" with simulate
  bool success = false;  ///< Solved, Feasible or simulated
  double objective =
      std::numeric_limits<double>::quiet_NaN();  ///< f as solved (objective.scale applied)
  double violation = std::numeric_limits<double>::quiet_NaN();  ///< max violation there
  long evaluations = 0;  ///< model evaluations (1 for a simulated case)
  double wall_s = 0.0;   ///< the case's wall time: build, solve, record, write
  std::string folder;    ///< run folder relative to the sweep directory ("cases/0007")
  int rank = 0;          ///< the rank that ran it (0 when not distributed)
};

/// Runs cases in other processes; see "Distributed cases" above.
struct SweepRemote {
  int ranks = 1;  ///< processes in the job, this one included (1: not distributed)
  /// Runs `c` on rank `rank` (1..ranks-1) and returns its row, empty when it was stopped;
  /// throws std::runtime_error with the rank's message when the case failed there. Called from
  /// one thread per remote rank.
  std::function<std::optional<SweepRow>(int rank, const SweepCase& c)> run;
};

struct SweepOptions {
  std::vector<SweepAxis> axes;  ///< >= 1, distinct keys
  bool zip = false;             ///< zip the axes instead of their Cartesian product
  int jobs = 1;                 ///< cases run at once, [1, 256]
  bool simulate = false;        ///< simulate each case's start point instead of solving
  std::string optimizer;        ///< empty: the file's; another one drops the file's options
  std::string out_dir;          ///< empty: results/<problem name>/sweep
  bool case_plots = false;      ///< gnuplot figures in every case folder (slow)
  bool fresh = false;           ///< discard the results of a different sweep in out_dir
  SweepRemote remote;           ///< distributed run (not part of the sweep's identity)
  /// Throws std::invalid_argument: no axes, a duplicate or empty key, an axis without values,
  /// zip with unequal lengths, jobs out of range.
  void validate() const;
};

/// A row as one JSON object (every field; numbers round-trip exactly, NaN as null), and back
/// for the case `c` it belongs to. Throws std::invalid_argument for malformed text.
std::string sweepRowJson(const SweepRow& row);
SweepRow sweepRowFromJson(const std::string& text, const SweepCase& c);

/// The worker side of a distributed sweep: the sweep prepared exactly as runSweep prepares it
/// (the same arguments give the same cases), running single cases on request into their run
/// folders in the sweep directory. Throws like runSweep's preparation.
class SweepCaseRunner {
 public:
  SweepCaseRunner(const std::string& problem_path, const std::vector<std::string>& base_overrides,
                  const SweepOptions& options);
  ~SweepCaseRunner();
  int cases() const;
  const SweepCase& sweepCase(int index) const;
  /// Runs case `index` (0 <= index < cases()); empty when `stop` stopped its solve. Throws what
  /// the case throws (a run folder that cannot be written, ...).
  std::optional<SweepRow> run(int index, const std::function<bool()>& stop = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Where a sweep stands; handed to the progress callback after each case starts or ends.
struct SweepProgress {
  int total = 0;     ///< cases in the sweep
  int finished = 0;  ///< with a row in sweep.csv (resumed ones included)
  int resumed = 0;   ///< finished by an earlier run
  int failures = 0;  ///< finished without success
  int running = 0;
  double elapsed_s = 0.0;                                   ///< since this run started
  double eta_s = std::numeric_limits<double>::quiet_NaN();  ///< NaN until a case finished
};

/// Called from the worker threads, one call at a time: keep it short.
using SweepProgressCallback = std::function<void(const SweepProgress&)>;
/// Returns true once the sweep should stop (e.g. after Ctrl-C). Called from any thread.
using SweepStopRequest = std::function<bool()>;

struct SweepReport {
  std::string dir;  ///< the sweep directory
  std::string problem_name;
  std::vector<std::string> keys;   ///< swept key paths, axis order
  int total = 0;                   ///< cases
  int resumed = 0;                 ///< skipped: finished by an earlier run
  int ran = 0;                     ///< finished by this run
  int failures = 0;                ///< rows without success
  bool interrupted = false;        ///< stop() ended the run before every case finished
  std::vector<SweepRow> rows;      ///< finished cases, case order (= sweep.csv)
  std::vector<std::string> notes;  ///< e.g. "discarded a different sweep", case plot warnings
  bool complete() const { return static_cast<int>(rows.size()) == total; }
};

/// Runs the sweep of the problem file at `problem_path` (a path, not a name) with
/// `base_overrides` (--set, applied before each case's own). Every case's document is loaded
/// and posed before any case runs, so a bad key or value throws (ProblemFileError or
/// std::invalid_argument naming the case and the key) with nothing solved. Throws
/// std::runtime_error when a file cannot be written (the finished cases stay recorded).
SweepReport runSweep(const std::string& problem_path,
                     const std::vector<std::string>& base_overrides, const SweepOptions& options,
                     const SweepProgressCallback& progress = {}, const SweepStopRequest& stop = {});

/// The sweep.csv text of `rows` (in the given order) for the swept `keys`. Fields are quoted
/// (RFC 4180) when they contain a comma, quote or line break; numbers %.10g, NaN as "nan".
/// rank_column: the distributed form, with the `rank` column last.
std::string sweepCsvText(const std::vector<std::string>& keys, const std::vector<SweepRow>& rows,
                         bool rank_column = false);

/// sweep.png in report.dir: with one varying axis (or zip) the objective over its values, a
/// line; with two, a heat map with the values in the cells; failed cases marked. Values that
/// are not numbers are placed evenly and labelled. Never throws; gnuplot missing or failing,
/// nothing finished, or more than two varying axes give warnings instead. The script
/// (sweep.gp) and its data (sweep_plot.dat) stay in report.dir.
PlotReport writeSweepPlot(const SweepReport& report, const std::vector<SweepAxis>& axes, bool zip);

}  // namespace flexplan
