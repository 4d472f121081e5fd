#include "dynamics/serial_chain/serial_chain.hpp"

#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "support/allocation_counter.hpp"
#include "support/serial_chain_kdl.hpp"

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using Convention = SerialChainParams::Convention;
using JointType = SerialJointParams::Type;
using std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Robots

/// The published PUMA 560 with the parts that its data leave at zero filled in (a massive link
/// 1, products of inertia, joint offsets, a tool point off every axis), so that every term of
/// the model is exercised.
SerialChainParams pumaExercised() {
  SerialChainParams params = SerialChainParams::puma560();
  std::vector<SerialJointParams>& j = params.joints;
  j[0].mass = 2.5;
  j[0].com = Vector3d(0.01, -0.02, 0.05);
  j[0].inertia = {0.20, 0.35, 0.22, 0.01, -0.005, 0.02};
  j[1].inertia = {0.13, 0.524, 0.539, 0.01, -0.02, 0.015};
  j[2].inertia = {0.066, 0.086, 0.0125, -0.004, 0.002, 0.003};
  j[3].inertia = {1.8e-3, 1.3e-3, 1.8e-3, 1e-4, -5e-5, 8e-5};
  j[4].inertia = {0.3e-3, 0.4e-3, 0.3e-3, -2e-5, 1e-5, 3e-5};
  j[5].inertia = {0.15e-3, 0.15e-3, 0.04e-3, 5e-6, -3e-6, 2e-6};
  j[4].com = Vector3d(0.003, -0.002, 0.004);
  j[1].theta = 0.1;
  j[4].theta = -0.2;
  params.tool_position = Vector3d(0.02, -0.01, 0.12);
  return params;
}

/// The same physical robot described in modified DH. Modified frame i sits on axis i: it is
/// standard frame i moved back by Tx(a_i) Rx(α_i), so row i takes the previous row's (a, α)
/// and link i's mass properties and the tool point move into the new frames.
SerialChainParams sameRobotInModifiedDh(const SerialChainParams& standard) {
  SerialChainParams modified = standard;
  modified.convention = Convention::Modified;
  const auto moved_back = [](const SerialJointParams& row, const Vector3d& point) -> Vector3d {
    return Vector3d(row.a, 0.0, 0.0) + Eigen::AngleAxisd(row.alpha, Vector3d::UnitX()) * point;
  };
  for (std::size_t i = 0; i < standard.joints.size(); ++i) {
    const SerialJointParams& row = standard.joints[i];
    SerialJointParams& out = modified.joints[i];
    out.a = i == 0 ? 0.0 : standard.joints[i - 1].a;
    out.alpha = i == 0 ? 0.0 : standard.joints[i - 1].alpha;
    out.com = moved_back(row, row.com);
    const auto [ixx, iyy, izz, ixy, ixz, iyz] = row.inertia;
    Matrix3d tensor;
    tensor << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    const Matrix3d rotation = Eigen::AngleAxisd(row.alpha, Vector3d::UnitX()).toRotationMatrix();
    const Matrix3d turned = rotation * tensor * rotation.transpose();
    out.inertia = {turned(0, 0), turned(1, 1), turned(2, 2),
                   turned(0, 1), turned(0, 2), turned(1, 2)};
  }
  modified.tool_position = moved_back(standard.joints.back(), standard.tool_position);
  return modified;
}

SerialJointParams joint(JointType type, double a, double alpha, double d, double theta, double mass,
                        const Vector3d& com, const std::array<double, 6>& inertia) {
  SerialJointParams row;
  row.type = type;
  row.a = a;
  row.alpha = alpha;
  row.d = d;
  row.theta = theta;
  row.mass = mass;
  row.com = com;
  row.inertia = inertia;
  return row;
}

