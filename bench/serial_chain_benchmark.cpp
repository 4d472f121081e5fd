// Serial chain (dynamics/serial_chain) against Orocos KDL on the PUMA 560, in the same run:
//   rnea         our inverseDynamics            vs KDL ChainIdSolver_RNE::CartToJnt
//   fk           our forwardKinematics          vs KDL ChainFkSolverPos_recursive::JntToCart
//   jacobian     our toolJacobian               vs KDL ChainJntToJacSolver::JntToJac
//   mass_matrix  our massMatrix (composite rigid body) vs KDL ChainDynParam::JntToMass
// Both sides see the same precomputed random states, one state per iteration, and no friction
// (KDL has none). After the Google Benchmark table the program prints the ratios KDL/ours of the
// CPU time per iteration measured here (the median when repetitions are asked for),
// and the largest torque difference on the states as a check that both did the same work.
// The RNEA derivatives (serial_chain_derivatives.hpp), on the same states:
//   rnea_derivatives          τ, ∂τ/∂q, ∂τ/∂q̇ and ∂τ/∂q̈ = M (one call)
//   rnea_forward_differences  τ and forward differences of our RNEA in q and q̇ (2n + 1 RNEAs)
// and the program prints their times over one RNEA's, and the differences' over the derivatives'.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dynamics/serial_chain/serial_chain.hpp"
#include "dynamics/serial_chain/serial_chain_derivatives.hpp"

namespace {

using flexplan::SerialChainData;
using flexplan::SerialChainModel;
using flexplan::SerialChainParams;
using flexplan::SerialJointParams;

constexpr int kStates = 256;

SerialChainParams benchmarkRobot() {
  SerialChainParams params = SerialChainParams::puma560();
  params.tool_position = Eigen::Vector3d(0.0, 0.0, 0.1);
  return params;
}

/// The KDL chain of a standard DH table: one segment per row (joint about or along z_{i-1},
/// tip frame Rz(θ) Tz(d) Tx(a) Rx(α), inertia in that tip frame) and a fixed tool segment.
KDL::Chain kdlChain(const SerialChainParams& params) {
  KDL::Chain chain;
  for (const SerialJointParams& row : params.joints) {
    const bool revolute = row.type == SerialJointParams::Type::Revolute;
    const auto [ixx, iyy, izz, ixy, ixz, iyz] = row.inertia;
    const KDL::RigidBodyInertia inertia(row.mass,
                                        KDL::Vector(row.com.x(), row.com.y(), row.com.z()),
                                        KDL::RotationalInertia(ixx, iyy, izz, ixy, ixz, iyz));
    const KDL::Frame tip =
        KDL::Frame(KDL::Rotation::RotZ(row.theta)) * KDL::Frame(KDL::Vector(0.0, 0.0, row.d)) *
        KDL::Frame(KDL::Vector(row.a, 0.0, 0.0)) * KDL::Frame(KDL::Rotation::RotX(row.alpha));
    chain.addSegment(
        KDL::Segment(KDL::Joint(revolute ? KDL::Joint::RotZ : KDL::Joint::TransZ), tip, inertia));
  }
  const Eigen::Vector3d& t = params.tool_position;
  chain.addSegment(
      KDL::Segment(KDL::Joint(KDL::Joint::Fixed), KDL::Frame(KDL::Vector(t.x(), t.y(), t.z()))));
  return chain;
}

struct States {
  std::vector<Eigen::VectorXd> q, qd, qdd;
  std::vector<KDL::JntArray> kdl_q, kdl_qd, kdl_qdd;
};

KDL::JntArray toKdl(const Eigen::VectorXd& v) {
  KDL::JntArray out(static_cast<unsigned>(v.size()));
  out.data = v;
  return out;
}

States randomStates(int joints) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto draw = [&](double scale) {
    Eigen::VectorXd v(joints);
    for (int i = 0; i < joints; ++i) v[i] = scale * unit(rng);
    return v;
  };
  States states;
  for (int k = 0; k < kStates; ++k) {
    states.q.push_back(draw(std::numbers::pi));
    states.qd.push_back(draw(2.0));
    states.qdd.push_back(draw(5.0));
    states.kdl_q.push_back(toKdl(states.q.back()));
    states.kdl_qd.push_back(toKdl(states.qd.back()));
    states.kdl_qdd.push_back(toKdl(states.qdd.back()));
  }
  return states;
}

