#pragma once
// What `flexplan baselines` asks a robot kind (BaselinesCapability) and gets back: the motions a
// practitioner would use instead of an optimized plan (for a flexible arm: a straight-line
// quintic, and the same quintic convolved with input shapers), each simulated with the problem's
// own model, plus optionally the plan of a run folder; their scalar results in the kind's
// columns and one signal over time for an overlay plot. The table and plot writers here are
// generic: the kind chooses the columns.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "planning/nlp/formulation.hpp"
#include "planning/spec/problem_spec.hpp"

namespace flexplan {

struct BaselineQuery {
  /// Number of lowest modes the shapers are designed on (1 or 2).
  int modes = 1;
  /// The decision vector of a plan to compare (a run folder's x), and its label.
  std::optional<Eigen::VectorXd> plan_x;
  std::string plan_label = "optimized";
  /// How plan_x is posed: as the run's optimizer poses it (the solver registry's
  /// formulationFor(spec.optimizer.name)), so that its variables fit.
  Formulation formulation;
  /// Fair comparisons: each shaper applied to a quintic compressed so that the shaped motion
  /// lasts exactly the plan's duration ("<S>@equal"), and the shortest shaped quintic that
  /// respects the problem's limits ("<S>@min-time", a search on the duration).
  bool equal_duration = false;
  bool min_time = false;
  /// Throws std::invalid_argument: modes outside 1..2, an empty label.
  void validate() const;
};

/// One column of the table: a metric key of BaselineRun::values, its header and printf format.
struct BaselineColumn {
  std::string key;
  std::string header;             ///< with its unit, e.g. "peak deflection [mm]"
  double scale = 1.0;             ///< value shown = scale × value
  std::string format = "{:.4g}";  ///< fmt format of the shown value
};

struct BaselineRun {
  std::string name;            ///< short, file- and plot-friendly ("quintic", "ZVD@mid")
  std::string description;     ///< one line: how it was made
  std::vector<double> values;  ///< one per column, in the report's column order (NaN = n/a)
  bool ok = true;              ///< simulated to the end (else `message` says why)
  bool limits_respected = true;
  std::string violations;  ///< which limits are exceeded, "" when none
  std::string message;
  bool plotted = true;        ///< drawn in the overlay plot
  Eigen::VectorXd t, signal;  ///< the overlay plot's curve (signal in the unit of signal_label)
};

struct BaselineReport {
  std::string problem_name;
  std::vector<BaselineColumn> columns;
  std::string signal_label;  ///< y axis of the overlay, e.g. "tip deflection [mm]"
  std::vector<BaselineRun> runs;
  std::vector<std::string> notes;  ///< design data (mode frequencies, windows), one line each
  /// Time windows to shade in the overlay (the settling window after each arrival is per run:
  /// the kind gives the common one, e.g. after the unshaped arrival), s.
  std::optional<std::pair<double, double>> shaded;
};

/// baselines.md: a title, the notes, and one table row per run (name, the columns, limits, what).
std::string baselineMarkdown(const BaselineReport& report);
/// baselines.csv: name,<column keys>,ok,limits_respected,violations,description.
std::string baselineCsv(const BaselineReport& report);
/// baselines.dat: one gnuplot data block per run ("t signal" rows, two blank lines between).
std::string baselineSignalData(const BaselineReport& report);
/// The gnuplot commands that draw baselines.dat's plotted runs over each other.
std::string baselinePlotScript(const BaselineReport& report);

/// The baselines verb (throws std::invalid_argument for a bad query).
struct BaselinesCapability {
  static constexpr const char* verb = "baselines";
  std::function<BaselineReport(const ProblemSpec&, const BaselineQuery&)> baselines;
};

}  // namespace flexplan
