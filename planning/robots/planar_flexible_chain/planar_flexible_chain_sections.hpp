#pragma once
// The flexible arm's own keys of the shared objective and simulation sections:
//   limits:     residual (besides q, qd, qdd, tau)
//   objective:  window [t0, t1], settle_time, terms [{type, weight}] (besides type and form)
//   simulation: method bdf | adams, max_order, residual_window,
//               sensitivity {method, rhs, error_control, rtol, atol} (besides the shared keys)
// The arm's kind declares the tables (planarFlexibleChainSectionTables) and parses them
// (parsePlanarFlexibleChainSections); its problem and baselines read them with
// planarFlexibleChainSections(spec).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "planning/kinds/robot_kind.hpp"
#include "planning/spec/document_tables.hpp"

namespace flexplan {

/// One summand of a weighted objective (objective.terms[]).
struct ObjectiveTermSpec {
  std::string type;     ///< one of the arm's objective types
  double weight = 1.0;  ///< > 0, multiplies the term (in the term's own unit)
};

/// CVODES forward-sensitivity settings (simulation.gradient = sensitivity).
struct SensitivitySpec {
  std::string method = "simultaneous";  ///< simultaneous | staggered
  std::string rhs = "exact";            ///< exact (model tangents) | difference_quotient (CVODES')
  /// Sensitivities in the local error test. Off by default: the steps are then the simulation's
  /// own (with it on, the seed arm takes 2.2x the steps), and the seed gradient stays within
  /// 6e-5 (modal) / 3e-5 (finite elements) relative of a rtol 1e-9 reference (on: 3e-5 / 1e-5).
  bool error_control = false;
  double rtol = 0.0;  ///< 0: simulation.rtol
  double atol = 0.0;  ///< 0: simulation.atol
};

struct PlanarFlexibleChainSections final : KindSectionsSpec {
  /// limits.residual: the peak tip deflection allowed in the settling window [T, T + settle_time]
  /// after arrival T, m (> 0; needs settle_time > 0). A constraint row; empty = none.
  std::optional<double> residual_limit;
  /// objective.window: [t0, t1] s the peak/rms objectives look at; empty = the whole motion.
  std::optional<std::pair<double, double>> window;
  /// objective.settle_time: extra simulated time after arrival, s (>= 0).
  double settle_time = 0.0;
  /// objective.terms: f = Σ weight_i · f_i; empty = objective.type alone.
  std::vector<ObjectiveTermSpec> terms;
  /// simulation.method: CVODES' multistep family, bdf | adams (IntegratorOptions::method).
  std::string method = "bdf";
  /// simulation.max_order: the family's highest order (bdf 1..5, adams 1..12). Order 2 is
  /// A-stable on the undamped element modes for both (see IntegratorOptions::max_order); higher
  /// orders pay off only at tight tolerances.
  int max_order = 2;
  /// simulation.residual_window: time simulated after arrival for the run record only (the
  /// residual vibration reported in summary.json, tables and plots), s (>= 0). Independent of the
  /// objective's window: the optimizer never pays for it.
  double residual_window = 1.0;
  SensitivitySpec sensitivity;

  double timeAfterArrival() const override { return settle_time; }
  const char* timeAfterArrivalKey() const override { return "objective.settle_time"; }
};

/// The arm's tables of the shared sections: limits and simulation: every shared key + its own;
/// objective {type, form} + its own keys.
const schema::SectionTables& planarFlexibleChainSectionTables();

/// Reads the arm's own keys into spec.kind_sections; objective.terms make spec.objective.type
/// "weighted_sum" (and exclude objective.type). Term types must be in `objectives`.
void parsePlanarFlexibleChainSections(const SectionReaders& readers, const std::vector<std::string>& objectives,
                                      ProblemSpec& spec);

/// The arm's own section keys of a planar_flexible_chain problem (std::invalid_argument otherwise).
const PlanarFlexibleChainSections& planarFlexibleChainSections(const ProblemSpec& spec);

}  // namespace flexplan