/// Everything the benchmarks share, built once before the first of them runs.
struct Fixture {
  SerialChainParams params = benchmarkRobot();
  SerialChainModel model{params};
  SerialChainData data{model};
  States states = randomStates(model.joints());
  KDL::Chain chain = kdlChain(params);
  KDL::Vector gravity{params.gravity.x(), params.gravity.y(), params.gravity.z()};
  KDL::ChainIdSolver_RNE kdl_rne{chain, gravity};
  KDL::ChainFkSolverPos_recursive kdl_fk{chain};
  KDL::ChainJntToJacSolver kdl_jacobian{chain};
  KDL::ChainDynParam kdl_dynamics{chain, gravity};
  KDL::Wrenches no_wrenches{chain.getNrOfSegments(), KDL::Wrench::Zero()};
  flexplan::SerialChainDerivativeData derivative_data{model};
};

Fixture& fixture() {
  static Fixture shared;
  return shared;
}

/// Cycles through the states so both sides see the same sequence.
class StateCycle {
 public:
  int next() {
    const int current = index_;
    index_ = (index_ + 1) % kStates;
    return current;
  }

 private:
  int index_ = 0;
};

void BM_ours_rnea(benchmark::State& state) {
  Fixture& f = fixture();
  Eigen::VectorXd tau(f.model.joints());
  StateCycle cycle;
  for (auto _ : state) {
    const int k = cycle.next();
    flexplan::inverseDynamics(f.model, f.data, f.states.q[k], f.states.qd[k], f.states.qdd[k], tau);
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
  }
}

void BM_kdl_rnea(benchmark::State& state) {
  Fixture& f = fixture();
  KDL::JntArray tau(f.chain.getNrOfJoints());
  StateCycle cycle;
  for (auto _ : state) {
    const int k = cycle.next();
    f.kdl_rne.CartToJnt(f.states.kdl_q[k], f.states.kdl_qd[k], f.states.kdl_qdd[k], f.no_wrenches,
                        tau);
    benchmark::DoNotOptimize(tau.data.data());
    benchmark::ClobberMemory();
  }
}

void BM_ours_fk(benchmark::State& state) {
  Fixture& f = fixture();
  StateCycle cycle;
  for (auto _ : state) {
    flexplan::forwardKinematics(f.model, f.data, f.states.q[cycle.next()]);
    benchmark::DoNotOptimize(f.data.tool_position.data());
    benchmark::ClobberMemory();
  }
}

void BM_kdl_fk(benchmark::State& state) {
  Fixture& f = fixture();
  KDL::Frame tool;
  StateCycle cycle;
  for (auto _ : state) {
    f.kdl_fk.JntToCart(f.states.kdl_q[cycle.next()], tool);
    benchmark::DoNotOptimize(&tool);
    benchmark::ClobberMemory();
  }
}

void BM_ours_jacobian(benchmark::State& state) {
  Fixture& f = fixture();
  Eigen::MatrixXd jacobian(6, f.model.joints());
  StateCycle cycle;
  for (auto _ : state) {
    flexplan::toolJacobian(f.model, f.data, f.states.q[cycle.next()], jacobian);
    benchmark::DoNotOptimize(jacobian.data());
    benchmark::ClobberMemory();
  }
}

void BM_kdl_jacobian(benchmark::State& state) {
  Fixture& f = fixture();
  KDL::Jacobian jacobian(f.chain.getNrOfJoints());
  StateCycle cycle;
  for (auto _ : state) {
    f.kdl_jacobian.JntToJac(f.states.kdl_q[cycle.next()], jacobian);
    benchmark::DoNotOptimize(jacobian.data.data());
    benchmark::ClobberMemory();
  }
}

