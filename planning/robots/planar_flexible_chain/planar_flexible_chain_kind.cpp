#include "planning/kinds/inspection.hpp"
#include "planning/kinds/baselines.hpp"
#include "planning/kinds/modes.hpp"
#include "planning/kinds/robustness.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_kind.hpp"

#include <algorithm>
#include <climits>
#include <stdexcept>

#include "dynamics/flexible_chain/flexible_chain.hpp"
#include "dynamics/flexible_chain/flexible_chain_derivatives.hpp"
#include "planning/spec/schema.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_baselines.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_problem.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_sections.hpp"
#include "planning/robots/planar_flexible_chain/planar_redundancy.hpp"
#include "planning/trajectory/pose.hpp"

namespace flexplan {
namespace {

using namespace schema;

const MapSchema kDamping{{{"alpha"}, {"beta"}}};
const MapSchema kJoint{{{"hub_inertia", true}}};
// Either {in_plane, out_of_plane} or {area, second_moment}; parseSection enforces the pairing.
const MapSchema kSection{{{"in_plane"}, {"out_of_plane"}, {"area"}, {"second_moment"}}};
const MapSchema kLink{{{"length", true},
                       {"elements"},
                       {"youngs_modulus", true},
                       {"shear_modulus"},
                       {"density", true},
                       {"section", true, Shape::Map, &kSection},
                       {"tip_mass"},
                       {"tip_inertia"}}};
const MapSchema kPayload{{{"mass"}, {"inertia"}}};
const MapSchema kFlexibleChain{{{"type", true},
                                {"gravity"},
                                {"model"},
                                {"modes_per_link"},
                                {"damping", false, Shape::Map, &kDamping},
                                {"joints", true, Shape::MapList, &kJoint},
                                {"links", true, Shape::MapList, &kLink},
                                {"payload", false, Shape::Map, &kPayload}}};

void parseSection(const MapReader& r, FlexibleLinkParams& link) {
  const bool rectangle = r.has("in_plane") || r.has("out_of_plane");
  const bool explicit_values = r.has("area") || r.has("second_moment");
  if (rectangle == explicit_values) {
    r.at().fail(std::string(rectangle ? "mixes the two forms: " : "expected ") +
                "either {in_plane, out_of_plane} (a rectangle, m) or {area, second_moment}");
  }
  if (rectangle) {
    link.setRectangle(number(r.required("in_plane"), Bound::Positive),
                      number(r.required("out_of_plane"), Bound::Positive));
  } else {
    link.area = number(r.required("area"), Bound::Positive);
    link.second_moment = number(r.required("second_moment"), Bound::Positive);
  }
}

FlexibleLinkParams parseLink(const MapReader& r) {
  FlexibleLinkParams link;
  link.length = number(r.required("length"), Bound::Positive);
  // Only the lower bound here, so the message reads ">= 1"; validate() has the upper one.
  if (auto v = r.optional("elements")) {
    link.elements = static_cast<int>(std::min<long>(integer(*v, 1), INT_MAX));
  }
  link.youngs_modulus = number(r.required("youngs_modulus"), Bound::Positive);
  if (auto v = r.optional("shear_modulus")) link.shear_modulus = number(*v, Bound::NonNegative);
  link.density = number(r.required("density"), Bound::Positive);
  parseSection(*r.map("section"), link);
  if (auto v = r.optional("tip_mass")) link.tip_mass = number(*v, Bound::NonNegative);
  if (auto v = r.optional("tip_inertia")) link.tip_inertia = number(*v, Bound::NonNegative);
  return link;
}

// robot.model and robot.modes_per_link: 1 <= k <= the elastic coordinates of every link.
void parseElasticModel(const MapReader& r, FlexibleChainParams& chain) {
  if (auto v = r.optional("model")) {
    chain.model = choice(*v, {"finite_element", "modal"}) == "modal" ? ElasticModel::Modal
                                                                     : ElasticModel::FiniteElement;
  }
  auto k = r.optional("modes_per_link");
  if (!k) return;
  if (chain.model != ElasticModel::Modal) k->fail("only allowed with model: modal");
  int dofs = INT_MAX;
  for (const auto& link : chain.links) dofs = std::min(dofs, 2 * link.elements);
  chain.modes_per_link = static_cast<int>(integer(*k, 1, dofs));
}

std::shared_ptr<const RobotSpec> parseFlexibleChain(const MapReader& r) {
  auto robot = std::make_shared<FlexibleChainRobotSpec>();
  FlexibleChainParams& chain = robot->params;
  if (auto v = r.optional("gravity")) chain.gravity = vector2(*v);
  if (auto d = r.map("damping")) {
    if (auto v = d->optional("alpha")) chain.damping_alpha = number(*v, Bound::NonNegative);
    if (auto v = d->optional("beta")) chain.damping_beta = number(*v, Bound::NonNegative);
  }
  for (const MapReader& link : r.list("links")) chain.links.push_back(parseLink(link));
  if (chain.links.empty()) r.required("links").fail("expected at least 1 link, got 0");
  const std::vector<MapReader> joints = r.list("joints");
  requireSize(r.required("joints"), chain.links.size(), joints.size(), "one per link");
  for (const MapReader& joint : joints) {
    chain.hub_inertia.push_back(number(joint.required("hub_inertia"), Bound::NonNegative));
  }
  if (auto p = r.map("payload")) {
    if (auto v = p->optional("mass")) chain.payload_mass = number(*v, Bound::NonNegative);
    if (auto v = p->optional("inertia")) chain.payload_inertia = number(*v, Bound::NonNegative);
  }
  parseElasticModel(r, chain);
  try {
    chain.validate();
  } catch (const std::invalid_argument& e) {
    failValidation(r.at(), e.what(), "flexible chain: ");
  }
  return robot;
}

void validatePlanarFlexibleChainProblem(const ProblemSpec& spec) {
  if (spec.goal.kind == GoalSpec::Kind::Cartesian && spec.goal.position.z() != 0.0) {
    throw std::invalid_argument(
        "goal.position: the arm moves in the x-y plane; expected [x, y] (z = 0)");
  }
  if (spec.goal.kind == GoalSpec::Kind::Cartesian) {
    double reach = 0.0;
    for (const auto& link :
         robotSpecAs<FlexibleChainRobotSpec>(spec, "planar_flexible_chain").params.links)
      reach += link.length;
    const double distance = spec.goal.position.head<2>().norm();
    if (distance > reach) {
      throw std::invalid_argument("goal.position: out of reach: " + std::to_string(distance) +
                                  " m from the base, the arm reaches at most " +
                                  std::to_string(reach) + " m (the sum of its link lengths)");
    }
  }
}

std::vector<std::string> armColumns(const ProblemSpec& spec) {
  const int n = spec.robot->joints();
  std::vector<std::string> columns{"t"};
  for (const char* prefix : {"q", "qd", "qdd", "tau"}) {
    for (int j = 0; j < n; ++j) columns.push_back(prefix + std::to_string(j + 1));
  }
  for (const char* c : {"tip_dx", "tip_dy", "tip_deflection"}) columns.push_back(c);
  return columns;
}

/// Pose of the rigid endpoint: (x, y, 0, Σq, 0, 0), and its 6 x n Jacobian.
Pose6 endpointPose(const FlexibleChainModel& model, const Eigen::VectorXd& q) {
  const Eigen::Vector2d p = rigidEndpointPosition(model, q);
  Pose6 pose;
  pose << p.x(), p.y(), 0.0, q.sum(), 0.0, 0.0;
  return pose;
}

Eigen::MatrixXd endpointJacobian6(const FlexibleChainModel& model, const Eigen::VectorXd& q) {
  Eigen::Matrix2Xd J2(2, q.size());
  rigidEndpointJacobian(model, q, J2);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, q.size());
  J.topRows<2>() = J2;
  J.row(5).setOnes();  // ω_z = Σ q̇ in the plane
  return J;
}

/// M_qq at (q, Φ = 0): the joint-space inertia of the undeformed arm (n x n).
Eigen::MatrixXd rigidMassMatrix(const FlexibleChainModel& model, const Eigen::VectorXd& q) {
  FlexibleChainData data(model);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(model.nz());
  z.head(model.nq()) = q;
  computeDynamicsTerms(model, data, z, Eigen::VectorXd::Zero(model.nz()));
  return data.M.topLeftCorner(model.nq(), model.nq());
}

InspectionReport armKinematics(const ProblemSpec& spec, const KinematicsQuery& query) {
  const FlexibleChainModel model(flexibleChainParams(spec));
  Eigen::VectorXd q;
  InspectionReport report;
  if (query.pose) {
    Eigen::VectorXd lengths(model.nq());
    for (int i = 0; i < model.nq(); ++i)
      lengths[i] = model.params().links[static_cast<std::size_t>(i)].length;
    const PlanarRedundantArm arm(lengths);
    const Pose6& pose = *query.pose;
    const PlanarIkResult ik = arm.inverse(pose[0], pose[1], pose[3], ElbowBranch::Up);
    if (!ik.reachable) {
      throw std::invalid_argument("--pose: not reachable by the rigid arm (wrist margin " +
                                  formatNumber(ik.margin) + " m)");
    }
    q = ik.q;
    report.scalar("reach_margin", ik.margin, "m");
  } else {
    q = *query.q;
  }
  report.vector("q", q, "rad");
  const Eigen::MatrixXd J = endpointJacobian6(model, q);
  const Pose6 pose = endpointPose(model, q);
  addPoseAndJacobian(report, pose, rotationFromZYX(pose.tail<3>()), J);
  // The planar task (x, y, heading) is what the arm can move.
  const Eigen::MatrixXd planar =
      (Eigen::MatrixXd(3, q.size()) << J.row(0), J.row(1), J.row(5)).finished();
  report.scalar("jacobian_condition", conditionNumber(planar));
  report.matrix("mass_matrix", rigidMassMatrix(model, q));
  return report;
}

InspectionReport armDynamics(const ProblemSpec& spec, const DynamicsQuery& query) {
  if (!query.q || !query.qd || !query.qdd) {
    throw std::invalid_argument(
        "dynamics: planar_flexible_chain needs the joint motion q, qd and qdd (--q, --qd, --qdd)");
  }
  const FlexibleChainModel model(flexibleChainParams(spec));
  FlexibleChainData data(model);
  const Eigen::VectorXd zero_f = Eigen::VectorXd::Zero(model.nf());
  const Eigen::VectorXd zero_q = Eigen::VectorXd::Zero(model.nq());
  Eigen::VectorXd phidd(model.nf()), tau(model.nq()), gravity(model.nq());
  // The rigid motion with the links undeformed (Φ = Φ̇ = 0): τ includes the elastic reaction
  // M_qf Φ̈ of the accelerations the motion excites at that instant.
  prescribedMotion(model, data, *query.q, *query.qd, *query.qdd, zero_f, zero_f, phidd, tau);
  Eigen::VectorXd phidd_static(model.nf());
  prescribedMotion(model, data, *query.q, zero_q, zero_q, zero_f, zero_f, phidd_static, gravity);
  InspectionReport report;
  report.vector("tau", tau, "N m");
  report.vector("inertial", tau - gravity, "N m");
  report.vector("gravity", gravity, "N m");
  report.vector("friction", Eigen::VectorXd::Zero(model.nq()), "N m");
  report.vector("elastic_acceleration", phidd);
  return report;
}

std::vector<double> armModes(const ProblemSpec& spec, const ModesQuery& query) {
  const FlexibleChainModel model(flexibleChainParams(spec));
  return naturalFrequencies(model, query.q,
                            query.free_joints ? JointCondition::Free : JointCondition::Locked);
}

}  // namespace

