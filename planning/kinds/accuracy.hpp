#pragma once
// What the accuracy verb (flexplan accuracy) asks a robot kind and what it gets back: a static
// accuracy study of "real" robots (the nominal geometry plus geometric errors) — at one
// configuration, over the kind's pose grid or over random workspace poses — the same for every
// kind. A kind fills the parts of the report that fit its study: summary tables with per-sample
// rows and metrics (written as table files, samples.csv and summary.json), and/or named values
// (printed like the inspection verbs, one JSON object with --json) with files it wrote itself.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "planning/spec/problem_spec.hpp"
#include "planning/kinds/inspection.hpp"

namespace flexplan {

/// flexplan accuracy: where to evaluate and how many real robots to draw. At most one of grid,
/// samples > 0 and q; none of them asks for the kind's default study (a kind without one refuses).
struct AccuracyQuery {
  bool grid = false;                  ///< the kind's pose grid (the problem file's)
  int samples = 0;                    ///< > 0: this many random poses/configurations
  std::optional<int> robots;          ///< Monte Carlo robots; empty: the problem file's
  std::optional<unsigned long> seed;  ///< of the draws; empty: the problem file's
  std::optional<Eigen::VectorXd> q;   ///< one joint configuration instead (n)
  std::string out_dir;                ///< where the study's files go; empty: none
  /// Throws std::invalid_argument: samples >= 0, robots >= 1, at most one of grid, samples, q.
  void validate() const;
};

/// A table: a header and rows of numbers, with a unit per row label.
struct AccuracyTable {
  std::string name;                  ///< file stem, e.g. "table"
  std::string title;                 ///< Markdown heading
  std::vector<std::string> columns;  ///< first column: the row label
  std::vector<std::string> row_labels;
  Eigen::MatrixXd values;        ///< row_labels.size() x (columns.size() − 1)
  std::string markdown() const;  ///< "| col | ... |" with 4 significant digits
  std::string csv() const;       ///< full precision
};

struct AccuracyReport {
  std::vector<AccuracyTable> tables;  ///< summary tables (printed, and written as .md and .csv)
  AccuracyTable samples;              ///< one row per evaluated sample (samples.csv); may be empty
  std::vector<std::pair<std::string, double>> metrics;  ///< summary.json, in order
  std::vector<std::string> notes;     ///< the study's assumptions, printed under the tables
  InspectionReport values;            ///< named results (printed, or one JSON object)
  std::vector<std::string> lines;     ///< a summary as text
  std::vector<std::string> files;     ///< files the kind wrote into out_dir itself
  std::vector<std::string> warnings;  ///< e.g. plots not drawn
};

/// The accuracy verb (throws std::invalid_argument for a bad query).
struct AccuracyCapability {
  static constexpr const char* verb = "accuracy";
  std::function<AccuracyReport(const ProblemSpec&, const AccuracyQuery&)> accuracy;
};

}  // namespace flexplan
