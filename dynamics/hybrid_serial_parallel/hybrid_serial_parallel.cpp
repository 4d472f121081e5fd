#include "dynamics/hybrid_serial_parallel/hybrid_serial_parallel.hpp"

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace flexplan {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d skew(const Vector3d& v) {
  Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// [I, −[r]×; 0, I]: a frame error (δP, δΩ) seen at a point displaced by r.
Matrix6d leverArm(const Vector3d& r) {
  Matrix6d m = Matrix6d::Identity();
  m.block<3, 3>(0, 3) = -skew(r);
  return m;
}

Matrix6d blockRotation(const Matrix3d& R) {
  Matrix6d m = Matrix6d::Zero();
  m.block<3, 3>(0, 0) = R;
  m.block<3, 3>(3, 3) = R;
  return m;
}

void requireVectorSize(const char* argument, Eigen::Index expected, Eigen::Index actual) {
  if (expected != actual) {
    throw std::invalid_argument(std::string("hybrid robot: ") + argument + " must have " +
                                std::to_string(expected) + " entries, got " +
                                std::to_string(actual));
  }
}

RigidPose compose(const RigidPose& outer, const RigidPose& inner) {
  return {outer.position + outer.rotation * inner.position, outer.rotation * inner.rotation};
}

RigidPose carriagePose(const SerialChainData& data) {
  return {data.tool_position, data.tool_rotation};
}

RigidPose toolInPlatform(const HybridParams& p) { return {p.tool_point, Matrix3d::Identity()}; }

/// Forward-kinematics options of every hexapod solve here: leg residual below 1e-13 m.
const GoughStewartFkOptions kGoughStewartFk{50, 1e-13};

struct PlatformSolve {
  RigidPose pose;
  bool converged = false;
};

/// The platform pose (carriage frame) with leg lengths `legs`, Newton from `guess`.
PlatformSolve solvePlatform(const GoughStewartModel& hexapod, GoughStewartData& data,
                            const Vector6d& legs, const RigidPose& guess) {
  const GoughStewartFkResult fk = forwardKinematics(
      hexapod, data, legs, goughStewartPoseCoordinates(guess.position, guess.rotation), kGoughStewartFk);
  return {{fk.pose.head<3>(), goughStewartRotation(fk.pose)}, fk.status == GoughStewartFkStatus::Converged};
}

/// J₁⁻¹ at the platform pose (data.hexapod left there).
Matrix6d forwardJacobianAt(const HybridModel& model, HybridData& data, const RigidPose& platform) {
  evaluateKinematics(model.hexapod(), data.hexapod, platform.position, platform.rotation);
  Matrix6d J;
  if (!forwardJacobian(data.hexapod, J))
    throw std::runtime_error("hybrid robot: J1 is singular at this pose");
  return J;
}

void requireDistinct(const GoughStewartParams& hexapod, const char* point) {
  const auto at = [&](int j) -> const Vector3d& {
    const GoughStewartLegParams& leg = hexapod.legs[static_cast<std::size_t>(j)];
    return point[0] == 'b' ? leg.base_point : leg.platform_point;
  };
  for (int i = 0; i < kGoughStewartLegs; ++i) {
    for (int j = 0; j < i; ++j) {
      if ((at(i) - at(j)).norm() < 1e-9) {
        throw std::invalid_argument("hexapod.legs[" + std::to_string(i) + "]." + point +
                                    ": coincides with legs[" + std::to_string(j) + "]." + point);
      }
    }
  }
}

}  // namespace

void HybridParams::validate() const {
  try {
    carriage.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("carriage: ") + e.what());
  }
  try {
    hexapod.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("hexapod: ") + e.what());
  }
  requireDistinct(hexapod, "base_point");
  requireDistinct(hexapod, "platform_point");
  if (!tool_point.allFinite()) throw std::invalid_argument("tool_point: must be finite");
  if (!hexapod_home.position.allFinite() || !hexapod_home.rotation.allFinite()) {
    throw std::invalid_argument("hexapod_home: must be finite");
  }
}

HybridParams HybridParams::iwr() {
  using Type = SerialJointParams::Type;
  constexpr double half_pi = std::numbers::pi / 2.0;
  constexpr double deg = std::numbers::pi / 180.0;
  HybridParams p;
  p.carriage.joints = {
      {.type = Type::Prismatic, .a = 0.9, .alpha = half_pi, .d = 0.0, .theta = 0.0},
      {.type = Type::Prismatic, .a = 0.0, .alpha = half_pi, .d = 0.0, .theta = half_pi},
      {.type = Type::Revolute, .a = 0.22, .alpha = half_pi, .d = 0.0, .theta = 0.0},
      {.type = Type::Revolute, .a = 0.5, .alpha = half_pi, .d = 0.0, .theta = 0.0},
  };
  const std::array<double, 6> base_deg{-15, 15, 105, 135, 225, 255};
  const std::array<double, 6> platform_deg{-45, 45, 75, 165, 195, 285};
  std::array<Vector3d, 6> base, platform;
  for (std::size_t i = 0; i < 6; ++i) {
    const double phi = base_deg[i] * deg, psi = platform_deg[i] * deg;
    base[i] = 0.28 * Vector3d(std::cos(phi), std::sin(phi), 0.0);
    platform[i] = 0.15 * Vector3d(std::cos(psi), std::sin(psi), 0.0);
  }
  setGoughStewartJoints(p.hexapod, base, platform);
  p.hexapod_home.position = Vector3d(0.0, 0.0, 0.5);
  return p;
}

