// flexplan.robot_kinds() and the model-inspection verbs on a loaded Problem (kinematics,
// dynamics, modes): what `flexplan kinematics | dynamics | modes` print, as Python values.
// Generic over robot kinds: everything comes from the registry (planning/robots/robot_registry.hpp),
// a kind without a verb is a ValueError naming the kinds that have it.
#include <pybind11/stl.h>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "planning/kinds/inspection.hpp"
#include "planning/kinds/inspection.hpp"
#include "planning/kinds/modes.hpp"
#include "planning/robots/robot_registry.hpp"

namespace flexplan::python {
namespace {

constexpr const char* kPoseFields[6] = {"x", "y", "z", "alpha", "beta", "gamma"};

/// The verbs `kind` has, in the order the command lists them.
std::vector<std::string> verbsOf(const RobotKind& kind) {
  std::vector<std::string> verbs;
  if (kind.capability<KinematicsCapability>()) verbs.emplace_back("kinematics");
  if (kind.capability<DynamicsCapability>()) verbs.emplace_back("dynamics");
  if (kind.capability<ModesCapability>()) verbs.emplace_back("modes");
  return verbs;
}

py::dict kindDict(const RobotKind& kind) {
  py::dict d;
  d["name"] = kind.name;
  d["summary"] = kind.summary;
  d["goals"] = py::cast(kind.rules.goals);
  d["objectives"] = py::cast(kind.rules.objectives);
  d["gradients"] = py::cast(kind.rules.gradients);
  d["trajectory_forms"] = py::cast(kind.rules.trajectory_forms);
  d["planar"] = kind.rules.planar;
  d["verbs"] = py::cast(verbsOf(kind));
  return d;
}

/// The problem's kind, when it has the verb; else ValueError naming the kinds that do (the
/// command's message).
const RobotKind& kindWith(const LoadedProblem& p, const char* verb,
                          const std::function<bool(const RobotKind&)>& has) {
  const RobotKind& kind = robotKind(p.spec.robot_type);
  if (!has(kind)) {
    throw py::value_error(std::string(verb) + ": not available for robot.type " + kind.name +
                          " (available for: " + robotKindsWith(has) + ")");
  }
  return kind;
}

template <class Capability>
const Capability& capabilityWith(const LoadedProblem& p, const char* verb) {
  const RobotKind& kind =
      kindWith(p, verb, [](const RobotKind& k) { return k.capability<Capability>() != nullptr; });
  return *kind.capability<Capability>();
}

int joints(const LoadedProblem& p) { return p.spec.robot->joints(); }

std::optional<Eigen::VectorXd> jointArg(const py::object& v, const LoadedProblem& p,
                                        const std::string& what) {
  if (v.is_none()) return std::nullopt;
  return vectorArg(v, joints(p), what, "joint");
}

/// None, a dict {x, y, z, alpha, beta, gamma} (missing fields 0, as a kinematics report's pose
/// reads back) or a sequence of 6 numbers.
std::optional<Pose6> poseArg(const py::object& v, const std::string& what) {
  if (v.is_none()) return std::nullopt;
  if (!py::isinstance<py::dict>(v)) {
    return Pose6(vectorArg(v, 6, what, "pose coordinate x, y, z, alpha, beta, gamma"));
  }
  Pose6 pose = Pose6::Zero();
  for (const auto& [k, value] : v.cast<py::dict>()) {
    const std::string key = py::str(k).cast<std::string>();
    int index = -1;
    for (int i = 0; i < 6; ++i) {
      if (key == kPoseFields[i]) index = i;
    }
    if (index < 0) {
      throw py::value_error(what + ": unknown field \"" + key +
                            "\" (expected x, y, z, alpha, beta, gamma)");
    }
    try {
      pose[index] = py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
    } catch (const py::error_already_set&) {
      throw py::value_error(what + "." + key + ": expected a number, got " +
                            py::repr(value).cast<std::string>());
    }
  }
  return pose;
}

py::dict poseDict(const Eigen::MatrixXd& m) {
  py::dict d;
  for (Eigen::Index i = 0; i < 6; ++i) d[kPoseFields[i]] = m(i);
  return d;
}

py::object itemValue(const ReportItem& item) {
  const Eigen::MatrixXd& m = item.value;
  switch (item.type) {
    case ReportItem::Type::Scalar:
      return py::float_(m(0, 0));
    case ReportItem::Type::Vector:
      return toNumpy(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(m.data(), m.size())));
    case ReportItem::Type::Matrix:
      return toNumpy(m);
    case ReportItem::Type::Pose:
      return poseDict(m);
  }
  return py::none();
}

/// {item name: value} in report order.
py::dict reportDict(const InspectionReport& report) {
  py::dict d;
  for (const ReportItem& item : report.items) d[py::str(item.name)] = itemValue(item);
  return d;
}

py::dict kinematicsAt(const LoadedProblem& p, const py::object& q, const py::object& pose) {
  const auto& inspection = capabilityWith<KinematicsCapability>(p, "kinematics");
  if (!q.is_none() && !pose.is_none())
    throw py::value_error("kinematics: give q (forward) or pose (inverse), not both");
  KinematicsQuery query;
  query.q = jointArg(q, p, "q");
  query.pose = poseArg(pose, "pose");
  if (!query.q && !query.pose) query.q = p.spec.start_q;  // the problem's start configuration
  InspectionReport report;
  {
    py::gil_scoped_release release;
    report = inspection.kinematics(p.spec, query);
  }
  return reportDict(report);
}

py::dict dynamicsAt(const LoadedProblem& p, const py::object& q, const py::object& qd,
                    const py::object& qdd, const py::object& pose, const py::object& velocity,
                    const py::object& acceleration) {
  const auto& inspection = capabilityWith<DynamicsCapability>(p, "dynamics");
  DynamicsQuery query;
  query.q = jointArg(q, p, "q");
  query.qd = jointArg(qd, p, "qd");
  query.qdd = jointArg(qdd, p, "qdd");
  query.pose = poseArg(pose, "pose");
  query.velocity = poseArg(velocity, "velocity");
  query.acceleration = poseArg(acceleration, "acceleration");
  InspectionReport report;
  {
    py::gil_scoped_release release;
    report = inspection.dynamics(p.spec, query);
  }
  return reportDict(report);
}

py::dict modesAt(const LoadedProblem& p, const py::object& q, const std::string& joints_condition) {
  const auto& modes = capabilityWith<ModesCapability>(p, "modes");
  if (joints_condition != "locked" && joints_condition != "free") {
    throw py::value_error("joints: expected \"locked\" or \"free\", got \"" + joints_condition +
                          "\"");
  }
  ModesQuery query;
  query.q = jointArg(q, p, "q").value_or(p.spec.start_q);
  query.free_joints = joints_condition == "free";
  std::vector<double> hz;
  {
    py::gil_scoped_release release;
    hz = modes.modes(p.spec, query);
  }
  py::dict d;
  d["q"] = toNumpy(query.q);
  d["joints"] = joints_condition;
  d["frequencies_hz"] =
      toNumpy(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(hz.data(), static_cast<Eigen::Index>(hz.size()))));
  return d;
}

}  // namespace

