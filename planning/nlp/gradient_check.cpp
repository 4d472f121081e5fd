#include "planning/nlp/gradient_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>

#include "planning/nlp/nlp_tools.hpp"

namespace flexplan {
namespace {

using Stencil = VariableStep::Stencil;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kLadderRungs = 7;  // relative steps 1e-2, 1e-3, ..., 1e-8
constexpr double kLargestRelStep = 1e-2;

// Offsets a, b from x_i at which F is evaluated (central: b ≈ −a; one-sided: b ≈ 2a), already
// rounded to what x_i + offset represents so that the divisors are the true steps.
struct Rung {
  Stencil stencil = Stencil::None;
  double h = 0.0;
  double a = 0.0, b = 0.0;
};

std::optional<Rung> rungFor(double xi, double lo, double hi, double h) {
  const double up = hi - xi;
  const double down = xi - lo;
  auto exact = [xi](double offset) { return (xi + offset) - xi; };
  if (up >= h && down >= h) return Rung{Stencil::Central, h, exact(h), exact(-h)};
  if (up >= 2.0 * h) return Rung{Stencil::Forward, h, exact(h), exact(2.0 * h)};
  if (down >= 2.0 * h) return Rung{Stencil::Backward, h, exact(-h), exact(-2.0 * h)};
  return std::nullopt;
}

std::vector<double> relativeSteps(const GradientCheckOptions& options) {
  if (options.relative_step > 0.0) return {options.relative_step};
  std::vector<double> steps;
  for (int r = 0; r < kLadderRungs; ++r) steps.push_back(kLargestRelStep * std::pow(10.0, -r));
  return steps;
}

// [f; g] as one vector: one formula differentiates the objective and every constraint.
Eigen::VectorXd stacked(const NlpEvaluation& e) {
  Eigen::VectorXd v(e.constraints.size() + 1);
  v << e.objective, e.constraints;
  return v;
}

// Derivative from F(x) = f0, F(x + a) = fa, F(x + b) = fb. Central: (fa − fb) / (a − b).
// One-sided (nodes 0, a, b): the second-order Lagrange weights, (−3 f0 + 4 fa − fb) / 2a for b =
// 2a.
Eigen::VectorXd derivative(const Rung& r, const Eigen::VectorXd& f0, const Eigen::VectorXd& fa,
                           const Eigen::VectorXd& fb) {
  if (r.stencil == Stencil::Central) return (fa - fb) / (r.a - r.b);
  const double a = r.a, b = r.b;
  return (-(a + b) / (a * b)) * f0 + (b / (a * (b - a))) * fa - (a / (b * (b - a))) * fb;
}

/// Row j of [f; g] → block index; block 0 is the objective.
struct Blocks {
  std::vector<int> of_row;
  std::vector<std::string> names;
  std::vector<int> sizes;
  std::vector<double> value_scale;  ///< V_b: largest |value| or finite |bound| of its rows

