#include "apps/inspect_command.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "apps/cli_checks.hpp"
#include "planning/kinds/inspection.hpp"
#include "planning/robots/robot_registry.hpp"

namespace flexplan::cli {
namespace {

using json = nlohmann::ordered_json;

CLI::Option* addVector(CLI::App* cmd, const std::string& name, std::vector<double>& values, const std::string& help) {
  return addNumberList(cmd, name, values, help);
}

void addProblem(CLI::App* cmd, ProblemOptions& o) {
  cmd->add_option("PROBLEM", o.problem, "problem file, or a name from the problems path")->required();
  cmd->add_option("--set", o.sets, "override a value of the problem file: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
}

std::optional<Eigen::VectorXd> jointArgument(const std::vector<double>& v, int n, const char* name) {
  if (v.empty()) return std::nullopt;
  if (v.size() != static_cast<std::size_t>(n)) {
    throw UsageError(fmt::format("{}: expected {} values (one per joint), got {}", name, n, v.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

// 6 values, or as many as the kind's short pose form (ProblemRules::short_pose, the rest 0).
std::optional<Pose6> poseArgument(const std::vector<double>& v, const RobotKind& kind, const char* name) {
  if (v.empty()) return std::nullopt;
  const std::vector<int>& indices = kind.rules.short_pose;
  if (!indices.empty() && v.size() == indices.size()) {
    Pose6 pose = Pose6::Zero();
    for (std::size_t i = 0; i < indices.size(); ++i) pose[indices[i]] = v[i];
    return pose;
  }
  if (v.size() != 6) {
    const std::string short_form =
        indices.empty() ? "" : fmt::format(" (or {} for robot.type {})", indices.size(), kind.name);
    throw UsageError(fmt::format("{}: expected 6 values x,y,z,alpha,beta,gamma{}, got {}", name, short_form, v.size()));
  }
  return Pose6(Eigen::Map<const Pose6>(v.data()));
}

json itemJson(const ReportItem& item) {
  const Eigen::MatrixXd& m = item.value;
  switch (item.type) {
    case ReportItem::Type::Scalar:
      return std::isfinite(m(0, 0)) ? json(m(0, 0)) : json(nullptr);
    case ReportItem::Type::Pose:
      return {{"x", m(0)}, {"y", m(1)}, {"z", m(2)}, {"alpha", m(3)}, {"beta", m(4)}, {"gamma", m(5)}};
    case ReportItem::Type::Vector: {
      json out = json::array();
      for (Eigen::Index i = 0; i < m.size(); ++i) out.push_back(m(i));
      return out;
    }
    case ReportItem::Type::Matrix: {
      json rows = json::array();
      for (Eigen::Index r = 0; r < m.rows(); ++r) {
        json row = json::array();
        for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
        rows.push_back(row);
      }
      return rows;
    }
  }
  return nullptr;
}

void printText(const ProblemSpec& spec, const char* verb, const InspectionReport& report) {
  fmt::print("{} ({}): {}\n", spec.name, spec.robot_type, verb);
  for (const ReportItem& item : report.items) {
    const std::string unit = item.unit.empty() ? "" : " [" + item.unit + "]";
    const Eigen::MatrixXd& m = item.value;
    if (item.type == ReportItem::Type::Matrix) {
      fmt::print("  {}{} ({} x {}):\n", item.name, unit, m.rows(), m.cols());
      for (Eigen::Index r = 0; r < m.rows(); ++r) {
        std::string row;
        for (Eigen::Index c = 0; c < m.cols(); ++c) row += fmt::format(" {:>13.6g}", m(r, c));
        fmt::print("   {}\n", row);
      }
      continue;
    }
    std::string values;
    for (Eigen::Index i = 0; i < m.size(); ++i) values += fmt::format("{}{:.9g}", i ? ", " : "", m(i));
    if (item.type == ReportItem::Type::Pose) {
      fmt::print("  {}{}: x, y, z, alpha, beta, gamma = {}\n", item.name, unit, values);
    } else {
      fmt::print("  {}{}: {}\n", item.name, unit, values);
    }
  }
}

}  // namespace

int printReport(const ProblemSpec& spec, const char* verb, const InspectionReport& report, bool as_json) {
  if (!as_json) {
    printText(spec, verb, report);
    return kExitOk;
  }
  json j;
  j["problem"] = spec.name;
  j["robot_type"] = spec.robot_type;
  for (const ReportItem& item : report.items) j[item.name] = itemJson(item);
  // Full precision: nlohmann prints doubles as the shortest text that reads back the same.
  fmt::print("{}\n", j.dump(2));
  return kExitOk;
}

CLI::App* addKinematicsCommand(CLI::App& app, InspectOptions& o) {
  auto* cmd = app.add_subcommand("kinematics", "forward kinematics from joints (--q) or inverse kinematics from a pose (--pose); Jacobians");
  addProblem(cmd, o.problem);
  auto* q = addVector(cmd, "--q", o.q, "joint coordinates (rad or m)");
  auto* pose = addVector(cmd, "--pose", o.pose, "pose x,y,z,alpha,beta,gamma (m, rad; R = Rz(alpha)Ry(beta)Rx(gamma))");
  q->excludes(pose);
  addVector(cmd, "--carriage", o.carriage, "with --pose, for redundant robots: the joints held fixed (hybrid_serial_parallel: the carriage joints)")
      ->needs(pose);
  cmd->add_flag("--json", o.json, "print a JSON object");
  return cmd;
}

CLI::App* addDynamicsCommand(CLI::App& app, InspectOptions& o) {
  auto* cmd = app.add_subcommand("dynamics", "inverse dynamics: joint or actuator forces, split into inertial, gravity and friction parts");
  addProblem(cmd, o.problem);
  addVector(cmd, "--q", o.q, "joint coordinates");
  addVector(cmd, "--qd", o.qd, "joint velocities");
  addVector(cmd, "--qdd", o.qdd, "joint accelerations");
  addVector(cmd, "--pose", o.pose, "pose x,y,z,alpha,beta,gamma");
  addVector(cmd, "--velocity", o.velocity,
            "platform twist vx,vy,vz,wx,wy,wz (m/s, rad/s): linear velocity and angular velocity "
            "omega, both in the base frame (omega, not Euler-angle rates)");
  addVector(cmd, "--acceleration", o.acceleration,
            "twist rate ax,ay,az,wdx,wdy,wdz (m/s^2, rad/s^2): linear and angular acceleration "
            "(d omega/dt) in the base frame");
  cmd->add_flag("--regressor", o.regressor,
                "also print the parameter-linear form (regressor and base-parameter vector)");
  cmd->add_flag("--json", o.json, "print a JSON object");
  return cmd;
}

int runKinematics(const InspectOptions& o) {
  const ProblemSpec spec = loadSpec(o.problem.problem, o.problem.sets);
  const RobotKind& kind = robotKind(spec.robot_type);
  const auto& inspection = capabilityOffered<KinematicsCapability>(spec, "kinematics");
  KinematicsQuery query;
  query.q = jointArgument(o.q, spec.robot->joints(), "--q");
  query.pose = poseArgument(o.pose, kind, "--pose");
  if (!o.carriage.empty()) query.fixed_joints = Eigen::Map<const Eigen::VectorXd>(o.carriage.data(), static_cast<Eigen::Index>(o.carriage.size()));
  if (!query.q && !query.pose) query.q = spec.start_q;  // the problem's start configuration
  return printReport(spec, "kinematics", inspection.kinematics(spec, query), o.json);
}

int runDynamics(const InspectOptions& o) {
  const ProblemSpec spec = loadSpec(o.problem.problem, o.problem.sets);
  const RobotKind& kind = robotKind(spec.robot_type);
  const auto& inspection = capabilityOffered<DynamicsCapability>(spec, "dynamics");
  const int n = spec.robot->joints();
  DynamicsQuery query;
  query.q = jointArgument(o.q, n, "--q");
  query.qd = jointArgument(o.qd, n, "--qd");
  query.qdd = jointArgument(o.qdd, n, "--qdd");
  query.pose = poseArgument(o.pose, kind, "--pose");
  query.velocity = poseArgument(o.velocity, kind, "--velocity");
  query.acceleration = poseArgument(o.acceleration, kind, "--acceleration");
  if (o.regressor) {
    kindOffering(spec, "dynamics --regressor", [](const RobotKind& k) {
      const auto* dynamics = k.capability<DynamicsCapability>();
      return dynamics != nullptr && dynamics->regressor;
    });
  }
  query.regressor = o.regressor;
  return printReport(spec, "inverse dynamics", inspection.dynamics(spec, query), o.json);
}

}  // namespace flexplan::cli
