#include "planning/terms/term.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

// A Map of no data: what a values-only output's Jacobian refers to.
Eigen::Map<Eigen::MatrixXd> noMatrix() { return Eigen::Map<Eigen::MatrixXd>(nullptr, 0, 0); }

}  // namespace

namespace detail {
void throwNonContiguousRows(Eigen::Index row_stride) {
  throw std::invalid_argument(
      "viewOf: the rows of a multi-row block must be contiguous (row stride 1, "
      "column-major), got row stride " +
      std::to_string(row_stride));
}
}  // namespace detail

void TermRows::add(std::string name, double lo, double hi) {
  names.push_back(std::move(name));
  const Eigen::Index m = lower.size();
  lower.conservativeResize(m + 1);
  upper.conservativeResize(m + 1);
  lower[m] = lo;
  upper[m] = hi;
}

void TermRows::append(const TermRows& other) {
  for (int r = 0; r < other.size(); ++r)
    add(other.names[static_cast<std::size_t>(r)], other.lower[r], other.upper[r]);
}

int appendRows(const TermRows& rows, std::vector<std::string>& names, std::vector<double>& lower,
               std::vector<double>& upper) {
  if (names.size() != lower.size() || names.size() != upper.size()) {
    throw std::invalid_argument("appendRows: names, lower and upper have " +
                                std::to_string(names.size()) + ", " + std::to_string(lower.size()) +
                                " and " + std::to_string(upper.size()) +
                                " entries, expected equal counts");
  }
  const int offset = static_cast<int>(names.size());
  for (int r = 0; r < rows.size(); ++r) {
    names.push_back(rows.names[static_cast<std::size_t>(r)]);
    lower.push_back(rows.lower[r]);
    upper.push_back(rows.upper[r]);
  }
  return offset;
}

TermOutput::TermOutput(Eigen::Ref<Eigen::VectorXd> value)
    : value_(value), jacobian_(noMatrix()), with_jacobian_(false) {}

TermOutput::TermOutput(Eigen::Ref<Eigen::VectorXd> value, Eigen::Ref<Eigen::MatrixXd> jacobian)
    : value_(value), jacobian_(jacobian), with_jacobian_(true) {}

void TermOutput::check(const char* who, int rows) const {
  if (value_.size() != rows) {
    throw std::invalid_argument(std::string(who) + ": value block has " +
                                std::to_string(value_.size()) + " entries, expected " +
                                std::to_string(rows));
  }
  if (with_jacobian_ && jacobian_.rows() != rows) {
    throw std::invalid_argument(std::string(who) + ": Jacobian block is " +
                                shape(jacobian_.rows(), jacobian_.cols()) + ", expected " +
                                std::to_string(rows) + " rows");
  }
}

TermOutput objectiveOutput(double& value, Eigen::VectorXd* gradient) {
  Eigen::Map<Eigen::VectorXd> v(&value, 1);
  if (gradient == nullptr) return TermOutput(v);
  return TermOutput(v, Eigen::Map<Eigen::MatrixXd>(gradient->data(), 1, gradient->size()));
}

TermOutput TermValue::output(int rows, Eigen::Index n, bool with_jacobian) {
  value.resize(rows);
  if (!with_jacobian) {
    jacobian.resize(0, 0);
    return TermOutput(value);
  }
  jacobian.resize(rows, n);
  return TermOutput(value, jacobian);
}

void scatterColumns(const Eigen::Ref<const Eigen::MatrixXd>& by_column,
                    std::span<const int> columns, Eigen::Ref<Eigen::MatrixXd> by_variable) {
  if (by_column.rows() != by_variable.rows() ||
      by_column.cols() != static_cast<Eigen::Index>(columns.size())) {
    throw std::invalid_argument(
        "scatterColumns: by_column is " + shape(by_column.rows(), by_column.cols()) +
        ", expected " + std::to_string(by_variable.rows()) + "x" + std::to_string(columns.size()) +
        " (rows of by_variable x columns)");
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const int to = columns[c];
    if (to < 0 || to >= by_variable.cols()) {
      throw std::invalid_argument("scatterColumns: column " + std::to_string(to) + " outside 0.." +
                                  std::to_string(by_variable.cols() - 1));
    }
    by_variable.col(to) += by_column.col(static_cast<Eigen::Index>(c));
  }
}