/// Two prismatic axes carrying a two-revolute arm, with twists and offsets that make it spatial.
SerialChainParams carriagePprr() {
  SerialChainParams params;
  params.joints = {
      joint(JointType::Prismatic, 0.15, -pi / 2, 0.40, 0.3, 12.0, {0.02, -0.05, 0.10},
            {0.30, 0.25, 0.20, 0.02, -0.01, 0.015}),
      joint(JointType::Prismatic, 0.10, pi / 2, 0.25, pi / 2, 6.0, {-0.03, 0.04, -0.08},
            {0.10, 0.12, 0.08, -0.01, 0.005, 0.02}),
      joint(JointType::Revolute, 0.35, pi / 3, 0.12, -0.2, 3.5, {-0.15, 0.01, 0.03},
            {0.02, 0.05, 0.045, 0.003, -0.002, 0.001}),
      joint(JointType::Revolute, 0.25, -pi / 4, 0.05, 0.1, 1.2, {-0.10, 0.02, 0.01},
            {0.005, 0.012, 0.010, 0.001, 0.0005, -0.0008}),
  };
  params.tool_position = Vector3d(0.05, 0.0, 0.02);
  return params;
}

SerialChainParams withGravity(SerialChainParams params, const Vector3d& gravity) {
  params.gravity = gravity;
  return params;
}

SerialChainParams withFriction(SerialChainParams params, double smoothing) {
  for (std::size_t i = 0; i < params.joints.size(); ++i) {
    params.joints[i].viscous = 0.5 + 0.3 * static_cast<double>(i);
    params.joints[i].coulomb = 1.5 - 0.2 * static_cast<double>(i);
  }
  params.coulomb_smoothing = smoothing;
  return params;
}

const Vector3d kGravityDown(0.0, 0.0, -9.81);
const Vector3d kGravityTilted(1.3, -2.1, -9.5);

// ---------------------------------------------------------------------------------------------
// Random states and small helpers

struct State {
  VectorXd q, qd, qdd;
};

std::vector<State> randomStates(const SerialChainParams& params, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<State> states;
  const int n = params.jointCount();
  for (int k = 0; k < count; ++k) {
    State s{VectorXd(n), VectorXd(n), VectorXd(n)};
    for (int i = 0; i < n; ++i) {
      const bool revolute = params.joints[static_cast<std::size_t>(i)].type == JointType::Revolute;
      s.q[i] = (revolute ? pi : 0.4) * unit(rng);
      s.qd[i] = (revolute ? 2.0 : 0.5) * unit(rng);
      s.qdd[i] = (revolute ? 5.0 : 1.5) * unit(rng);
    }
    states.push_back(s);
  }
  return states;
}

VectorXd unitVector(int n, int i) { return VectorXd::Unit(n, i); }

VectorXd inverse(const SerialChainModel& model, SerialChainData& data, const State& s) {
  VectorXd tau(model.joints());
  inverseDynamics(model, data, s.q, s.qd, s.qdd, tau);
  return tau;
}

MatrixXd jacobianAt(const SerialChainModel& model, SerialChainData& data, const VectorXd& q) {
  MatrixXd jacobian(6, model.joints());
  toolJacobian(model, data, q, jacobian);
  return jacobian;
}

double maxAbs(const MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

// ---------------------------------------------------------------------------------------------
// The KDL reference (kdlChain, toKdl: support/serial_chain_kdl.hpp)

struct KdlDeviation {
  double tool_position = 0.0, tool_rotation = 0.0, jacobian = 0.0, torque = 0.0;
};

/// Worst deviation over the states between our model of `ours` and KDL's chain of `reference`.
KdlDeviation compareWithKdl(const SerialChainParams& ours, const SerialChainParams& reference,
                            const std::vector<State>& states) {
  const SerialChainModel model(ours);
  SerialChainData data(model);
  const KDL::Chain chain = kdlChain(reference);
  const SerialChainParams& params = reference;
  const Vector3d& g = params.gravity;
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainIdSolver_RNE rne(chain, KDL::Vector(g.x(), g.y(), g.z()));
  const KDL::Wrenches no_wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero());
  const unsigned n = chain.getNrOfJoints();
  KdlDeviation worst;
  for (const State& s : states) {
    KDL::Frame end;
    KDL::Jacobian kdl_jacobian(n);
    KDL::JntArray kdl_tau(n);
    EXPECT_EQ(fk.JntToCart(toKdl(s.q), end), 0);
    EXPECT_EQ(jac.JntToJac(toKdl(s.q), kdl_jacobian), 0);
    EXPECT_EQ(rne.CartToJnt(toKdl(s.q), toKdl(s.qd), toKdl(s.qdd), no_wrenches, kdl_tau), 0);
    const MatrixXd jacobian = jacobianAt(model, data, s.q);  // also sets the tool pose
    const Vector3d kdl_position(end.p.x(), end.p.y(), end.p.z());
    Matrix3d kdl_rotation;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) kdl_rotation(r, c) = end.M(r, c);
    }
    worst.tool_position = std::max(worst.tool_position, maxAbs(data.tool_position - kdl_position));
    worst.tool_rotation = std::max(worst.tool_rotation, maxAbs(data.tool_rotation - kdl_rotation));
    worst.jacobian = std::max(worst.jacobian, maxAbs(jacobian - kdl_jacobian.data));
    worst.torque = std::max(worst.torque, maxAbs(inverse(model, data, s) - kdl_tau.data));
  }
  return worst;
}