  /// The floor of d and e for block b in column i: kGradientCheckFloor · max(S, V_b / max(1,
  /// |x_i|)).
  double floor(std::size_t b, double derivative_scale, double xi) const {
    return std::max(kGradientCheckFloor *
                        std::max(derivative_scale, value_scale[b] / std::max(1.0, std::abs(xi))),
                    std::numeric_limits<double>::min());
  }
  std::size_t of(Eigen::Index row) const {
    return static_cast<std::size_t>(of_row[static_cast<std::size_t>(row)]);
  }
};

Blocks blocksOf(const std::vector<std::string>& constraint_names) {
  Blocks b;
  b.of_row.push_back(0);
  b.names.push_back("objective");
  b.sizes.push_back(1);
  std::map<std::string, int> index;
  for (const std::string& name : constraint_names) {
    const std::string group = constraintGroup(name);
    auto [it, inserted] = index.try_emplace(group, static_cast<int>(b.names.size()));
    if (inserted) {
      b.names.push_back(group);
      b.sizes.push_back(0);
    }
    b.of_row.push_back(it->second);
    ++b.sizes[static_cast<std::size_t>(it->second)];
  }
  return b;
}

void setValueScales(Blocks& b, const Eigen::VectorXd& f0, const ProblemBounds& bounds) {
  b.value_scale.assign(b.names.size(), 0.0);
  for (Eigen::Index j = 0; j < f0.size(); ++j) {
    double& v = b.value_scale[b.of(j)];
    if (std::isfinite(f0[j])) v = std::max(v, std::abs(f0[j]));
    if (j == 0) continue;
    for (double bound : {bounds.g_lo[j - 1], bounds.g_hi[j - 1]}) {
      if (std::isfinite(bound)) v = std::max(v, std::abs(bound));
    }
  }
}

double relativeError(double a, double n, double floor) {
  if (!std::isfinite(a) || !std::isfinite(n)) return kInf;
  const double diff = std::abs(a - n);
  if (diff == 0.0) return 0.0;
  return diff / std::max({std::abs(a), std::abs(n), floor});
}

struct Estimate {
  Rung rung;
  Eigen::VectorXd value;  ///< d[f; g]/dx_i, 1 + m
};

// The agreement measure's floor for one column, per block: Blocks::floor with S = the median
// over the rungs of the block's largest |estimate| (a median: the smallest steps may return
// noise far above the derivative itself).
std::vector<double> columnFloors(const std::vector<Estimate>& e, const Blocks& blocks, double xi) {
  std::vector<std::vector<double>> peaks(blocks.names.size(), std::vector<double>(e.size(), 0.0));
  for (std::size_t k = 0; k < e.size(); ++k) {
    for (Eigen::Index j = 0; j < e[k].value.size(); ++j) {
      double& p = peaks[blocks.of(j)][k];
      p = std::max(p, std::abs(e[k].value[j]));
    }
  }
  std::vector<double> floors;
  for (std::size_t b = 0; b < peaks.size(); ++b) {
    std::vector<double>& p = peaks[b];
    std::nth_element(p.begin(), p.begin() + std::ptrdiff_t(p.size() / 2), p.end());
    floors.push_back(blocks.floor(b, p[p.size() / 2], xi));
  }
  return floors;
}

/// Per row of one column: the kept rung, its value and its agreement with its ladder neighbours.
struct ColumnChoice {
  std::vector<std::size_t> rung;  ///< index into the estimates, 1 + m
  Eigen::VectorXd value, agreement;
};

// Per row: the rung k minimizing (min, max) of its two neighbour agreements, lexicographically
// (a missing neighbour counts as inf). The best-agreeing adjacent pair wins, and of the pair the
// member whose other neighbour agrees better; ties keep the larger step (less noise).
ColumnChoice chooseEstimates(const std::vector<Estimate>& e, const Blocks& blocks, double xi) {
  const Eigen::Index rows = e.front().value.size();
  const std::vector<double> floors = columnFloors(e, blocks, xi);
  ColumnChoice c{std::vector<std::size_t>(static_cast<std::size_t>(rows), 0), e.front().value,
                 Eigen::VectorXd::Zero(rows)};
  if (e.size() == 1) return c;
  std::vector<double> pair(e.size() - 1);  // d(k, k + 1)
  for (Eigen::Index j = 0; j < rows; ++j) {
    const double floor = floors[blocks.of(j)];
    for (std::size_t k = 0; k + 1 < e.size(); ++k)
      pair[k] = relativeError(e[k].value[j], e[k + 1].value[j], floor);
    std::pair<double, double> best{kInf, kInf};
    for (std::size_t k = 0; k < e.size(); ++k) {
      const double left = k > 0 ? pair[k - 1] : kInf;
      const double right = k < pair.size() ? pair[k] : kInf;
      const std::pair<double, double> key{std::min(left, right), std::max(left, right)};
      if (!(key < best) && k > 0) continue;
      best = key;
      c.rung[static_cast<std::size_t>(j)] = k;
      c.value[j] = e[k].value[j];
      c.agreement[j] = key.first;
    }
  }
  return c;
}

void requireUsable(const NlpProblem& problem, const Eigen::VectorXd& x,
                   const ProblemBounds& bounds) {
  if (!problem.providesGradients()) {
    throw std::invalid_argument(
        "checkGradients: problem " + problem.name() +
        " provides no gradients (providesGradients() is false): nothing to check");
  }
  const int n = problem.numVariables();
  if (x.size() != n) {
    throw std::invalid_argument(fmt::format(
        "checkGradients: x has {} entries, problem {} expects {}", x.size(), problem.name(), n));
  }
  const std::vector<std::string> names = problem.variableNames();
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (x[i] >= bounds.x_lo[i] && x[i] <= bounds.x_hi[i]) continue;
    throw std::invalid_argument(
        fmt::format("checkGradients: x[{}] ({}) = {} lies outside its bounds [{}, {}]", i,
                    names.at(static_cast<std::size_t>(i)), x[i], bounds.x_lo[i], bounds.x_hi[i]));
  }
}

/// The perturbed points of every usable rung of every variable, and which rungs they belong to.
struct Plan {
  std::vector<std::vector<Rung>> rungs;  ///< per variable, ladder order
  std::vector<Eigen::VectorXd> points;   ///< two per rung, in the order of `rungs`
};

Plan planPoints(const Eigen::VectorXd& x, const ProblemBounds& bounds,
                const GradientCheckOptions& options) {
  Plan plan;
  plan.rungs.resize(static_cast<std::size_t>(x.size()));
  const std::vector<double> rel = relativeSteps(options);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (bounds.x_lo[i] == bounds.x_hi[i]) continue;
    for (double r : rel) {
      const auto rung =
          rungFor(x[i], bounds.x_lo[i], bounds.x_hi[i], r * std::max(1.0, std::abs(x[i])));
      if (!rung) continue;
      plan.rungs[static_cast<std::size_t>(i)].push_back(*rung);
      for (double offset : {rung->a, rung->b}) {
        plan.points.push_back(x);
        plan.points.back()[i] += offset;
      }
    }
  }
  return plan;
}

