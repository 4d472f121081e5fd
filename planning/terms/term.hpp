#pragma once
// The shared contract of the objective and constraint terms (planning/terms/*).
//
// A term is a fixed list of m rows, each with a name and bounds lower_r <= value_r <= upper_r
// (TermRows, fixed at construction), and an evaluate() that writes the m values and, when asked,
// their Jacobian with respect to the decision vector x (m x n) from the term's inputs: sampled
// signals with per-sample Jacobians, trajectory extrema with ∂p/∂x, a pose with its Jacobian, or x
// itself. n is the column count of the Jacobian block given to evaluate(); the input Jacobians
// have the same n columns unless a term says otherwise. A problem that differentiates over a subset
// of x (the flexible arm's sensitivity columns) evaluates into a block with that many columns and
// adds it into its Jacobian with scatterColumns().
//
// An objective is a term with one row (bounds -inf..inf); its Jacobian row is the gradient.
//
// evaluate() is const and thread-safe, overwrites the whole output (value and, when asked, the
// Jacobian block), never resizes it, and allocates nothing on the heap when the blocks have the
// right shape. It throws std::invalid_argument naming the term and the expected and actual sizes
// for inputs or outputs of the wrong shape.
#include <cstddef>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "planning/nlp/nlp.hpp"

namespace flexplan {

/// Names and bounds of a term's rows (size() entries each), fixed at construction.
struct TermRows {
  std::vector<std::string> names;
  Eigen::VectorXd lower, upper;

  int size() const { return static_cast<int>(names.size()); }
  /// Appends one row lo <= value <= hi.
  void add(std::string name, double lo, double hi);
  /// Appends all rows of other after the present ones.
  void append(const TermRows& other);
};

/// Appends a term's rows to a problem's lists (as the problems build them: one name, lower and
/// upper bound per row); returns the offset of the term's first row in them.
int appendRows(const TermRows& rows, std::vector<std::string>& names, std::vector<double>& lower,
               std::vector<double>& upper);

/// Where one evaluation goes: value (m) and, when withJacobian(), jacobian (m x n). Typically
/// blocks of a problem's constraint vector and Jacobian at the term's row offset g:
///   TermOutput(out.constraints.segment(g, m), out.jacobian.middleRows(g, m))
/// or, for an objective, objectiveOutput(out.objective, &out.gradient).
class TermOutput {
 public:
  /// Values only.
  explicit TermOutput(Eigen::Ref<Eigen::VectorXd> value);
  /// Values and their Jacobian.
  TermOutput(Eigen::Ref<Eigen::VectorXd> value, Eigen::Ref<Eigen::MatrixXd> jacobian);

  bool withJacobian() const { return with_jacobian_; }
  /// n, the Jacobian's column count (0 without a Jacobian).
  Eigen::Index columns() const { return with_jacobian_ ? jacobian_.cols() : 0; }
  Eigen::Ref<Eigen::VectorXd>& value() { return value_; }
  /// m x n; only with withJacobian().
  Eigen::Ref<Eigen::MatrixXd>& jacobian() { return jacobian_; }
  /// Throws std::invalid_argument naming `who` unless value has `rows` entries and the Jacobian
  /// (when asked) `rows` rows.
  void check(const char* who, int rows) const;