struct KdlCase {
  std::string name;
  SerialChainParams params;
};

void PrintTo(const KdlCase& test_case, std::ostream* out) { *out << test_case.name; }

class SerialChainAgainstKdl : public ::testing::TestWithParam<KdlCase> {};

TEST_P(SerialChainAgainstKdl, ToolPoseJacobianAndTorquesAgree) {
  const SerialChainParams& params = GetParam().params;
  const KdlDeviation worst = compareWithKdl(params, params, randomStates(params, 25, 7));
  std::cout << GetParam().name << ": max |ours - KDL| tool position " << worst.tool_position
            << " m, rotation " << worst.tool_rotation << ", Jacobian " << worst.jacobian
            << ", torque " << worst.torque << "\n";
  EXPECT_LT(worst.tool_position, 1e-10);
  EXPECT_LT(worst.tool_rotation, 1e-10);
  EXPECT_LT(worst.jacobian, 1e-10);
  EXPECT_LT(worst.torque, 1e-10);
}

std::vector<KdlCase> kdlCases() {
  std::vector<KdlCase> cases;
  const std::pair<std::string, Vector3d> gravities[] = {{"GravityDown", kGravityDown},
                                                        {"GravityTilted", kGravityTilted}};
  for (const auto& [label, g] : gravities) {
    cases.push_back({"PumaStandard" + label, withGravity(pumaExercised(), g)});
    cases.push_back(
        {"PumaModified" + label, withGravity(sameRobotInModifiedDh(pumaExercised()), g)});
    cases.push_back({"CarriagePprrStandard" + label, withGravity(carriagePprr(), g)});
    cases.push_back(
        {"CarriagePprrModified" + label, withGravity(sameRobotInModifiedDh(carriagePprr()), g)});
  }
  return cases;
}

std::string kdlCaseName(const ::testing::TestParamInfo<KdlCase>& test) { return test.param.name; }

INSTANTIATE_TEST_SUITE_P(Robots, SerialChainAgainstKdl, ::testing::ValuesIn(kdlCases()),
                         kdlCaseName);

// The KDL comparison alone cannot catch a misreading of the DH table shared by both chains.
TEST(SerialChainAgainstKdl, ReferenceChainIsNotTrivial) {
  const SerialChainParams params = pumaExercised();
  SerialChainParams displaced = params;
  displaced.joints[2].com.x() += 0.01;
  const KdlDeviation deviation = compareWithKdl(params, displaced, randomStates(params, 1, 3));
  EXPECT_GT(deviation.torque, 1e-4) << "a different robot must not agree with KDL";
  EXPECT_LT(deviation.tool_position, 1e-10) << "the mass change must not move the tool";
}

// ---------------------------------------------------------------------------------------------
// Closed forms that pin the DH reading independently of KDL