void setGoughStewartJoints(GoughStewartParams& hexapod, const std::array<Vector3d, 6>& base,
                      const std::array<Vector3d, 6>& platform) {
  for (std::size_t i = 0; i < 6; ++i) {
    GoughStewartLegParams& leg = hexapod.legs[i];
    leg.base_point = base[i];
    leg.platform_point = platform[i];
    leg.frame_angle = std::atan2(base[i].y(), base[i].x());
  }
}

HybridModel::HybridModel(HybridParams params)
    : params_((params.validate(), std::move(params))),
      carriage_(params_.carriage),
      hexapod_(params_.hexapod) {}

HybridData::HybridData(const HybridModel& model)
    : carriage(model.carriage()),
      hexapod(model.hexapod()),
      carriage_jacobian(6, model.carriageJoints()) {}

Vector6d hybridLegLengths(const HybridModel& model, HybridData& data, const RigidPose& platform) {
  evaluateKinematics(model.hexapod(), data.hexapod, platform.position, platform.rotation);
  Vector6d l;
  for (int j = 0; j < kGoughStewartLegs; ++j) l(j) = data.hexapod.legs[static_cast<std::size_t>(j)].q(2);
  return l;
}

HybridErrors HybridErrors::zero(const HybridModel& model) {
  HybridErrors e;
  e.dh = Eigen::VectorXd::Zero(model.dhErrors());
  return e;
}

HybridPoses hybridPoses(const HybridModel& model, HybridData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& carriage_q,
                        const RigidPose& platform) {
  forwardKinematics(model.carriage(), data.carriage, carriage_q);
  HybridPoses out;
  out.carriage = carriagePose(data.carriage);
  out.platform = platform;
  out.tool = compose(out.carriage, compose(platform, toolInPlatform(model.params())));
  return out;
}

HybridPoses hybridForwardKinematics(const HybridModel& model, HybridData& data,
                                    const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const RigidPose& platform_guess) {
  requireVectorSize("q", model.joints(), q.size());
  const int n = model.carriageJoints();
  const Vector6d legs = q.segment<6>(n);
  const PlatformSolve fk = solvePlatform(model.hexapod(), data.hexapod, legs, platform_guess);
  HybridPoses out = hybridPoses(model, data, q.head(n), fk.pose);
  out.converged = fk.converged;
  return out;
}

RigidPose hybridPlatformPose(const HybridModel& model, HybridData& data,
                             const Eigen::Ref<const Eigen::VectorXd>& carriage_q,
                             const RigidPose& tool) {
  requireVectorSize("carriage_q", model.carriageJoints(), carriage_q.size());
  forwardKinematics(model.carriage(), data.carriage, carriage_q);
  const RigidPose carriage = carriagePose(data.carriage);
  // Tool in the carriage frame, then back from the tool point to the platform origin.
  const Matrix3d R_H = carriage.rotation.transpose() * tool.rotation;
  const Vector3d tool_in_carriage =
      carriage.rotation.transpose() * (tool.position - carriage.position);
  return {tool_in_carriage - R_H * model.params().tool_point, R_H};
}

void hybridErrorMaps(const HybridModel& model, HybridData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& carriage_q, const RigidPose& platform,
                     HybridErrorMaps& maps) {
  requireVectorSize("carriage_q", model.carriageJoints(), carriage_q.size());
  if (maps.G.rows() != 6 || maps.G.cols() != model.dhErrors()) maps.G.resize(6, model.dhErrors());
  identificationJacobian(model.carriage(), data.carriage, carriage_q, maps.G);
  const RigidPose carriage = carriagePose(data.carriage);
  const RigidPose tool = compose(carriage, compose(platform, toolInPlatform(model.params())));
  maps.J1_inverse = forwardJacobianAt(model, data, platform);
  jointPositionJacobian(data.hexapod, maps.J2);
  maps.J_C = leverArm(tool.position - carriage.position);
  maps.to_base =
      blockRotation(carriage.rotation) * leverArm(platform.rotation * model.params().tool_point);
  maps.J_L = maps.to_base * maps.J1_inverse;
  maps.J_P = -maps.J_L * maps.J2;
}

