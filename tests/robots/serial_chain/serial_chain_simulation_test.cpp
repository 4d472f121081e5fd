// Forward dynamics of a serial chain under CVODES (serial_chain_simulation.cpp): computed torques
// of a known motion replayed give the motion back, free motion conserves energy, and a bad input
// is a reported status.
#include "planning/robots/serial_chain/serial_chain_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "planning/io/problem_file.hpp"
#include "planning/robots/serial_chain/serial_chain_kind.hpp"

namespace flexplan {
namespace {

SerialChainParams pumaParams() {
  return serialChainParams(loadProblemFile(std::string(FLEXPLAN_TEST_PROBLEMS) + "/puma-point-to-point.yaml"));
}

/// q(t) = q0 + a sin(w t) per joint, and its derivatives.
struct SineMotion {
  Eigen::VectorXd q0, a;
  double w = 2.0;
  Eigen::VectorXd q(double t) const { return q0 + a * std::sin(w * t); }
  Eigen::VectorXd qd(double t) const { return a * (w * std::cos(w * t)); }
  Eigen::VectorXd qdd(double t) const { return a * (-w * w * std::sin(w * t)); }
};

std::vector<double> times(double end, int count) {
  std::vector<double> t;
  for (int k = 0; k <= count; ++k) t.push_back(end * k / count);
  return t;
}

TEST(SerialChainSimulation, ComputedTorquesReplayedGiveTheMotionBack) {
  const SerialChainModel model(pumaParams());
  const int n = model.joints();
  SineMotion motion{Eigen::VectorXd::LinSpaced(n, 0.1, 0.6), Eigen::VectorXd::Constant(n, 0.3)};
  SerialChainData data(model);
  // Feedforward only (no feedback): the torques of the planned motion at time t.
  const SerialTorqueFn computed = [&](double t, const Eigen::Ref<const Eigen::VectorXd>&,
                                      const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> tau) {
    Eigen::VectorXd out(n);
    inverseDynamics(model, data, motion.q(t), motion.qd(t), motion.qdd(t), out);
    tau = out;
  };
  IntegratorOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  const std::vector<double> t = times(1.0, 20);
  const IntegrationResult r = simulateSerialChain(model, computed, motion.q(0), motion.qd(0), t, options);
  ASSERT_TRUE(r.ok()) << r.message;
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_LT((r.states.col(static_cast<Eigen::Index>(k)).head(n) - motion.q(t[k])).lpNorm<Eigen::Infinity>(), 1e-6)
        << "t = " << t[k];
  }
}

TEST(SerialChainSimulation, FreeMotionWithoutFrictionConservesEnergy) {
  SerialChainParams params = pumaParams();
  for (SerialJointParams& joint : params.joints) joint.viscous = joint.coulomb = 0.0;
  const SerialChainModel model(params);
  const int n = model.joints();
  const SerialTorqueFn none = [](double, const Eigen::Ref<const Eigen::VectorXd>&,
                                 const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); };
  IntegratorOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  const Eigen::VectorXd q0 = Eigen::VectorXd::LinSpaced(n, -0.4, 0.5);
  const Eigen::VectorXd qd0 = Eigen::VectorXd::Constant(n, 0.2);
  const IntegrationResult r = simulateSerialChain(model, none, q0, qd0, times(0.5, 5), options);
  ASSERT_TRUE(r.ok()) << r.message;
  SerialChainData data(model);
  const auto energy = [&](const Eigen::VectorXd& y) {
    return kineticEnergy(model, data, y.head(n), y.tail(n)) + potentialEnergy(model, data, y.head(n));
  };
  const double e0 = energy(r.states.col(0));
  for (Eigen::Index k = 1; k < r.states.cols(); ++k) EXPECT_NEAR(energy(r.states.col(k)), e0, 1e-6 * (1.0 + std::abs(e0)));
}

TEST(SerialChainSimulation, ABadStartIsAReportedStatusNotAThrow) {
  const SerialChainModel model(pumaParams());
  const int n = model.joints();
  const SerialTorqueFn none = [](double, const Eigen::Ref<const Eigen::VectorXd>&,
                                 const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); };
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(n);
  q0[0] = std::nan("");
  const IntegrationResult r = simulateSerialChain(model, none, q0, Eigen::VectorXd::Zero(n), times(0.1, 2), {});
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status, IntegratorStatus::InvalidInput);
}

}  // namespace
}  // namespace flexplan