TEST(SerialChain, PlanarTwoLinkToolPositionIsTheClosedForm) {
  const double l1 = 0.7, l2 = 0.4, q1 = 0.6, q2 = -1.1;
  SerialChainParams standard;
  standard.joints = {joint(JointType::Revolute, l1, 0, 0, 0, 1, {0, 0, 0}, {}),
                     joint(JointType::Revolute, l2, 0, 0, 0, 1, {0, 0, 0}, {})};
  SerialChainParams modified = standard;
  modified.convention = Convention::Modified;
  modified.joints[0].a = 0.0;
  modified.joints[1].a = l1;
  modified.tool_position = Vector3d(l2, 0.0, 0.0);
  const Vector3d expected(l1 * std::cos(q1) + l2 * std::cos(q1 + q2),
                          l1 * std::sin(q1) + l2 * std::sin(q1 + q2), 0.0);
  for (const SerialChainParams& params : {standard, modified}) {
    const SerialChainModel model(params);
    SerialChainData data(model);
    forwardKinematics(model, data, Eigen::Vector2d(q1, q2));
    EXPECT_LT(maxAbs(data.tool_position - expected), 1e-15);
    EXPECT_NEAR(std::atan2(data.tool_rotation(1, 0), data.tool_rotation(0, 0)), q1 + q2, 1e-15);
  }
}

TEST(SerialChain, PendulumAndLiftTorquesAreTheClosedForms) {
  const double m = 2.0, l = 0.8, g = 9.81, q = 0.4, qd = 1.3, qdd = -0.7;
  SerialChainParams pendulum;  // point mass at the link end, swinging in the vertical x-y plane
  pendulum.gravity = Vector3d(0.0, -g, 0.0);
  pendulum.joints = {joint(JointType::Revolute, l, 0, 0, 0, m, {0, 0, 0}, {})};
  const SerialChainModel pendulum_model(pendulum);
  SerialChainData pendulum_data(pendulum_model);
  VectorXd tau(1);
  inverseDynamics(pendulum_model, pendulum_data, VectorXd::Constant(1, q),
                  VectorXd::Constant(1, qd), VectorXd::Constant(1, qdd), tau);
  EXPECT_NEAR(tau[0], m * l * l * qdd + m * g * l * std::cos(q), 1e-13);

  SerialChainParams lift;  // vertical prismatic axis
  lift.joints = {
      joint(JointType::Prismatic, 0.3, 0.5, 0.2, 0.7, m, {0.1, 0.2, 0.3}, {0.1, 0.1, 0.1})};
  const SerialChainModel lift_model(lift);
  SerialChainData lift_data(lift_model);
  inverseDynamics(lift_model, lift_data, VectorXd::Constant(1, q), VectorXd::Constant(1, qd),
                  VectorXd::Constant(1, qdd), tau);
  EXPECT_NEAR(tau[0], m * (qdd + g), 1e-13);
}

