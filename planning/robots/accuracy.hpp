#pragma once
// What the accuracy verb (flexplan accuracy) asks a robot kind and what it gets back: a static
// accuracy study of the robot's kinematic error model — at one configuration, or over random
// workspace poses with files (tables, plots) written to a folder — the same for every kind.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "planning/robots/inspection.hpp"

namespace flexplan {

/// flexplan accuracy: one configuration (q) or `samples` random poses (0: the kind's default).
struct AccuracyQuery {
  int samples = 0;                    ///< >= 0
  std::optional<int> robots;          ///< Monte Carlo robots per pose; empty: the problem file's
  std::optional<unsigned long> seed;  ///< of the draws; empty: the problem file's
  std::optional<Eigen::VectorXd> q;   ///< one joint configuration instead (n)
  std::string out_dir;                ///< where a sampled study writes its files
  /// Throws std::invalid_argument: samples >= 0, robots >= 1, not both q and samples > 0.
  void validate() const;
};

struct AccuracyReport {
  InspectionReport values;            ///< named results (printed, or one JSON object)
  std::vector<std::string> lines;     ///< the study's summary as text
  std::vector<std::string> files;     ///< written into out_dir
  std::vector<std::string> warnings;  ///< e.g. plots not drawn
};

}  // namespace flexplan