/// The step most rows of a column kept (ties: the larger), and the median agreement.
void summarizeColumn(const std::vector<Estimate>& e, const ColumnChoice& c, VariableStep& step) {
  std::vector<int> uses(e.size(), 0);
  for (std::size_t k : c.rung) ++uses[k];
  const std::size_t mode = std::size_t(std::max_element(uses.begin(), uses.end()) - uses.begin());
  step.stencil = e[mode].rung.stencil;
  step.step = e[mode].rung.h;
  std::vector<double> a(c.agreement.data(), c.agreement.data() + c.agreement.size());
  std::nth_element(a.begin(), a.begin() + std::ptrdiff_t(a.size() / 2), a.end());
  step.agreement = a[a.size() / 2];
}

/// Differentiates one column from its rungs' evaluations (two per rung, in order); fills `step`,
/// the column's values, steps and agreements. False when every rung failed to evaluate (no room
/// for a step is not a failure).
bool differentiateColumn(const std::vector<Rung>& rungs, const NlpEvaluation* evals, double xi,
                         const Eigen::VectorXd& f0, const Blocks& blocks, VariableStep& step,
                         Eigen::Ref<Eigen::VectorXd> column, Eigen::Ref<Eigen::VectorXd> steps,
                         Eigen::Ref<Eigen::VectorXd> agreements) {
  std::vector<Estimate> estimates;
  for (std::size_t r = 0; r < rungs.size(); ++r) {
    const NlpEvaluation& ea = evals[2 * r];
    const NlpEvaluation& eb = evals[2 * r + 1];
    if (ea.ok && eb.ok) {
      estimates.push_back({rungs[r], derivative(rungs[r], f0, stacked(ea), stacked(eb))});
    } else {
      step.note += fmt::format("{}step {:.1e} failed: {}", step.note.empty() ? "" : "; ",
                               rungs[r].h, ea.ok ? eb.error : ea.error);
    }
  }
  if (estimates.empty()) {
    if (rungs.empty()) step.note = "bounds leave no room for a step";
    return rungs.empty();
  }
  const ColumnChoice choice = chooseEstimates(estimates, blocks, xi);
  summarizeColumn(estimates, choice, step);
  column = choice.value;
  agreements = choice.agreement;
  for (Eigen::Index j = 0; j < steps.size(); ++j)
    steps[j] = estimates[choice.rung[std::size_t(j)]].rung.h;
  return true;
}