TEST(SerialChain, Puma560GravityLoadAtZeroIsThePublishedOne) {
  // Hand computation from the table (and the value the Robotics Toolbox reports for qz):
  // joint 2 holds 17.4 kg at 0.068 m, 4.8 kg at 0.4318 m and 1.25 kg at 0.4521 m.
  const SerialChainModel model(SerialChainParams::puma560());
  SerialChainData data(model);
  VectorXd g(6);
  gravityTorque(model, data, VectorXd::Zero(6), g);
  const double joint2 = 9.81 * (17.4 * 0.068 + 4.8 * 0.4318 + 1.25 * 0.4521);
  const double joint3 = 9.81 * 1.25 * 0.0203;
  EXPECT_NEAR(g[1], joint2, 1e-9);
  EXPECT_NEAR(g[1], 37.4837, 1e-3);
  EXPECT_NEAR(g[2], joint3, 1e-9);
  EXPECT_NEAR(g[0], 0.0, 1e-12);
  EXPECT_LT(g.tail<3>().cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SerialChain, ModifiedTableOfTheSameRobotGivesTheSameResults) {
  for (const SerialChainParams& standard : {pumaExercised(), carriagePprr()}) {
    const SerialChainModel model_std(standard);
    const SerialChainModel model_mod(sameRobotInModifiedDh(standard));
    SerialChainData data_std(model_std), data_mod(model_mod);
    for (const State& s : randomStates(standard, 20, 11)) {
      EXPECT_LT(maxAbs(jacobianAt(model_std, data_std, s.q) - jacobianAt(model_mod, data_mod, s.q)),
                1e-12);
      EXPECT_LT(maxAbs(data_std.tool_position - data_mod.tool_position), 1e-12);
      // The modified table's last frame lies before the last Tx(a_n) Rx(α_n) of the standard one.
      const Matrix3d last_twist =
          Eigen::AngleAxisd(standard.joints.back().alpha, Vector3d::UnitX()).toRotationMatrix();
      EXPECT_LT(maxAbs(data_std.tool_rotation - data_mod.tool_rotation * last_twist), 1e-12);
      EXPECT_LT(maxAbs(inverse(model_std, data_std, s) - inverse(model_mod, data_mod, s)), 1e-10);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Identities

Vector3d rotationLog(const Matrix3d& rotation) {
  const Eigen::AngleAxisd angle_axis(rotation);
  return angle_axis.angle() * angle_axis.axis();
}

TEST(SerialChain, JacobianMatchesCentralDifferencesOfTheToolPose) {
  const double h = 1e-6;
  for (const SerialChainParams& params : {pumaExercised(), sameRobotInModifiedDh(carriagePprr())}) {
    const SerialChainModel model(params);
    SerialChainData data(model);
    double worst = 0.0;
    for (const State& s : randomStates(params, 20, 5)) {
      const MatrixXd jacobian = jacobianAt(model, data, s.q);
      MatrixXd numeric(6, model.joints());
      for (int i = 0; i < model.joints(); ++i) {
        forwardKinematics(model, data, s.q + h * unitVector(model.joints(), i));
        const Vector3d position_plus = data.tool_position;
        const Matrix3d rotation_plus = data.tool_rotation;
        forwardKinematics(model, data, s.q - h * unitVector(model.joints(), i));
        numeric.col(i).head<3>() = (position_plus - data.tool_position) / (2 * h);
        numeric.col(i).tail<3>() =
            rotationLog(rotation_plus * data.tool_rotation.transpose()) / (2 * h);
      }
      worst = std::max(worst, maxAbs(jacobian - numeric));
    }
    std::cout << "max |J - finite differences| " << worst << "\n";
    EXPECT_LT(worst, 1e-7);
  }
}

TEST(SerialChain, ToolAccelerationBiasIsTheJacobianRateTimesVelocity) {
  const double h = 1e-6;
  for (const SerialChainParams& params : {pumaExercised(), carriagePprr()}) {
    const SerialChainModel model(params);
    SerialChainData data(model);
    for (const State& s : randomStates(params, 20, 6)) {
      const MatrixXd rate =
          (jacobianAt(model, data, s.q + h * s.qd) - jacobianAt(model, data, s.q - h * s.qd)) /
          (2 * h);
      const Eigen::Matrix<double, 6, 1> bias = toolAccelerationBias(model, data, s.q, s.qd);
      EXPECT_LT(maxAbs(bias - rate * s.qd), 1e-6);
    }
  }
}

TEST(SerialChain, MassMatrixIsSymmetricPositiveDefiniteAndTheUnitAccelerationTorques) {
  for (const SerialChainParams& params : {pumaExercised(), sameRobotInModifiedDh(carriagePprr())}) {
    const SerialChainModel model(params);
    SerialChainData data(model);
    const int n = model.joints();
    for (const State& s : randomStates(params, 20, 8)) {
      MatrixXd mass(n, n);
      massMatrix(model, data, s.q, mass);
      EXPECT_EQ(maxAbs(mass - mass.transpose()), 0.0);
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(mass).eigenvalues().minCoeff(), 0.0);
      VectorXd column(n);
      for (int i = 0; i < n; ++i) {
        inertialTorque(model, data, s.q, VectorXd::Zero(n), unitVector(n, i), column);
        EXPECT_LT(maxAbs(mass.col(i) - column), 1e-12 * (1.0 + maxAbs(mass)));
      }
    }
  }
}

TEST(SerialChain, InverseDynamicsIsInertialPlusGravityPlusFriction) {
  const SerialChainParams params = withFriction(pumaExercised(), 0.05);
  const SerialChainModel model(params);
  SerialChainData data(model);
  const int n = model.joints();
  for (const State& s : randomStates(params, 20, 9)) {
    VectorXd inertial(n), gravity(n), friction(n);
    inertialTorque(model, data, s.q, s.qd, s.qdd, inertial);
    gravityTorque(model, data, s.q, gravity);
    frictionTorque(model, s.qd, friction);
    EXPECT_LT(maxAbs(inverse(model, data, s) - (inertial + gravity + friction)), 1e-11);
    MatrixXd mass(n, n);
    massMatrix(model, data, s.q, mass);
    VectorXd coriolis(n);
    inertialTorque(model, data, s.q, s.qd, VectorXd::Zero(n), coriolis);
    EXPECT_LT(maxAbs(inertial - (mass * s.qdd + coriolis)), 1e-11);
  }
}

TEST(SerialChain, FrictionIsViscousPlusCoulombSign) {
  const VectorXd qd = (VectorXd(6) << 0.4, -0.3, 0.0, 2.0, -1e-4, 1e-3).finished();
  for (const double smoothing : {0.0, 0.01}) {
    const SerialChainParams params = withFriction(pumaExercised(), smoothing);
    const SerialChainModel model(params);
    SerialChainData data(model);
    VectorXd friction(6);
    frictionTorque(model, qd, friction);
    for (int i = 0; i < 6; ++i) {
      const SerialJointParams& row = params.joints[static_cast<std::size_t>(i)];
      const double sign = smoothing > 0.0 ? std::tanh(qd[i] / smoothing)
                                          : static_cast<double>((qd[i] > 0) - (qd[i] < 0));
      EXPECT_DOUBLE_EQ(friction[i], row.viscous * qd[i] + row.coulomb * sign) << "joint " << i;
    }
    // Inverse dynamics carries exactly this friction on top of the frictionless robot.
    const SerialChainModel frictionless(pumaExercised());
    SerialChainData frictionless_data(frictionless);
    const State s{VectorXd::Constant(6, 0.3), qd, VectorXd::Constant(6, -0.2)};
    EXPECT_LT(
        maxAbs(inverse(model, data, s) - inverse(frictionless, frictionless_data, s) - friction),
        1e-12);
  }
}

TEST(SerialChain, ForwardDynamicsInvertsInverseDynamics) {
  for (const double smoothing : {0.0, 0.5}) {  // 0.5: most states on tanh's curved part
    for (const SerialChainParams& robot :
         {pumaExercised(), sameRobotInModifiedDh(carriagePprr())}) {
      const SerialChainParams params = withGravity(withFriction(robot, smoothing), kGravityTilted);
      const SerialChainModel model(params);
      SerialChainData data(model);
      double worst = 0.0;
      for (const State& s : randomStates(params, 25, 10)) {
        const VectorXd tau = inverse(model, data, s);
        VectorXd qdd(model.joints());
        forwardDynamics(model, data, s.q, s.qd, tau, qdd);
        worst = std::max(worst, maxAbs(qdd - s.qdd) / (1.0 + maxAbs(s.qdd)));
      }
      std::cout << "coulomb_smoothing " << smoothing << ", " << robot.jointCount()
                << " joints: max relative |FD(ID(qdd)) - qdd| " << worst << "\n";
      EXPECT_LT(worst, 1e-9);
    }
  }
}

TEST(SerialChain, KineticEnergyIsHalfVelocityMassVelocity) {
  const SerialChainParams params = pumaExercised();
  const SerialChainModel model(params);
  SerialChainData data(model);
  for (const State& s : randomStates(params, 20, 12)) {
    MatrixXd mass(6, 6);
    massMatrix(model, data, s.q, mass);
    const double expected = 0.5 * s.qd.dot(mass * s.qd);
    EXPECT_NEAR(kineticEnergy(model, data, s.q, s.qd), expected, 1e-12 * (1.0 + expected));
  }
}

TEST(SerialChain, GravityTorqueIsTheGradientOfPotentialEnergy) {
  const double h = 1e-6;
  for (const SerialChainParams& robot : {pumaExercised(), carriagePprr()}) {
    const SerialChainParams params = withGravity(robot, kGravityTilted);
    const SerialChainModel model(params);
    SerialChainData data(model);
    const int n = model.joints();
    for (const State& s : randomStates(params, 20, 13)) {
      VectorXd gravity(n), numeric(n);
      gravityTorque(model, data, s.q, gravity);
      for (int i = 0; i < n; ++i) {
        numeric[i] = (potentialEnergy(model, data, s.q + h * unitVector(n, i)) -
                      potentialEnergy(model, data, s.q - h * unitVector(n, i))) /
                     (2 * h);
      }
      EXPECT_LT(maxAbs(gravity - numeric), 1e-6);
    }
  }
}

// d(T + V)/dt = q̇ᵀ(τ − f) along the motion forward dynamics produces.
TEST(SerialChain, EnergyRateIsThePowerOfTheNonConservativeTorques) {
  const double h = 1e-5;
  const SerialChainParams params = withGravity(withFriction(pumaExercised(), 0.05), kGravityTilted);
  const SerialChainModel model(params);
  SerialChainData data(model);
  const auto energy = [&](const VectorXd& q, const VectorXd& qd) {
    return kineticEnergy(model, data, q, qd) + potentialEnergy(model, data, q);
  };
  for (const State& s : randomStates(params, 20, 14)) {
    const VectorXd tau = inverse(model, data, s);  // keeps q̈ within the sampled range
    VectorXd qdd(6), friction(6);
    forwardDynamics(model, data, s.q, s.qd, tau, qdd);
    frictionTorque(model, s.qd, friction);
    const double rate =
        (energy(s.q + h * s.qd, s.qd + h * qdd) - energy(s.q - h * s.qd, s.qd - h * qdd)) / (2 * h);
    const double power = s.qd.dot(tau - friction);
    EXPECT_NEAR(rate, power, 1e-6 * (1.0 + std::abs(power)));
  }
}

// ---------------------------------------------------------------------------------------------
// Refusals

void expectRefused(const SerialChainParams& params, const std::string& field,
                   const std::string& got) {
  try {
    const SerialChainModel model(params);
    ADD_FAILURE() << "accepted invalid " << field;
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("serial chain: " + field + " must be"), std::string::npos) << message;
    EXPECT_NE(message.find("got " + got), std::string::npos) << message;
  }
}

TEST(SerialChain, RefusesInvalidParamsNamingTheField) {
  const SerialChainParams good = pumaExercised();
  EXPECT_NO_THROW(good.validate());
  SerialChainParams p = good;
  p.joints[2].mass = -1.0;
  expectRefused(p, "joints[2].mass", "-1");
  p = good;
  p.joints[1].inertia = {0.1, 0.1, 0.1, 0.5, 0.0, 0.0};
  expectRefused(p, "joints[1].inertia", "smallest eigenvalue -0.4");
  p = good;
  p.joints[0].a = std::nan("");
  expectRefused(p, "joints[0].a", "nan");
  p = good;
  p.joints[3].com.y() = std::numeric_limits<double>::infinity();
  expectRefused(p, "joints[3].com", "[0, inf, 0]");
  p = good;
  p.joints[5].viscous = -0.1;
  expectRefused(p, "joints[5].viscous", "-0.1");
  p = good;
  p.joints[4].coulomb = -2.0;
  expectRefused(p, "joints[4].coulomb", "-2");
  p = good;
  p.coulomb_smoothing = -1e-3;
  expectRefused(p, "coulomb_smoothing", "-0.001");
  p = good;
  p.gravity.x() = std::nan("");
  expectRefused(p, "gravity", "[nan, 0, -9.81]");
  p = good;
  p.joints.clear();
  expectRefused(p, "joints", "0");
}

TEST(SerialChain, RefusesWrongSizesAndForeignData) {
  const SerialChainModel model(pumaExercised());
  SerialChainData data(model);
  VectorXd tau(6);
  try {
    inverseDynamics(model, data, VectorXd::Zero(5), VectorXd::Zero(6), VectorXd::Zero(6), tau);
    ADD_FAILURE() << "accepted a short q";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "serial chain: q must have 6 entries, got 5");
  }
  MatrixXd jacobian(3, 6);
  try {
    toolJacobian(model, data, VectorXd::Zero(6), jacobian);
    ADD_FAILURE() << "accepted a 3 x 6 Jacobian";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "serial chain: jacobian must be 6 x 6, got 3 x 6");
  }
  const SerialChainModel other(carriagePprr());
  SerialChainData other_data(other);
  try {
    gravityTorque(model, other_data, VectorXd::Zero(6), tau);
    ADD_FAILURE() << "accepted data of another model";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "serial chain: data must be made for the model's 6 joints, got 4");
  }
}

