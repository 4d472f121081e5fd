#pragma once
// flexplan's real-coded genetic algorithm for NlpProblem (generational, elitist, tournament
// selection, constraints by Deb's feasibility rules). Needs finite bounds; uses no gradients.
//
// Deterministic: every random draw happens in the calling thread from std::mt19937_64 seeded with
// spec.seed through our own uniform/normal transforms (the std distributions are
// implementation-defined); only evaluations run in parallel, each written to its own slot. Hence
// the same seed gives the same x and history at any thread count (elapsed_s aside), and with
// SolverSpec::batch_evaluator (e.g. a generation spread over MPI ranks) the same as without.
//
// Islands (islands = k > 1): the population is split into k sub-populations of sizes
// population/k (the first population mod k islands one more), each evolving on its own (its
// own elite, tournaments among its members only); their offspring are evaluated together, as
// one batch per generation. Ring migration: after every migration_interval-th generation island
// i sends copies of its m best members (with their evaluations) to island (i + 1) mod k, where
// they replace the m worst; m = round(migration_rate · smallest island), at least 1 when
// migration_rate > 0, at most the smallest island - 1. The islands draw from the one random
// stream in island order, so islands = 1 is the plain GA and the run is the same at any thread
// count. The history and the result are those of the best member over all islands.
#include <limits>
#include <string>

#include "planning/nlp/solver_spec.hpp"

namespace flexplan {

/// Options of "ga", parsed from SolverSpec::options (integers as long, or integral double; reals
/// as double or long).
struct GaOptions {
  enum class Crossover { SinglePoint, Sbx };
  enum class Mutation { Polynomial, Gaussian };

  long population = 50;              ///< individuals per generation, all islands (>= 2)
  long generations = 200;            ///< offspring generations after the initial one (>= 0)
  long elite = 2;                    ///< best of each island copied unchanged (0 <= elite <
                                     ///< smallest island)
  Crossover crossover = Crossover::Sbx;   ///< "single_point" | "sbx"
  double crossover_rate = 0.9;       ///< probability that a parent pair is recombined [0, 1]
  double sbx_eta = 15.0;             ///< SBX distribution index (>= 0; larger: children nearer parents)
  Mutation mutation = Mutation::Polynomial;  ///< "polynomial" | "gaussian"
  double mutation_rate = -1.0;       ///< per-variable probability [0, 1]; unset (< 0): 1/n
  double mutation_eta = 20.0;        ///< polynomial mutation distribution index (>= 0)
  double gaussian_sigma = 0.1;       ///< Gaussian std dev as a fraction of each range (> 0)
  long tournament_size = 2;          ///< individuals per tournament (1 <= size <= smallest island)
  double target_objective = -std::numeric_limits<double>::infinity();  ///< stop once a feasible
                                     ///< best has objective <= this (-inf: never)
  long threads = 0;                  ///< evaluation threads; 0: hardware_concurrency; 1: serial
  bool initial_point = true;         ///< the problem's start point is one initial individual
                                     ///< (of island 0)
  long islands = 1;                  ///< sub-populations (1 <= islands <= population / 2)
  long migration_interval = 10;      ///< generations between ring migrations (>= 1)
  double migration_rate = 0.1;       ///< share of the smallest island sent on [0, 1]; 0: none

  /// Throws std::invalid_argument naming the option, what was expected and what was given, for an
  /// unknown name, a wrong type or (through validate()) a value out of range.
  static GaOptions fromOptions(const OptionMap& options);
  /// The one range check of every field; throws std::invalid_argument as above.
  void validate() const;
  double mutationRate(int num_variables) const;
  int threadCount() const;
  /// Members of island i (0 <= i < islands): population split as evenly as possible.
  long islandSize(long i) const;
  /// Members sent per migration (see the top of this header); 0 with one island.
  long migrants() const;
};

/// Deb's feasibility rules, the GA's only comparison: a feasible point (violation <= tol) beats an
/// infeasible one; two feasible points compare by objective; two infeasible ones by violation.
/// A failed evaluation has violation +inf. False for ties (the caller keeps the earlier one).
bool debBetter(double objective_a, double violation_a, double objective_b, double violation_b,
               double tol);

/// Runs the GA. Stops after `generations`, when target_objective is reached or when `progress`
/// returns false. Status: Solved (target reached), Feasible (budget or stop with a feasible best),
/// MaxIterations (never feasible), EvaluationFailed (every evaluation failed), InvalidProblem (bad
/// option, infinite bound). History: one entry per generation, generation 0 being the initial
/// population: best objective, its violation, evaluations so far.
SolveResult solveWithGa(const NlpProblem& problem, const SolverSpec& spec,
                        const ProgressCallback& progress = {});

}  // namespace flexplan
