#pragma once
// `flexplan compare`: several optimizers on one problem on equal terms (planning/compare.hpp).
// flexplan.cpp parses the command line into CompareCommandOptions; runCompare() returns the exit
// code: 0 the comparison ran, 1 every run failed (or none finished), 2 bad input (thrown).
// Under mpirun the runs are spread over the ranks (mpi_job.hpp); rank 0 writes the tables, after
// every finished run.
#include <optional>
#include <string>
#include <vector>

#include "apps/commands.hpp"

namespace CLI {
class App;
}

namespace flexplan::cli {

struct CompareCommandOptions {
  ProblemOptions problem;
  std::vector<std::string> optimizers;  ///< --optimizers a,b,c
  int runs = 1;
  std::string budget;                 ///< "evaluations=N" | "seconds=S"; empty: none
  double tolerance = 0.01;            ///< relative, of the best known objective
  std::optional<unsigned long> seed;  ///< base seed; empty: optimizer.seed of the problem
  double perturbation = 0.1;          ///< start perturbation, fraction of each variable's range
  int threads = 1;                    ///< evaluation threads of every optimizer; 0: their own
  std::vector<std::string> options;   ///< --option OPTIMIZER:KEY=VALUE, in order
  std::string out;                    ///< output folder; empty: results/<name>/compare
  bool quiet = false;
};

/// Adds the `compare` subcommand to `app`, parsing into `options` (which must outlive `app`).
CLI::App* addCompareCommand(CLI::App& app, CompareCommandOptions& options);

int runCompare(const CompareCommandOptions& options);

}  // namespace flexplan::cli