void BM_ours_mass_matrix(benchmark::State& state) {
  Fixture& f = fixture();
  Eigen::MatrixXd mass(f.model.joints(), f.model.joints());
  StateCycle cycle;
  for (auto _ : state) {
    flexplan::massMatrix(f.model, f.data, f.states.q[cycle.next()], mass);
    benchmark::DoNotOptimize(mass.data());
    benchmark::ClobberMemory();
  }
}

void BM_kdl_mass_matrix(benchmark::State& state) {
  Fixture& f = fixture();
  KDL::JntSpaceInertiaMatrix mass(f.chain.getNrOfJoints());
  StateCycle cycle;
  for (auto _ : state) {
    f.kdl_dynamics.JntToMass(f.states.kdl_q[cycle.next()], mass);
    benchmark::DoNotOptimize(mass.data.data());
    benchmark::ClobberMemory();
  }
}

/// The derivative outputs of one call: τ (n) and three n x n matrices.
struct DerivativeOutputs {
  explicit DerivativeOutputs(int n)
      : tau(n), dq(n, n), dqd(n, n), dqdd(n, n), tau_step(n), q_step(n), qd_step(n) {}
  Eigen::VectorXd tau;
  Eigen::MatrixXd dq, dqd, dqdd;
  Eigen::VectorXd tau_step, q_step, qd_step;  // the finite differences' scratch
};

void BM_ours_rnea_derivatives(benchmark::State& state) {
  Fixture& f = fixture();
  const int n = f.model.joints();
  DerivativeOutputs out(n);
  StateCycle cycle;
  for (auto _ : state) {
    const int k = cycle.next();
    flexplan::inverseDynamicsDerivatives(f.model, f.derivative_data, f.states.q[k],
                                         f.states.qd[k], f.states.qdd[k], out.tau, out.dq,
                                         out.dqd, out.dqdd);
    benchmark::DoNotOptimize(out.dq.data());
    benchmark::DoNotOptimize(out.dqd.data());
    benchmark::ClobberMemory();
  }
}


/// What the derivatives replace: forward differences (step 1e-7) of our RNEA in q and q̇.
void BM_ours_rnea_forward_differences(benchmark::State& state) {
  Fixture& f = fixture();
  const int n = f.model.joints();
  const double h = 1e-7;
  DerivativeOutputs out(n);
  StateCycle cycle;
  for (auto _ : state) {
    const int k = cycle.next();
    const Eigen::VectorXd& q = f.states.q[k];
    const Eigen::VectorXd& qd = f.states.qd[k];
    const Eigen::VectorXd& qdd = f.states.qdd[k];
    flexplan::inverseDynamics(f.model, f.data, q, qd, qdd, out.tau);
    out.q_step = q;
    out.qd_step = qd;
    for (int j = 0; j < n; ++j) {
      out.q_step[j] += h;
      flexplan::inverseDynamics(f.model, f.data, out.q_step, qd, qdd, out.tau_step);
      out.dq.col(j) = (out.tau_step - out.tau) / h;
      out.q_step[j] = q[j];
      out.qd_step[j] += h;
      flexplan::inverseDynamics(f.model, f.data, q, out.qd_step, qdd, out.tau_step);
      out.dqd.col(j) = (out.tau_step - out.tau) / h;
      out.qd_step[j] = qd[j];
    }
    benchmark::DoNotOptimize(out.dq.data());
    benchmark::DoNotOptimize(out.dqd.data());
    benchmark::ClobberMemory();
  }
}

BENCHMARK(BM_ours_rnea)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_kdl_rnea)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ours_fk)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_kdl_fk)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ours_jacobian)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_kdl_jacobian)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ours_mass_matrix)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_kdl_mass_matrix)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ours_rnea_derivatives)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ours_rnea_forward_differences)->Unit(benchmark::kNanosecond);

