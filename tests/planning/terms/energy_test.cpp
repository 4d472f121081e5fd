#include "planning/terms/energy.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace flexplan {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

void expectBitwiseEqual(double a, double b) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b)) << a << " vs " << b;
}

void expectBitwiseEqual(const MatrixXd& a, const MatrixXd& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  for (Eigen::Index i = 0; i < a.size(); ++i) expectBitwiseEqual(a.data()[i], b.data()[i]);
}

// Torques n x K with Jacobians n x Ns on an output grid (dt = 0.01, the end added).
struct Torques {
  std::vector<double> times;
  MatrixXd tau;
  std::vector<MatrixXd> dtau;
  Torques(int n, int K, int Ns, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> N(0.0, 1.0);
    for (int k = 0; k + 1 < K; ++k) times.push_back(0.01 * k);
    times.push_back(0.01 * (K - 2) + 0.0037);
    tau = MatrixXd::NullaryExpr(n, K, [&] { return 3.0 * N(rng); });
    for (int k = 0; k < K; ++k)
      dtau.push_back(MatrixXd::NullaryExpr(n, Ns, [&] { return N(rng); }));
  }
};

// PlanarFlexibleChainProblem: objectiveValue ("energy") and evaluateObjective's energy gradient over the
// sensitivity columns.
double armEnergy(const Torques& r, double motion_end) {
  double sum = 0.0;
  for (std::size_t k = 1; k < r.times.size() && r.times[k] <= motion_end + 1e-12; ++k) {
    const auto kk = static_cast<Eigen::Index>(k);
    sum += 0.5 * (r.tau.col(kk).squaredNorm() + r.tau.col(kk - 1).squaredNorm()) *
           (r.times[k] - r.times[k - 1]);
  }
  return sum;
}

Eigen::RowVectorXd armEnergyGradient(const Torques& r, double motion_end, Eigen::Index Ns) {
  Eigen::RowVectorXd by_column = Eigen::RowVectorXd::Zero(Ns);
  for (std::size_t k = 1; k < r.times.size() && r.times[k] <= motion_end + 1e-12; ++k) {
    const auto kk = static_cast<Eigen::Index>(k);
    by_column +=
        (r.tau.col(kk).transpose() * r.dtau[k] + r.tau.col(kk - 1).transpose() * r.dtau[k - 1]) *
        (r.times[k] - r.times[k - 1]);
  }
  return by_column;
}

TEST(EnergyTerm, ReproducesTheArmProblemsEnergyObjectiveBitForBit) {
  // Odd joint counts put every other torque column off the vector alignment; Ns > 256 takes the
  // scratch rows from the heap.
  for (const int n : {1, 2, 3, 6}) {
    for (const int Ns : {1, 5, 8, 13, 300}) {
      const Torques r(n, 37, Ns, static_cast<unsigned>(n * 100 + Ns));
      for (const double end : {0.2, 0.35, r.times.back(), kInfinity}) {
        const EnergyTerm term;
        double value = 0.0;
        VectorXd gradient(Ns);
        term.evaluate(SampledSignal(r.times, viewOf(r.tau), r.dtau), end,
                      objectiveOutput(value, &gradient));
        expectBitwiseEqual(value, armEnergy(r, end));
        expectBitwiseEqual(gradient.transpose(), armEnergyGradient(r, end, Ns));
      }
    }
  }
}

TEST(EnergyTerm, ReproducesTheDifferentialDriveEnergyBitForBit) {
  // DifferentialDriveProblem::values: the same trapezoid over every sample, with dt taken first.
  const Torques r(2, 120, 1, 3);
  double energy = 0.0;
  for (Eigen::Index k = 1; k < r.tau.cols(); ++k) {
    const double dt =
        r.times[static_cast<std::size_t>(k)] - r.times[static_cast<std::size_t>(k - 1)];
    energy += 0.5 * (r.tau.col(k).squaredNorm() + r.tau.col(k - 1).squaredNorm()) * dt;
  }
  double value = 0.0;
  EnergyTerm().evaluate(SampledSignal(r.times, viewOf(r.tau)), kInfinity,
                        objectiveOutput(value, nullptr));
  expectBitwiseEqual(value, energy);
}