/// Finite-difference side of the comparison, (1 + m) x n each.
struct Numeric {
  Eigen::MatrixXd value, step, agreement;
  std::vector<bool> differenced;  ///< n
  bool complete = true;           ///< no column lost to failed evaluations
};

/// Every column from the plan's evaluations (in plan order); fills `steps` (n).
Numeric differentiateAll(const Plan& plan, const std::vector<NlpEvaluation>& evals,
                         const Eigen::VectorXd& x, const ProblemBounds& bounds,
                         const Eigen::VectorXd& f0, const Blocks& blocks,
                         const std::vector<std::string>& variable_names,
                         std::vector<VariableStep>& steps) {
  const Eigen::Index n = x.size(), rows = f0.size();
  Numeric num{Eigen::MatrixXd::Zero(rows, n), Eigen::MatrixXd::Zero(rows, n),
              Eigen::MatrixXd::Zero(rows, n),
              std::vector<bool>(static_cast<std::size_t>(n), false)};
  steps.resize(static_cast<std::size_t>(n));
  const NlpEvaluation* next = evals.data();
  for (Eigen::Index i = 0; i < n; ++i) {
    VariableStep& step = steps[static_cast<std::size_t>(i)];
    step.variable = variable_names.at(static_cast<std::size_t>(i));
    if (bounds.x_lo[i] == bounds.x_hi[i]) {
      step.note = "fixed by its bounds";
      continue;
    }
    const std::vector<Rung>& rungs = plan.rungs[static_cast<std::size_t>(i)];
    num.complete &= differentiateColumn(rungs, next, x[i], f0, blocks, step, num.value.col(i),
                                        num.step.col(i), num.agreement.col(i));
    next += 2 * rungs.size();
    num.differenced[static_cast<std::size_t>(i)] = step.stencil != Stencil::None;
  }
  return num;
}

/// S_b of every block over the differenced columns.
std::vector<double> blockScales(const Eigen::MatrixXd& analytic, const Numeric& num,
                                const Blocks& blocks) {
  std::vector<double> scale(blocks.names.size(), 0.0);
  for (Eigen::Index i = 0; i < analytic.cols(); ++i) {
    if (!num.differenced[static_cast<std::size_t>(i)]) continue;
    for (Eigen::Index j = 0; j < analytic.rows(); ++j) {
      double& s = scale[blocks.of(j)];
      s = std::max({s, std::abs(analytic(j, i)), std::abs(num.value(j, i))});
    }
  }
  return scale;
}

/// Worst entry per block over the differenced columns, and the worst overall.
void compare(const Eigen::MatrixXd& analytic, const Numeric& num, const Blocks& blocks,
             const std::vector<std::string>& constraint_names,
             const std::vector<std::string>& variable_names, GradientCheckReport& report) {
  const std::vector<double> scale = blockScales(analytic, num, blocks);
  report.blocks.resize(blocks.names.size());
  for (std::size_t b = 0; b < blocks.names.size(); ++b) {
    report.blocks[b].name = blocks.names[b];
    report.blocks[b].outputs = blocks.sizes[b];
    report.blocks[b].scale = scale[b];
    report.blocks[b].value_scale = blocks.value_scale[b];
  }
  for (Eigen::Index i = 0; i < analytic.cols(); ++i) {
    if (!num.differenced[static_cast<std::size_t>(i)]) continue;
    for (Eigen::Index j = 0; j < analytic.rows(); ++j) {
      GradientBlockReport& block = report.blocks[blocks.of(j)];
      const double e = relativeError(analytic(j, i), num.value(j, i),
                                     blocks.floor(blocks.of(j), block.scale, report.x[i]));
      if (block.worst.column >= 0 && !(e > block.worst.relative_error)) continue;
      block.worst = {static_cast<int>(j) - 1,
                     static_cast<int>(i),
                     j == 0 ? "objective" : constraint_names.at(static_cast<std::size_t>(j - 1)),
                     variable_names.at(static_cast<std::size_t>(i)),
                     analytic(j, i),
                     num.value(j, i),
                     e,
                     num.step(j, i),
                     num.agreement(j, i)};
    }
  }
  for (GradientBlockReport& block : report.blocks) {
    block.passed = block.worst.relative_error <= report.tolerance;
    if (block.worst.column >= 0 &&
        (report.worst.column < 0 || block.worst.relative_error > report.worst.relative_error))
      report.worst = block.worst;
  }
}

}  // namespace

