#pragma once
// What `flexplan robustness` asks a robot kind (RobustnessCapability) and gets back: a run's
// recorded motion (its joint trajectory, not re-planned) re-simulated on variants of the model
// (any numeric problem key varied over a grid), optionally beside the practitioner's motions
// (for a flexible arm: the straight quintic and the input shapers designed on the nominal
// model). Per variant and motion: the ratio of the lowest natural frequency to the nominal
// one, the peak in motion and the residual after arrival. The writers here are generic.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "planning/nlp/formulation.hpp"
#include "planning/spec/problem_spec.hpp"

namespace flexplan {

/// One varied key of the problem document and its values (--vary KEY=LO:HI:N).
struct RobustnessAxis {
  std::string key;             ///< a numeric key path, e.g. robot.payload.mass
  std::vector<double> values;  ///< >= 1 values
};

/// One model variant: the value of every axis (in axis order) and the problem it gives.
struct RobustnessVariant {
  std::vector<double> values;
  ProblemSpec spec;
};

struct RobustnessQuery {
  Eigen::VectorXd plan_x;          ///< the run's decision vector, in the nominal problem's order
  std::string plan_label = "plan";
  Formulation formulation;         ///< how plan_x is posed (the run optimizer's formulation)
  bool baselines = false;          ///< also the practitioner's motions
  /// With baselines: each shaper on a quintic shortened by its delay, so that the shaped motion
  /// lasts the plan's duration ("<S>@equal"), instead of on the plan's quintic ("<S>").
  bool equal_duration = false;
  int modes = 1;                   ///< lowest modes the shapers are designed on (1 or 2)
  /// Throws std::invalid_argument: modes outside 1..2, an empty label, an empty plan.
  void validate() const;
};

/// One motion on one variant.
struct RobustnessRow {
  std::string motion;          ///< "plan", "quintic", "ZVD", ...
  std::vector<double> values;  ///< the variant's axis values
  double frequency_ratio = 1;  ///< lowest natural frequency / the nominal model's
  double peak = 0;             ///< peak of the kind's vibration signal in motion (m for an arm)
  double residual = 0;         ///< its peak in the settling window after arrival
  double duration = 0;         ///< the motion's arrival, s
  bool ok = true;              ///< simulated to the end (else `message` says why)
  std::string message;
};

struct RobustnessReport {
  std::string problem_name;
  std::vector<std::string> keys;     ///< the varied keys, in axis order
  std::vector<std::string> motions;  ///< motion names, in plot order
  std::vector<RobustnessRow> rows;   ///< variant-major, motions in `motions` order
  /// The unshaped motion's residual on the nominal model (the 5 % line's 100 %); NaN without one.
  double reference_residual = 0;
  std::string signal_unit = "mm";    ///< unit shown for peak and residual
  double signal_scale = 1e3;         ///< shown = scale × value
  std::vector<std::string> notes;
};

/// Every combination of the axes' values (axes[a] = the values of axis a), the first axis slowest.
std::vector<std::vector<double>> variantGrid(const std::vector<std::vector<double>>& axes);

/// robustness.csv: motion,<keys>,frequency_ratio,peak,residual,duration,ok,message (SI units).
std::string robustnessCsv(const RobustnessReport& report);
/// robustness.dat: one gnuplot block per motion ("frequency_ratio residual" rows in the shown
/// unit, sorted by ratio), two blank lines between.
std::string robustnessData(const RobustnessReport& report);
/// The gnuplot commands that draw robustness.dat: residual vs frequency ratio, one curve per
/// motion, and the 5 % line of the reference residual when there is one.
std::string robustnessPlotScript(const RobustnessReport& report);
/// Worst (largest) residual per motion over the variants, as "name: value unit" lines.
std::vector<std::string> worstResiduals(const RobustnessReport& report);

/// The robustness verb (throws std::invalid_argument for a bad query).
struct RobustnessCapability {
  static constexpr const char* verb = "robustness";
  std::function<RobustnessReport(const ProblemSpec& nominal, const std::vector<RobustnessVariant>& variants,
                                 const RobustnessQuery& query)>
      robustness;
};

}  // namespace flexplan