void hybridToolJacobian(const HybridModel& model, HybridData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& carriage_q,
                        const RigidPose& platform, Eigen::Ref<Eigen::MatrixXd> jacobian) {
  const int n = model.carriageJoints();
  if (jacobian.rows() != 6 || jacobian.cols() != model.joints()) {
    throw std::invalid_argument(
        "hybrid robot: jacobian must be 6 x " + std::to_string(model.joints()) + ", got " +
        std::to_string(jacobian.rows()) + " x " + std::to_string(jacobian.cols()));
  }
  const HybridPoses poses = hybridPoses(model, data, carriage_q, platform);
  toolJacobian(model.carriage(), data.carriage, carriage_q, data.carriage_jacobian);
  const Matrix6d J1_inverse = forwardJacobianAt(model, data, platform);
  jacobian.leftCols(n) =
      leverArm(poses.tool.position - poses.carriage.position) * data.carriage_jacobian;
  jacobian.rightCols<6>() = blockRotation(poses.carriage.rotation) *
                            leverArm(platform.rotation * model.params().tool_point) * J1_inverse;
}

HybridPoseErrors firstOrderErrors(const HybridErrorMaps& maps, const HybridErrors& errors) {
  HybridPoseErrors out;
  out.carriage = maps.G * errors.dh;
  out.carriage_at_tool = maps.J_C * out.carriage;
  out.hexapod = maps.J_L * errors.legs + maps.J_P * errors.joints;
  out.tool = out.carriage_at_tool + out.hexapod;
  return out;
}

HybridPoseErrors exactErrors(const HybridModel& model,
                             const Eigen::Ref<const Eigen::VectorXd>& carriage_q,
                             const RigidPose& platform, const HybridErrors& errors) {
  const HybridParams& p = model.params();
  HybridData nominal_data(model);
  const HybridPoses nominal = hybridPoses(model, nominal_data, carriage_q, platform);

  const SerialChainModel real_chain(perturbedChain(p.carriage, errors.dh));
  SerialChainData real_data(real_chain);
  forwardKinematics(real_chain, real_data, carriage_q);
  const RigidPose real_carriage = carriagePose(real_data);

  const Vector6d legs = hybridLegLengths(model, nominal_data, platform) + errors.legs;
  const GoughStewartModel real_hexapod(withJointErrors(p.hexapod, errors.joints));
  GoughStewartData real_hexapod_data(real_hexapod);
  const PlatformSolve fk = solvePlatform(real_hexapod, real_hexapod_data, legs, platform);
  if (!fk.converged) {
    throw std::runtime_error("hybrid robot: perturbed hexapod forward kinematics did not converge");
  }
  const RigidPose tool_in_platform = toolInPlatform(p);
  const RigidPose nominal_tool_in_carriage = compose(platform, tool_in_platform);
  const RigidPose real_tool_in_carriage = compose(fk.pose, tool_in_platform);

  HybridPoseErrors out;
  out.carriage = poseDifference(nominal.carriage.position, nominal.carriage.rotation,
                                real_carriage.position, real_carriage.rotation);
  out.hexapod = blockRotation(nominal.carriage.rotation) *
                poseDifference(nominal_tool_in_carriage.position, nominal_tool_in_carriage.rotation,
                               real_tool_in_carriage.position, real_tool_in_carriage.rotation);
  const RigidPose carriage_only = compose(real_carriage, nominal_tool_in_carriage);
  out.carriage_at_tool = poseDifference(nominal.tool.position, nominal.tool.rotation,
                                        carriage_only.position, carriage_only.rotation);
  const RigidPose real_tool = compose(real_carriage, real_tool_in_carriage);
  out.tool = poseDifference(nominal.tool.position, nominal.tool.rotation, real_tool.position,
                            real_tool.rotation);
  return out;
}

HybridCovariance propagateCovariance(const HybridErrorMaps& maps, const HybridErrors& std_devs) {
  HybridCovariance out;
  // Σ = Σ_k σ_k² c_k c_kᵀ over the columns c_k of each map: fixed-size sums, no temporaries.
  out.carriage.setZero();
  for (Eigen::Index k = 0; k < maps.G.cols(); ++k) {
    const Vector6d c = maps.G.col(k);
    out.carriage.noalias() += (std_devs.dh(k) * std_devs.dh(k)) * c * c.transpose();
  }
  out.carriage_at_tool.noalias() = maps.J_C * out.carriage * maps.J_C.transpose();
  out.hexapod.setZero();
  for (int k = 0; k < 6; ++k) {
    const Vector6d c = maps.J_L.col(k);
    out.hexapod.noalias() += (std_devs.legs(k) * std_devs.legs(k)) * c * c.transpose();
  }
  for (int k = 0; k < kGoughStewartJointCoordinates; ++k) {
    const Vector6d c = maps.J_P.col(k);
    out.hexapod.noalias() += (std_devs.joints(k) * std_devs.joints(k)) * c * c.transpose();
  }
  out.tool = out.carriage_at_tool + out.hexapod;
  return out;
}

}  // namespace flexplan