void GradientCheckOptions::validate() const {
  if (!(std::isfinite(tolerance) && tolerance > 0.0))
    throw std::invalid_argument(fmt::format(
        "GradientCheckOptions.tolerance: expected a finite value > 0, got {}", tolerance));
  if (!(std::isfinite(relative_step) && relative_step >= 0.0 && relative_step < 1.0))
    throw std::invalid_argument(fmt::format(
        "GradientCheckOptions.relative_step: expected 0 (ladder) or a value in (0, 1), got {}",
        relative_step));
  if (threads < 1)
    throw std::invalid_argument(
        fmt::format("GradientCheckOptions.threads: expected an integer >= 1, got {}", threads));
}

GradientCheckReport checkGradients(const NlpProblem& problem, const Eigen::VectorXd& x,
                                   const GradientCheckOptions& options) {
  options.validate();
  const ProblemBounds bounds = ProblemBounds::of(problem);
  requireUsable(problem, x, bounds);
  const int n = problem.numVariables();
  const int m = problem.numConstraints();
  const std::vector<std::string> variable_names = problem.variableNames();
  const std::vector<std::string> constraint_names = problem.constraintNames();

  GradientCheckReport report;
  report.problem = problem.name();
  report.x = x;
  report.tolerance = options.tolerance;
  NlpEvaluation base;
  problem.evaluate(x, true, base);
  report.evaluations = 1;
  checkEvaluationShape(base, n, m, true);
  if (!base.ok) {
    report.error = "the evaluation at x failed: " + base.error;
    return report;
  }
  report.analytic_gradient = base.gradient;
  report.analytic_jacobian = base.jacobian;

  const Plan plan = planPoints(x, bounds, options);
  std::vector<NlpEvaluation> evals;
  evaluateBatch(problem, plan.points, false, evals, options.threads);
  report.evaluations += static_cast<long>(plan.points.size());

  Blocks blocks = blocksOf(constraint_names);
  const Eigen::VectorXd f0 = stacked(base);
  setValueScales(blocks, f0, bounds);
  Eigen::MatrixXd analytic(1 + m, n);
  analytic << base.gradient.transpose(), base.jacobian;
  const Numeric num =
      differentiateAll(plan, evals, x, bounds, f0, blocks, variable_names, report.steps);
  compare(analytic, num, blocks, constraint_names, variable_names, report);
  report.numeric_gradient = num.value.row(0).transpose();
  report.numeric_jacobian = num.value.bottomRows(m);
  report.passed =
      num.complete && std::all_of(report.blocks.begin(), report.blocks.end(),
                                  [](const GradientBlockReport& b) { return b.passed; });
  return report;
}

std::string constraintGroup(const std::string& name) {
  std::string s = name.substr(0, name.find('@'));
  if (!s.empty() && s.back() == ']') {
    const auto open = s.rfind('[');
    if (open != std::string::npos) s.erase(open);
  }
  while (!s.empty() && std::isdigit(static_cast<unsigned char>(s.back()))) s.pop_back();
  while (!s.empty() && (s.back() == '_' || s.back() == '.' || s.back() == '-')) s.pop_back();
  return s.empty() ? name : s;
}