TEST(SerialChain, ForwardDynamicsRefusesASingularMassMatrix) {
  SerialChainParams params = SerialChainParams::puma560();
  params.joints[5].mass = 0.0;  // the last joint then moves nothing
  params.joints[5].inertia = {};
  const SerialChainModel model(params);
  SerialChainData data(model);
  VectorXd qdd(6);
  EXPECT_THROW(
      forwardDynamics(model, data, VectorXd::Zero(6), VectorXd::Zero(6), VectorXd::Zero(6), qdd),
      std::runtime_error);
}

// ---------------------------------------------------------------------------------------------
// No allocation in the hot paths

long allocationsDuring(const std::function<void()>& work) {
#if FLEXPLAN_COUNTS_ALLOCATIONS
  g_allocations = 0;
  g_counting = true;
  work();
  g_counting = false;
  return g_allocations.load();
#else
  work();
  return -1;
#endif
}

TEST(SerialChain, AllocationCounterSeesHeapUse) {
  if (!FLEXPLAN_COUNTS_ALLOCATIONS) GTEST_SKIP() << "allocation counting needs glibc";
  VectorXd sink;
  EXPECT_GE(allocationsDuring([&] { sink = VectorXd::Ones(50); }), 1);
  std::vector<double>* boxed = nullptr;
  EXPECT_GE(allocationsDuring([&] { boxed = new std::vector<double>(10); }), 1);
  delete boxed;
}

