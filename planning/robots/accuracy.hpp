#pragma once
// What the accuracy verb (flexplan accuracy) asks a robot kind and what it gets back: a static
// accuracy study of "real" robots (the nominal geometry plus drawn errors) under the nominal
// controller, summarised in tables and per-sample rows, the same for every kind.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "planning/io/problem_spec.hpp"

namespace flexplan {

/// flexplan accuracy: where to evaluate and how many real robots to draw.
struct AccuracyQuery {
  bool grid = false;                  ///< the kind's pose grid (the problem file's)
  int samples = 0;                    ///< > 0: this many random poses/configurations instead
  std::optional<int> robots;          ///< Monte Carlo robots; empty: the problem file's
  std::optional<unsigned long> seed;  ///< of the draws; empty: the problem file's
  std::optional<Eigen::VectorXd> q;   ///< one joint configuration instead (n)
  std::string out_dir;                ///< where the verb writes its files; empty: none
  /// Throws std::invalid_argument: exactly one of grid, samples > 0, q; robots > 0.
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
  std::vector<AccuracyTable> tables;  ///< the summary tables (printed and written)
  AccuracyTable samples;              ///< one row per evaluated sample (samples.csv)
  std::vector<std::pair<std::string, double>> metrics;  ///< summary.json, in order
  std::vector<std::string> notes;  ///< the study's assumptions, printed under the tables
};

}  // namespace flexplan