std::vector<Eigen::VectorXd> randomPointsInBounds(const NlpProblem& problem, int count,
                                                  unsigned long seed, double spread) {
  if (count < 0)
    throw std::invalid_argument(
        fmt::format("randomPointsInBounds: count must be >= 0, got {}", count));
  if (!(spread > 0.0 && spread <= 1.0))
    throw std::invalid_argument(
        fmt::format("randomPointsInBounds: spread must lie in (0, 1], got {}", spread));
  const ProblemBounds bounds = ProblemBounds::of(problem);
  const Eigen::VectorXd start = problem.startPoint().cwiseMax(bounds.x_lo).cwiseMin(bounds.x_hi);
  // Our own transform of the raw 64-bit draws (the std distributions are implementation-defined).
  std::mt19937_64 engine(seed);
  auto uniform = [&engine] { return double(engine() >> 11) * 0x1.0p-53; };
  std::vector<Eigen::VectorXd> points;
  for (int p = 0; p < count; ++p) {
    Eigen::VectorXd x = start;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double width = std::max(1.0, std::abs(start[i]));
      const double lo = std::isfinite(bounds.x_lo[i]) ? bounds.x_lo[i] : start[i] - width;
      const double hi = std::isfinite(bounds.x_hi[i]) ? bounds.x_hi[i] : start[i] + width;
      const double u = lo + (hi - lo) * uniform();
      x[i] = std::clamp(start[i] + spread * (u - start[i]), bounds.x_lo[i], bounds.x_hi[i]);
    }
    points.push_back(std::move(x));
  }
  return points;
}

const char* toString(VariableStep::Stencil stencil) {
  switch (stencil) {
    case Stencil::Central:
      return "central";
    case Stencil::Forward:
      return "forward";
    case Stencil::Backward:
      return "backward";
    case Stencil::None:
      return "none";
  }
  return "none";
}

std::string formatGradientReport(const GradientCheckReport& r) {
  std::string s =
      fmt::format("gradient check of {}: {} variables, tolerance {:g}, {} evaluations\n", r.problem,
                  r.x.size(), r.tolerance, r.evaluations);
  if (!r.error.empty()) return s + "  FAILED: " + r.error + "\n";
  std::size_t vw = 8, bw = 9, ow = 6;
  for (const VariableStep& v : r.steps) vw = std::max(vw, v.variable.size());
  for (const GradientBlockReport& b : r.blocks) {
    bw = std::max(bw, b.name.size());
    ow = std::max(ow, b.worst.output.size());
  }
  s += fmt::format("  {:<{}} {:>14} {:<9} {:>10} {:>9}  {}\n", "variable", vw, "x", "stencil",
                   "step", "agreement", "note");
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const VariableStep& v = r.steps[i];
    s += fmt::format("  {:<{}} {:>14.7g} {:<9} {:>10.2e} {:>9.1e}  {}\n", v.variable, vw,
                     r.x[Eigen::Index(i)], toString(v.stencil), v.step, v.agreement, v.note);
  }
  s += fmt::format("  {:<{}} {:>5} {:>10} {:>10}  {:<{}} {:<{}} {:>14} {:>14} {:>9} {:>9}  {}\n",
                   "block", bw, "rows", "scale", "worst err", "output", ow, "variable", vw,
                   "analytic", "numeric", "step", "agreement", "result");
  for (const GradientBlockReport& b : r.blocks) {
    s += fmt::format(
        "  {:<{}} {:>5} {:>10.3e} {:>10.2e}  {:<{}} {:<{}} {:>14.7g} {:>14.7g} {:>9.1e} {:>9.1e}  "
        "{}\n",
        b.name, bw, b.outputs, b.scale, b.worst.relative_error, b.worst.output, ow,
        b.worst.variable, vw, b.worst.analytic, b.worst.numeric, b.worst.step, b.worst.agreement,
        b.passed ? "ok" : "FAILED");
  }
  s += fmt::format("  worst: {:.2e} at ({}, {}): analytic {:.9g}, numeric {:.9g}: {}\n",
                   r.worst.relative_error, r.worst.output, r.worst.variable, r.worst.analytic,
                   r.worst.numeric, r.passed ? "PASSED" : "FAILED");
  const bool noisy = std::any_of(r.steps.begin(), r.steps.end(),
                                 [&](const VariableStep& v) { return v.agreement > r.tolerance; });
  if (noisy) {
    s += "  note: the finite differences themselves disagree between steps by more than the "
         "tolerance "
         "(agreement); for a simulated problem, tighten the integrator (e.g. --set "
         "simulation.rtol=1e-10 "
         "--set simulation.atol=1e-12) for a sharper check\n";
  }
  return s;
}

}  // namespace flexplan
