#pragma once
// The run folder: trajectory.csv, history.csv, summary.json and PNG
// plots, written from a RunRecord (and a SolveResult for solve). Robot-agnostic: everything
// comes from the record's columns, metrics and drawings.
//
// Every file is written atomically (to "<file>.tmp", then renamed), so an interrupted run never
// leaves a half-written file behind: a file is either the previous run's or this run's.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/nlp/nlp.hpp"
#include "planning/kinds/planning_problem.hpp"
#include "planning/output/atomic_file.hpp"
#include "planning/output/gnuplot.hpp"
#include "planning/spec/problem_spec.hpp"

namespace flexplan {

/// What summary.json says about the problem and the run besides the numbers.
struct RunContext {
  std::string command;                      ///< "solve" | "simulate"
  std::string problem_name;
  std::string problem_source;               ///< file it was loaded from
  std::string problem_hash;                 ///< problemHash() of the resolved document
  std::string resolved_yaml;                ///< the document after --set overrides
  SolverSpec optimizer;                     ///< resolved optimizer spec (name, seed, options)
  std::vector<std::string> variable_names;  ///< decision-variable names, for "x"
};

/// The context of a run of `spec` with decision variables named `variable_names`.
RunContext makeRunContext(const std::string& command, const ProblemSpec& spec,
                          std::vector<std::string> variable_names);

/// trajectory.csv: header = record.columns, one row per sample, %.10g.
void writeTrajectoryCsv(const std::filesystem::path& dir, const RunRecord& record);

/// history.csv: iteration,objective,violation,evaluations,elapsed_s.
void writeHistoryCsv(const std::filesystem::path& dir, const SolveResult& result);

/// summary.json of a solve: the result, the context and, from `record` (the simulation of
/// result.x), metrics and integrator statistics. NaN and ±inf are written as null.
void writeSummaryJson(const std::filesystem::path& dir, const RunContext& context,
                      const SolveResult& result, const RunRecord& record);

/// summary.json of a simulation of x without a solver: status "simulated" or "failed".
void writeSimulationSummaryJson(const std::filesystem::path& dir, const RunContext& context,
                                const Eigen::VectorXd& x, const RunRecord& record);

/// The summary.json text (as written by the functions above), for tests and printing.
std::string summaryJsonText(const RunContext& context, const SolveResult* result,
                            const Eigen::VectorXd& x, const RunRecord& record);

/// gnuplot commands (indented by two) that shade each span over the full height of the next
/// time plot ("set object <i> rect ... behind") and label it at its start.
std::string spanObjects(const std::vector<TimeSpan>& spans);

/// frames.dat's text: one gnuplot data block (index) per frame of record.frames, its polylines
/// separated by a blank line; "x y" per point for planar records, "x y z" otherwise.
std::string framesDataText(const RunRecord& record);

/// The plot clauses (each starting ", ") drawing the record's obstacles and targets, their data
/// files (obstacles.dat, obstacle_outlines.dat, targets.dat) written into dir: x–y for planar
/// records (plot), 3-D otherwise (splot).
std::string drawingExtras(const std::filesystem::path& dir, const RunRecord& record);

/// gnuplot (pngcairo) figures, from the CSVs written above (write them first):
///   joint<i>.png        q_i, qd_i, qdd_i, tau_i over t (stacked), limits dashed
///   tip_deflection.png  every "tip_*" column over t, in mm
///   frames.png          record.frames in the plane, obstacles and targets
///   convergence.png     from history.csv, when result is given and has a history
/// The gnuplot script (plots.gp) and data files (frames.dat, ...) stay in dir. The executable is
/// $FLEXPLAN_GNUPLOT or "gnuplot". Never throws for a missing or failing gnuplot: plots are not
/// essential, the report says what went wrong.
PlotReport writePlots(const std::filesystem::path& dir, const RunRecord& record,
                      const SolveResult* result);

// ---------------------------------------------------------------------------------------------
// The one pipeline solve → record → run folder, shared by the command, sweep, compare and Python.

/// problem.record(x); a failed record (ok = false, message) when the simulation throws anything
/// but std::invalid_argument (bad input stays an exception).
RunRecord recordAt(const PlanningProblem& problem, const Eigen::VectorXd& x);

/// The record of a solver's result: recordAt(result.x), or a failed record when the solver
/// returned no point of the problem's size.
RunRecord recordOfResult(const PlanningProblem& problem, const SolveResult& result);

/// A solve's run folder: summary.json, history.csv, trajectory.csv (when the record has samples)
/// and, with `plots`, the figures (their report returned; empty without). A file that cannot be
/// written (disk full, folder removed) does not stop the others: std::runtime_error listing the
/// failed files is thrown after all were tried.
PlotReport writeSolveRunFolder(const std::filesystem::path& dir, const ProblemSpec& spec,
                               const PlanningProblem& problem, const SolveResult& result,
                               const RunRecord& record, bool plots);

}  // namespace flexplan
