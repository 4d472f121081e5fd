#pragma once
// flexplan's real-coded genetic algorithm for NlpProblem (generational, elitist, tournament
// selection, constraints by Deb's feasibility rules). Needs finite bounds; uses no gradients.
//
// Deterministic: every random draw happens in the calling thread from std::mt19937_64 seeded with
// spec.seed through our own uniform/normal transforms (the std distributions are
// implementation-defined); only evaluations run in parallel, each written to its own slot. Hence
// the same seed gives the same x and history at any thread count (elapsed_s aside).
#include <limits>
#include <string>

#include "planning/nlp/nlp.hpp"

namespace flexplan {

/// Options of "ga", parsed from SolverSpec::options (integers as long, or integral double; reals
/// as double or long).
struct GaOptions {
  enum class Crossover { SinglePoint, Sbx };
  enum class Mutation { Polynomial, Gaussian };

  long population = 50;              ///< individuals per generation (>= 2)
  long generations = 200;            ///< offspring generations after the initial one (>= 0)
  long elite = 2;                    ///< best individuals copied unchanged (0 <= elite < population)
  Crossover crossover = Crossover::Sbx;   ///< "single_point" | "sbx"
  double crossover_rate = 0.9;       ///< probability that a parent pair is recombined [0, 1]
  double sbx_eta = 15.0;             ///< SBX distribution index (>= 0; larger: children nearer parents)
  Mutation mutation = Mutation::Polynomial;  ///< "polynomial" | "gaussian"
  double mutation_rate = -1.0;       ///< per-variable probability [0, 1]; unset (< 0): 1/n
  double mutation_eta = 20.0;        ///< polynomial mutation distribution index (>= 0)
  double gaussian_sigma = 0.1;       ///< Gaussian std dev as a fraction of each range (> 0)
  long tournament_size = 2;          ///< individuals per tournament (1 <= size <= population)
  double target_objective = -std::numeric_limits<double>::infinity();  ///< stop once a feasible
                                     ///< best has objective <= this (-inf: never)
  long threads = 0;                  ///< evaluation threads; 0: hardware_concurrency; 1: serial
  bool initial_point = true;         ///< the problem's start point is one initial individual

  /// Throws std::invalid_argument naming the option, what was expected and what was given, for an
  /// unknown name, a wrong type or (through validate()) a value out of range.
  static GaOptions fromOptions(const OptionMap& options);
  /// The one range check of every field; throws std::invalid_argument as above.
  void validate() const;
  double mutationRate(int num_variables) const;
  int threadCount() const;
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
