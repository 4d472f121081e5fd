#include "planning/terms/joint_limits.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

constexpr const char* kWho = "joint_limits";
constexpr const char* kQuantityNames[3] = {"q", "qd", "qdd"};
constexpr const TrajectoryQuantityExtrema JointExtrema::*kQuantities[3] = {
    &JointExtrema::position, &JointExtrema::velocity, &JointExtrema::acceleration};

void checkLimits(const char* quantity, const JointLimitsTerm::Limits& limits, int joints) {
  if (limits.empty()) return;
  if (static_cast<int>(limits.size()) != joints) {
    throw std::invalid_argument(std::string(kWho) + ": " + quantity + " has " +
                                std::to_string(limits.size()) + " entries, expected " +
                                std::to_string(joints));
  }
  for (std::size_t j = 0; j < limits.size(); ++j) {
    const auto [lo, hi] = limits[j];
    if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
      throw std::invalid_argument(std::string(kWho) + ": " + quantity + " of joint " +
                                  std::to_string(j + 1) + " needs lower <= upper, got [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
  }
}

}  // namespace

JointLimitsTerm::JointLimitsTerm(int joints, Limits q, Limits qd, Limits qdd) : joints_(joints) {
  if (joints < 1)
    throw std::invalid_argument(std::string(kWho) + ": expected joints >= 1, got " +
                                std::to_string(joints));
  const Limits* limits[3] = {&q, &qd, &qdd};
  for (int i = 0; i < 3; ++i) {
    checkLimits(kQuantityNames[i], *limits[i], joints);
    limited_[i] = !limits[i]->empty();
    if (!limited_[i]) continue;
    for (int j = 0; j < joints; ++j) {
      const auto [lo, hi] = (*limits[i])[static_cast<std::size_t>(j)];
      rows_.add(std::string(kQuantityNames[i]) + "_max" + std::to_string(j + 1), -kInfinity, hi);
      rows_.add(std::string(kQuantityNames[i]) + "_min" + std::to_string(j + 1), lo, kInfinity);
    }
  }
}

void JointLimitsTerm::evaluate(const std::vector<JointExtrema>& extrema, TermOutput out) const {
  if (out.withJacobian()) {
    throw std::invalid_argument(std::string(kWho) +
                                ": a Jacobian needs dp_dx (the other evaluate())");
  }
  evaluate(extrema, Eigen::MatrixXd(), out);
}

void JointLimitsTerm::evaluate(const std::vector<JointExtrema>& extrema,
                               const Eigen::Ref<const Eigen::MatrixXd>& dp_dx,
                               TermOutput out) const {
  out.check(kWho, size());
  if (static_cast<int>(extrema.size()) != joints_) {
    throw std::invalid_argument(std::string(kWho) + ": extrema has " +
                                std::to_string(extrema.size()) + " joints, expected " +
                                std::to_string(joints_));
  }
  if (out.withJacobian() && dp_dx.cols() != out.columns()) {
    throw std::invalid_argument(std::string(kWho) + ": dp_dx has " + std::to_string(dp_dx.cols()) +
                                " columns, expected " + std::to_string(out.columns()) +
                                " (the Jacobian's)");
  }
  int r = 0;
  const auto put = [&](const TrajectoryExtremum& e) {
    out.value()[r] = e.value;
    if (out.withJacobian()) {
      if (e.gradient.size() != dp_dx.rows()) {
        throw std::invalid_argument(std::string(kWho) + ": dp_dx has " +
                                    std::to_string(dp_dx.rows()) + " rows, expected " +
                                    std::to_string(e.gradient.size()) + " (trajectory parameters)");
      }
      out.jacobian().row(r).noalias() = e.gradient.transpose() * dp_dx;
    }
    ++r;
  };
  for (int i = 0; i < 3; ++i) {
    if (!limited_[i]) continue;
    for (int j = 0; j < joints_; ++j) {
      const TrajectoryQuantityExtrema& q = extrema[static_cast<std::size_t>(j)].*kQuantities[i];
      put(q.max);
      put(q.min);
    }
  }
}

}  // namespace flexplan
