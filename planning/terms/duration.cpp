#include "planning/terms/duration.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

// Sum of x[indices] with the summation order of Eigen::VectorXd::sum() (vectorized, from an
// aligned start): the entries are gathered into aligned storage first. Up to kInline entries that
// storage lives on the stack.
double alignedSum(const Eigen::Ref<const Eigen::VectorXd>& x, const std::vector<int>& indices) {
  constexpr int kInline = 64;
  const auto n = static_cast<Eigen::Index>(indices.size());
  if (n <= kInline) {
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kInline, 1> gathered(n);
    for (Eigen::Index i = 0; i < n; ++i) gathered[i] = x[indices[static_cast<std::size_t>(i)]];
    return gathered.sum();
  }
  Eigen::VectorXd gathered(n);
  for (Eigen::Index i = 0; i < n; ++i) gathered[i] = x[indices[static_cast<std::size_t>(i)]];
  return gathered.sum();
}

}  // namespace

DurationTerm::DurationTerm(const std::string& name, double upper) {
  rows_.add(name, -kInfinity, upper);
}

DurationTerm::DurationTerm(std::vector<int> indices, const std::string& name, double upper)
    : DurationTerm(name, upper) {
  if (indices.empty())
    throw std::invalid_argument("duration: expected at least one duration index, got none");
  std::vector<int> sorted = indices;
  std::sort(sorted.begin(), sorted.end());
  if (sorted.front() < 0)
    throw std::invalid_argument("duration: index " + std::to_string(sorted.front()) +
                                " is negative");
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
    throw std::invalid_argument("duration: indices must be distinct");
  }
  indices_ = std::move(indices);
}

DurationTerm DurationTerm::fixed(const std::vector<double>& durations, const std::string& name,
                                 double upper) {
  DurationTerm term(name, upper);
  Eigen::VectorXd d(static_cast<Eigen::Index>(durations.size()));
  for (std::size_t k = 0; k < durations.size(); ++k) d[static_cast<Eigen::Index>(k)] = durations[k];
  term.fixed_value_ = d.sum();
  return term;
}

void DurationTerm::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, TermOutput out) const {
  out.check("duration", 1);
  for (const int i : indices_) {
    if (i >= x.size()) {
      throw std::invalid_argument("duration: index " + std::to_string(i) + " outside x (" +
                                  std::to_string(x.size()) + " entries)");
    }
  }
  if (out.withJacobian() && out.columns() != x.size()) {
    throw std::invalid_argument("duration: Jacobian block has " + std::to_string(out.columns()) +
                                " columns, expected " + std::to_string(x.size()) +
                                " (x's entries)");
  }
  out.value()[0] = isFixed() ? fixed_value_ : alignedSum(x, indices_);
  if (!out.withJacobian()) return;
  out.jacobian().setZero();
  for (const int i : indices_) out.jacobian()(0, i) = 1.0;
}

}  // namespace flexplan