 private:
  Eigen::Ref<Eigen::VectorXd> value_;
  Eigen::Ref<Eigen::MatrixXd> jacobian_;
  bool with_jacobian_ = false;
};

/// A one-row output over a scalar and, when gradient is not null, the gradient vector (n, already
/// sized) seen as a 1 x n Jacobian: the objective of an NlpEvaluation.
TermOutput objectiveOutput(double& value, Eigen::VectorXd* gradient);

/// An owning evaluation result, for tests and for callers that keep one per thread.
struct TermValue {
  Eigen::VectorXd value;     ///< m
  Eigen::MatrixXd jacobian;  ///< m x n when asked, else 0 x 0
  /// Sizes value (rows) and jacobian (rows x n, or 0 x 0 without) and returns an output writing
  /// into them (no allocation when they already have that shape).
  TermOutput output(int rows, Eigen::Index n, bool with_jacobian);
};

/// by_variable(:, columns[c]) += by_column(:, c) for c = 0..columns.size()-1: a Jacobian over a
/// subset of x's columns added into one over all of x (equal rows). Throws std::invalid_argument
/// for a size mismatch or a column outside by_variable.
void scatterColumns(const Eigen::Ref<const Eigen::MatrixXd>& by_column,
                    std::span<const int> columns, Eigen::Ref<Eigen::MatrixXd> by_variable);

/// Read-only view of a column-major block whose rows are contiguous (a matrix, a range of its rows
/// or columns, a Map). Nothing is copied: the data must outlive the view.
using MatrixView = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

namespace detail {
[[noreturn]] void throwNonContiguousRows(Eigen::Index row_stride);
}  // namespace detail

/// The view of m (any direct-access Eigen object). A single row (1 x K, e.g. tau.row(j) or
/// v.transpose()) is accepted with any column stride. Throws std::invalid_argument for a
/// multi-row block whose rows are not contiguous (row-major storage).
template <class Derived>
MatrixView viewOf(const Eigen::DenseBase<Derived>& m) {
  static_assert(
      bool(Derived::Flags & Eigen::DirectAccessBit),
      "viewOf: needs a matrix, a block of one or a Map (direct access), not an expression");
  const Derived& d = m.derived();
  const Eigen::Index rows = d.rows(), cols = d.cols();
  const Eigen::Index row_stride = rows > 1 ? d.rowStride() : 1;
  if (row_stride != 1) detail::throwNonContiguousRows(row_stride);
  const Eigen::Index col_stride = cols > 1 ? d.colStride() : rows;
  return MatrixView(d.data(), rows, cols, Eigen::OuterStride<>(col_stride));
}

/// Per-sample Jacobians ∂v_k/∂x (c x n each, k = 0..K-1) of a sampled signal, not owned. Accepted
/// layouts, none copied:
///   - one matrix per sample: std::vector<Eigen::MatrixXd> (PlanarFlexibleChainSensitivities::dtau),
///     std::vector<Eigen::Matrix2Xd> (PlanarFlexibleChainSensitivities::dtip) or std::vector<Eigen::Matrix3Xd>;
///   - one stacked (K c) x n matrix, sample-major: rows k c .. k c + c - 1 hold sample k.
/// Default-constructed: none (values only).
class SampleJacobians {
 public:
  SampleJacobians() = default;
  SampleJacobians(const std::vector<Eigen::MatrixXd>& per_sample) : source_(&per_sample) {}
  SampleJacobians(const std::vector<Eigen::Matrix2Xd>& per_sample) : source_(&per_sample) {}
  SampleJacobians(const std::vector<Eigen::Matrix3Xd>& per_sample) : source_(&per_sample) {}
  /// Throws std::invalid_argument unless channels >= 1 divides stacked.rows().
  SampleJacobians(MatrixView stacked, int channels);

  bool empty() const { return std::holds_alternative<std::monostate>(source_); }
  /// K (0 when empty).
  Eigen::Index samples() const;
  /// ∂v_k/∂x, c x n. No bounds check (SampledSignal::check() does it once).
  MatrixView at(Eigen::Index k) const;

 private:
  struct Stacked {
    MatrixView matrix;
    int channels;
  };
  std::variant<std::monostate, const std::vector<Eigen::MatrixXd>*,
               const std::vector<Eigen::Matrix2Xd>*, const std::vector<Eigen::Matrix3Xd>*, Stacked>
      source_;
};

/// A signal v(t) with c channels sampled at K times, and optionally its Jacobians. Values are c x
/// K, one column per sample, as the simulations record them (PlanarFlexibleChainResponse::tau is n x K, the diff
/// drive's pose 3 x K): a view, so passing a history costs nothing.
struct SampledSignal {
  SampledSignal(std::span<const double> sample_times, MatrixView sample_values,
                SampleJacobians sample_jacobians = {})
      : times(sample_times), values(sample_values), jacobians(sample_jacobians) {}

  std::span<const double> times;  ///< K, non-decreasing, s
  MatrixView values;              ///< c x K
  SampleJacobians jacobians;      ///< K matrices c x n, or empty

  Eigen::Index samples() const { return values.cols(); }
  Eigen::Index channels() const { return values.rows(); }
  /// Throws std::invalid_argument naming `who` unless times has K entries, values `channels` rows
  /// (when channels >= 0) and, with want_jacobian, the Jacobians are K matrices c x n
  /// (n >= 0; with n < 0 any common column count). Returns the Jacobians' column count (0 without).
  Eigen::Index check(const char* who, Eigen::Index channels, bool want_jacobian,
                     Eigen::Index n) const;
};

/// The problems' constraint grid over `count` samples: every stride-th index from 0 and the last
/// one, stride = max(1, round(constraint_dt / output_dt)). Empty for count = 0.
std::vector<Eigen::Index> constraintGrid(Eigen::Index count, double constraint_dt,
                                         double output_dt);

/// Indices k with t0 - 1e-12 <= times[k] <= t1 + 1e-12 (ascending): an objective window.
std::vector<Eigen::Index> samplesInWindow(std::span<const double> times, double t0, double t1);

/// name + "@" + t printed as printf's %.4g ("tau1@0.25"): the name of a per-sample row.
std::string sampleRowName(const std::string& name, double t);

}  // namespace flexplan