const FlexibleChainParams& flexibleChainParams(const ProblemSpec& spec) {
  return robotSpecAs<FlexibleChainRobotSpec>(spec, "planar_flexible_chain").params;
}

RobotKind planarFlexibleChainKind() {
  RobotKind kind;
  kind.name = "planar_flexible_chain";
  kind.summary =
      "planar redundant arm of Euler-Bernoulli finite-element links (rotor-beam coupling)";
  kind.schema = &kFlexibleChain;
  kind.parse = &parseFlexibleChain;
  kind.rules.goals = {"q", "position"};
  kind.rules.objectives = {"peak_tip_deflection", "residual_vibration", "rms_tip_deflection",
                           "energy", "duration"};
  kind.rules.gradients = {"sensitivity", "finite_difference"};
  kind.rules.trajectory_forms = {"quartic_quintic", "bspline"};
  kind.sections = planarFlexibleChainSectionTables();
  kind.parseSections = [objectives = kind.rules.objectives](const SectionReaders& readers, ProblemSpec& spec) {
    parsePlanarFlexibleChainSections(readers, objectives, spec);
  };
  kind.rules.planar = true;
  kind.validate = &validatePlanarFlexibleChainProblem;
  kind.makeProblem = [](const ProblemSpec& spec,
                        const Formulation& formulation) -> std::unique_ptr<PlanningProblem> {
    return std::make_unique<PlanarFlexibleChainProblem>(spec, formulation);
  };
  kind.gradientCheckOverrides = [](const ProblemSpec& spec) {
    // One element per link and BDF5 (whatever the file's method) at tight tolerances: central
    // differences then resolve every entry, in seconds rather than minutes (Adams orders >= 3
    // would crawl on the undamped modes). The sensitivities join the error test, so that they
    // are as accurate as the differenced states (off, a duration's derivative is 5e-5 out).
    std::vector<std::string> sets{"simulation.rtol=1e-10", "simulation.atol=1e-12",
                                  "simulation.method=bdf", "simulation.max_order=5",
                                  "simulation.sensitivity.error_control=true"};
    for (int i = 0; i < spec.robot->joints(); ++i)
      sets.push_back("robot.links[" + std::to_string(i) + "].elements=1");
    // One element has 2 elastic coordinates: at most 2 modes.
    const FlexibleChainParams& chain = flexibleChainParams(spec);
    if (chain.model == ElasticModel::Modal && chain.modes_per_link > 2)
      sets.push_back("robot.modes_per_link=2");
    return sets;
  };
  kind.recordColumns = &armColumns;
  kind.provide(KinematicsCapability{&armKinematics});
  kind.provide(DynamicsCapability{&armDynamics});
  kind.provide(ModesCapability{&armModes});
  kind.provide(BaselinesCapability{&armBaselines});
  kind.provide(RobustnessCapability{&armRobustness});
  return kind;
}

}  // namespace flexplan