SampleJacobians::SampleJacobians(MatrixView stacked, int channels)
    : source_(Stacked{stacked, channels}) {
  if (channels < 1 || stacked.rows() % channels != 0) {
    throw std::invalid_argument(
        "SampleJacobians: a stacked matrix of " + std::to_string(stacked.rows()) +
        " rows does not hold whole samples of " + std::to_string(channels) + " channels");
  }
}

Eigen::Index SampleJacobians::samples() const {
  struct Count {
    Eigen::Index operator()(std::monostate) const { return 0; }
    Eigen::Index operator()(const std::vector<Eigen::MatrixXd>* v) const {
      return static_cast<Eigen::Index>(v->size());
    }
    Eigen::Index operator()(const std::vector<Eigen::Matrix2Xd>* v) const {
      return static_cast<Eigen::Index>(v->size());
    }
    Eigen::Index operator()(const std::vector<Eigen::Matrix3Xd>* v) const {
      return static_cast<Eigen::Index>(v->size());
    }
    Eigen::Index operator()(const Stacked& s) const { return s.matrix.rows() / s.channels; }
  };
  return std::visit(Count{}, source_);
}

MatrixView SampleJacobians::at(Eigen::Index k) const {
  struct At {
    Eigen::Index k;
    MatrixView operator()(std::monostate) const {
      return MatrixView(nullptr, 0, 0, Eigen::OuterStride<>(0));
    }
    MatrixView operator()(const std::vector<Eigen::MatrixXd>* v) const {
      return viewOf((*v)[static_cast<std::size_t>(k)]);
    }
    MatrixView operator()(const std::vector<Eigen::Matrix2Xd>* v) const {
      return viewOf((*v)[static_cast<std::size_t>(k)]);
    }
    MatrixView operator()(const std::vector<Eigen::Matrix3Xd>* v) const {
      return viewOf((*v)[static_cast<std::size_t>(k)]);
    }
    MatrixView operator()(const Stacked& s) const {
      return MatrixView(s.matrix.data() + k * s.channels, s.channels, s.matrix.cols(),
                        Eigen::OuterStride<>(s.matrix.outerStride()));
    }
  };
  return std::visit(At{k}, source_);
}

Eigen::Index SampledSignal::check(const char* who, Eigen::Index want_channels, bool want_jacobian,
                                  Eigen::Index n) const {
  // Messages are built on failure only: the check runs on every evaluation.
  const auto name = [who] { return std::string(who); };
  const Eigen::Index K = samples();
  if (static_cast<Eigen::Index>(times.size()) != K) {
    throw std::invalid_argument(name() + ": signal has " + std::to_string(times.size()) +
                                " times for " + std::to_string(K) + " samples (value columns)");
  }
  if (want_channels >= 0 && channels() != want_channels) {
    throw std::invalid_argument(name() + ": signal has " + std::to_string(channels()) +
                                " channels, expected " + std::to_string(want_channels));
  }
  if (!want_jacobian) return 0;
  if (jacobians.samples() != K) {
    throw std::invalid_argument(name() + ": signal has " + std::to_string(jacobians.samples()) +
                                " sample Jacobians, expected " + std::to_string(K));
  }
  Eigen::Index cols = n;
  for (Eigen::Index k = 0; k < K; ++k) {
    const MatrixView J = jacobians.at(k);
    if (cols < 0) cols = J.cols();
    if (J.rows() != channels() || J.cols() != cols) {
      throw std::invalid_argument(name() + ": Jacobian of sample " + std::to_string(k) + " is " +
                                  shape(J.rows(), J.cols()) + ", expected " +
                                  shape(channels(), cols));
    }
  }
  return std::max<Eigen::Index>(cols, 0);
}

std::vector<Eigen::Index> constraintGrid(Eigen::Index count, double constraint_dt,
                                         double output_dt) {
  const Eigen::Index stride = std::max<Eigen::Index>(1, std::lround(constraint_dt / output_dt));
  std::vector<Eigen::Index> samples;
  for (Eigen::Index k = 0; k < count; k += stride) samples.push_back(k);
  if (count > 0 && samples.back() != count - 1) samples.push_back(count - 1);
  return samples;
}

std::vector<Eigen::Index> samplesInWindow(std::span<const double> times, double t0, double t1) {
  std::vector<Eigen::Index> samples;
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (times[k] >= t0 - 1e-12 && times[k] <= t1 + 1e-12)
      samples.push_back(static_cast<Eigen::Index>(k));
  }
  return samples;
}

std::string sampleRowName(const std::string& name, double t) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.4g", t);
  return name + "@" + buffer;
}

}  // namespace flexplan