TEST(AbsIntegralTerm, ReproducesTheDifferentialDrivePathLengthBitForBit) {
  // DifferentialDriveProblem::values: ∫ |v_C| dt with v_C = bodyVelocity(q̇)[0] = r/2 (q̇_R + q̇_L).
  const Torques wheels(2, 90, 1, 4);
  const double radius = 0.05, separation = 0.3;
  Eigen::Matrix2d body;
  body << radius / 2.0, radius / 2.0, radius / separation, -radius / separation;
  const auto speed = [&](Eigen::Index k) { return (body * Eigen::Vector2d(wheels.tau.col(k)))[0]; };
  double path_length = 0.0;
  Eigen::RowVectorXd v(wheels.tau.cols());
  for (Eigen::Index k = 0; k < v.size(); ++k) v[k] = speed(k);
  for (Eigen::Index k = 1; k < v.size(); ++k) {
    const double dt =
        wheels.times[static_cast<std::size_t>(k)] - wheels.times[static_cast<std::size_t>(k - 1)];
    path_length += 0.5 * (std::abs(speed(k)) + std::abs(speed(k - 1))) * dt;
  }
  double value = 0.0;
  AbsIntegralTerm("path_length")
      .evaluate(SampledSignal(wheels.times, viewOf(v)), kInfinity, objectiveOutput(value, nullptr));
  expectBitwiseEqual(value, path_length);
}

TEST(AbsolutePowerTerm, AtRestJointsContributeNoGradient) {
  // Joint 2 is at rest (q̇ = 0): its |τ q̇| sits on the kink, sign(0) = 0 drops it.
  const std::vector<double> times{0.0, 1.0};
  MatrixXd tau(2, 2), qd(2, 2);
  tau << 1.0, 2.0, 5.0, 6.0;
  qd << 3.0, -1.0, 0.0, 0.0;
  std::vector<MatrixXd> dtau(2, MatrixXd::Zero(2, 4)), dqd(2, MatrixXd::Zero(2, 4));
  dtau[0](0, 0) = 1.0;  // ∂τ_1(t0)/∂x0
  dqd[1](0, 1) = 1.0;   // ∂q̇_1(t1)/∂x1
  dtau[1](1, 2) = 1.0;  // ∂τ_2(t1)/∂x2: no effect while q̇_2 = 0
  dqd[0](1, 3) = 1.0;   // ∂q̇_2(t0)/∂x3: |τ_2| ∂|q̇_2| has no sign at 0
  double value = 0.0;
  VectorXd gradient(4);
  AbsolutePowerTerm().evaluate(SampledSignal(times, viewOf(tau), dtau),
                               SampledSignal(times, viewOf(qd), dqd), kInfinity,
                               objectiveOutput(value, &gradient));
  EXPECT_EQ(value, 0.5 * (3.0 + 2.0));
  EXPECT_EQ(gradient[0], 0.5 * 3.0);   // sign(3) q̇ = 3, weight 0.5
  EXPECT_EQ(gradient[1], 0.5 * -2.0);  // sign(2 (-1)) τ = -2
  EXPECT_EQ(gradient[2], 0.0);
  EXPECT_EQ(gradient[3], 0.0);
}

TEST(EnergyTerms, RejectMismatchedInputs) {
  const Torques r(2, 5, 3, 1), q(3, 5, 3, 2);
  double value = 0.0;
  VectorXd gradient(4);
  EXPECT_THROW(EnergyTerm().evaluate(SampledSignal(r.times, viewOf(r.tau), r.dtau), kInfinity,
                                     objectiveOutput(value, &gradient)),
               std::invalid_argument);
  EXPECT_THROW(AbsolutePowerTerm().evaluate(SampledSignal(r.times, viewOf(r.tau)),
                                            SampledSignal(q.times, viewOf(q.tau)), kInfinity,
                                            objectiveOutput(value, nullptr)),
               std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