TEST(SerialChain, EvaluationsDoNotAllocateOnceDataExists) {
  if (!FLEXPLAN_COUNTS_ALLOCATIONS) GTEST_SKIP() << "allocation counting needs glibc";
  const SerialChainParams params = withFriction(pumaExercised(), 0.05);
  const SerialChainModel model(params);
  const std::vector<State> states = randomStates(params, 100, 15);
  SerialChainData data(model);
  VectorXd tau(6), qdd(6);
  MatrixXd jacobian(6, 6), mass(6, 6);
  Eigen::Matrix<double, 6, 1> bias;
  double energy = 0.0;
  const long rnea_allocations = allocationsDuring([&] {
    for (const State& s : states) inverseDynamics(model, data, s.q, s.qd, s.qdd, tau);
  });
  EXPECT_EQ(rnea_allocations, 0);
  const long other_allocations = allocationsDuring([&] {
    for (const State& s : states) {
      forwardKinematics(model, data, s.q);
      toolJacobian(model, data, s.q, jacobian);
      bias = toolAccelerationBias(model, data, s.q, s.qd);
      inertialTorque(model, data, s.q, s.qd, s.qdd, tau);
      gravityTorque(model, data, s.q, tau);
      frictionTorque(model, s.qd, tau);
      massMatrix(model, data, s.q, mass);
      forwardDynamics(model, data, s.q, s.qd, tau, qdd);
      energy += kineticEnergy(model, data, s.q, s.qd) + potentialEnergy(model, data, s.q);
    }
  });
  EXPECT_EQ(other_allocations, 0);
  EXPECT_TRUE(std::isfinite(energy + bias.sum() + qdd.sum()));
}

}  // namespace
}  // namespace flexplan
