#pragma once
// Motion duration: one row <name> = Σ_i x[indices_i] (the free segment durations T_k) with
// Jacobian 1 at those indices and 0 elsewhere, or a fixed value (fixed durations) with a zero
// Jacobian. Linear, so smooth everywhere.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/terms/term.hpp"

namespace flexplan {

class DurationTerm {
 public:
  /// Free durations at x[indices] (>= 0, distinct). The sum is formed like
  /// TrajectoryParameters::durations.sum(), so it equals the problems' motion end bit for bit.
  explicit DurationTerm(std::vector<int> indices, const std::string& name = "duration",
                        double upper = kInfinity);
  /// Fixed durations: the value is their sum (as an Eigen::VectorXd sum), the Jacobian zero.
  static DurationTerm fixed(const std::vector<double>& durations,
                            const std::string& name = "duration", double upper = kInfinity);

  const TermRows& rows() const { return rows_; }
  int size() const { return 1; }
  bool isFixed() const { return indices_.empty(); }
  const std::vector<int>& indices() const { return indices_; }

  /// x: more entries than the largest index (not read when fixed); Jacobian 1 x n, n = x.size().
  /// Allocates only beyond 64 free durations (the gathered sum's storage).
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, TermOutput out) const;

 private:
  DurationTerm(const std::string& name, double upper);
  std::vector<int> indices_;
  double fixed_value_ = 0.0;
  TermRows rows_;
};

}  // namespace flexplan