void bindInspect(py::module_& m) {
  m.def(
      "robot_kinds",
      [] {
        py::list out;
        for (const RobotKind& kind : robotKinds()) out.append(kindDict(kind));
        return out;
      },
      "The registered robot kinds (the values of robot.type), in registration order:\n"
      "[{name, summary, goals (goal forms: 'q', 'position', 'pose'), objectives (objective.type\n"
      "values, the default first), gradients (simulation.gradient values, the default first),\n"
      "trajectory_forms (trajectory.form values), planar (moves in the x-y plane), verbs (the inspection methods of a loaded Problem the\n"
      "kind has: 'kinematics', 'dynamics', 'modes')}].");

  using P = LoadedProblem;
  auto problem = py::reinterpret_borrow<py::class_<P, std::shared_ptr<P>>>(m.attr("Problem"));
  problem
      .def_property_readonly(
          "robot_type", [](const P& p) { return p.spec.robot_type; },
          "robot.type: the robot kind (an entry of flexplan.robot_kinds()).")
      .def("kinematics", &kinematicsAt, py::arg("q") = py::none(), py::arg("pose") = py::none(),
           "Forward kinematics at joint coordinates q (one per joint; default: start.q), or\n"
           "inverse kinematics of a pose (dict {x, y, z, alpha, beta, gamma}, missing fields 0,\n"
           "or 6 numbers; m, rad, R = Rz(alpha) Ry(beta) Rx(gamma)) where the kind has it.\n"
           "-> dict of the kind's report, as `flexplan kinematics --json`: every kind gives pose\n"
           "(a dict like the argument), rotation (3 x 3) and jacobian (6 x n: linear then angular\n"
           "velocity, base frame), plus its own items (q, jacobian_condition, mass_matrix, ...).\n"
           "Scalars are floats, vectors 1-D and matrices 2-D numpy arrays. ValueError for a\n"
           "kind without kinematics (naming the kinds with it) or a bad argument.")
      .def("dynamics", &dynamicsAt, py::arg("q") = py::none(), py::arg("qd") = py::none(),
           py::arg("qdd") = py::none(), py::arg("pose") = py::none(),
           py::arg("velocity") = py::none(), py::arg("acceleration") = py::none(),
           "Inverse dynamics of a joint motion (q, qd, qdd: one value per joint) or, for kinds\n"
           "driven in task space, of a pose motion (pose, velocity, acceleration: dicts or 6\n"
           "numbers each); which arguments a kind needs is its own (a ValueError says).\n"
           "-> dict as `flexplan dynamics --json`: tau and its parts inertial, gravity and\n"
           "friction (tau = inertial + gravity + friction), numpy arrays. ValueError for a kind\n"
           "without dynamics (naming the kinds with it) or a bad argument.")
      .def("modes", &modesAt, py::arg("q") = py::none(), py::arg("joints") = "locked",
           "Natural frequencies of the flexible model at joint coordinates q (default: start.q)\n"
           "with the joints 'locked' or 'free' -> dict {q, joints, frequencies_hz (ascending,\n"
           "Hz, numpy)}, as `flexplan modes --json`. ValueError for a kind without flexible\n"
           "modes (naming the kinds with them) or a bad argument.");
}

}  // namespace flexplan::python