/// The console table as usual, plus each function's CPU time per iteration: the median when
/// repetitions were asked for, the single run's time otherwise.
class CollectingReporter final : public benchmark::ConsoleReporter {
 public:
  // Colour only on a terminal, so output written through tee stays plain.
  CollectingReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred || run.iterations == 0) continue;
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      if (run.run_type == Run::RT_Aggregate && !median) continue;
      const double seconds =
          run.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
      Timing& timing = timings_[run.run_name.function_name];
      if (median) {
        timing.median = seconds;
      } else {
        timing.single = seconds;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

  /// CPU seconds per iteration, or a negative number when the benchmark did not run.
  double seconds(const std::string& name) const {
    const auto it = timings_.find(name);
    if (it == timings_.end()) return -1.0;
    return it->second.median > 0.0 ? it->second.median : it->second.single;
  }

 private:
  struct Timing {
    double single = -1.0;
    double median = -1.0;
  };
  std::map<std::string, Timing> timings_;
};

void printRatio(const CollectingReporter& reporter, const std::string& what,
                const std::string& label) {
  const double ours = reporter.seconds("BM_ours_" + what);
  const double kdl = reporter.seconds("BM_kdl_" + what);
  if (ours <= 0.0 || kdl <= 0.0) {
    std::printf("ratio KDL/ours %s: unavailable (both benchmarks must run)\n", label.c_str());
    return;
  }
  std::printf("ratio KDL/ours %s: %.2f  (ours %.1f ns, KDL %.1f ns per call)\n", label.c_str(),
              kdl / ours, 1e9 * ours, 1e9 * kdl);
}

/// numerator / denominator of two of our benchmarks, e.g. the derivatives over one RNEA.
void printOwnRatio(const CollectingReporter& reporter, const std::string& numerator,
                   const std::string& denominator, const std::string& label) {
  const double top = reporter.seconds("BM_ours_" + numerator);
  const double bottom = reporter.seconds("BM_ours_" + denominator);
  if (top <= 0.0 || bottom <= 0.0) {
    std::printf("ratio %s: unavailable (both benchmarks must run)\n", label.c_str());
    return;
  }
  std::printf("ratio %s: %.2f  (%.1f ns over %.1f ns per call)\n", label.c_str(), top / bottom,
              1e9 * top, 1e9 * bottom);
}

/// Largest |τ_ours − τ_KDL| over the benchmark states: both sides computed the same thing.
double largestTorqueDifference() {
  Fixture& f = fixture();
  Eigen::VectorXd tau(f.model.joints());
  KDL::JntArray kdl_tau(f.chain.getNrOfJoints());
  double largest = 0.0;
  for (int k = 0; k < kStates; ++k) {
    flexplan::inverseDynamics(f.model, f.data, f.states.q[k], f.states.qd[k], f.states.qdd[k], tau);
    f.kdl_rne.CartToJnt(f.states.kdl_q[k], f.states.kdl_qd[k], f.states.kdl_qdd[k], f.no_wrenches,
                        kdl_tau);
    largest = std::max(largest, (tau - kdl_tau.data).cwiseAbs().maxCoeff());
  }
  return largest;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::printf("\n== serial chain vs KDL: PUMA 560, %d random states ==\n", kStates);
  printRatio(reporter, "rnea", "RNEA");
  printRatio(reporter, "fk", "FK");
  printRatio(reporter, "jacobian", "Jacobian");
  printRatio(reporter, "mass_matrix", "mass matrix");
  std::printf("max |tau_ours - tau_KDL| on the states: %.3g N m\n", largestTorqueDifference());
  std::printf("\n== RNEA derivatives (n = %d), same states ==\n", fixture().model.joints());
  printOwnRatio(reporter, "rnea_derivatives", "rnea", "derivatives (dq, dqd, M) / RNEA");
  printOwnRatio(reporter, "rnea_forward_differences", "rnea",
                "forward differences (2n + 1 RNEAs) / RNEA");
  printOwnRatio(reporter, "rnea_forward_differences", "rnea_derivatives",
                "forward differences (dq, dqd only) / derivatives (dq, dqd, M)");
  return 0;
}
