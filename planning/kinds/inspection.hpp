#pragma once
// What the model-inspection verbs (flexplan kinematics | dynamics) ask a robot kind and
// what they get back: a list of named scalars, vectors, matrices and poses, printed as text or
// JSON by the command, the same for every kind.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "planning/spec/problem_spec.hpp"

namespace flexplan {

/// One named value of an inspection report. Vectors are printed as JSON arrays, matrices as
/// arrays of rows, poses as {x, y, z, alpha, beta, gamma}.
struct ReportItem {
  enum class Type { Scalar, Vector, Matrix, Pose };
  std::string name;
  Type type = Type::Vector;
  Eigen::MatrixXd value;       ///< Scalar 1x1, Vector k x 1, Matrix r x c, Pose 6 x 1
  std::string unit;            ///< for the text output
};

/// The result of an inspection verb, in print order.
struct InspectionReport {
  std::vector<ReportItem> items;
  void scalar(std::string name, double v, std::string unit = "");
  void vector(std::string name, const Eigen::VectorXd& v, std::string unit = "");
  void matrix(std::string name, const Eigen::MatrixXd& m, std::string unit = "");
  void pose(std::string name, const Pose6& p);
  /// The item called `name`; throws std::out_of_range listing the names.
  const ReportItem& at(std::string_view name) const;
};

/// flexplan kinematics: joints → pose (forward), or pose → joints (inverse, where the kind has it).
struct KinematicsQuery {
  std::optional<Eigen::VectorXd> q;  ///< n
  std::optional<Pose6> pose;
  /// With pose, for redundant kinds: the joints held fixed while the others follow (--carriage,
  /// hybrid_serial_parallel: the carriage joints). Empty: those of start.q.
  std::optional<Eigen::VectorXd> fixed_joints;
};

/// flexplan dynamics: joint motion (q, q̇, q̈), or a pose motion for kinds driven in task space.
struct DynamicsQuery {
  std::optional<Eigen::VectorXd> q, qd, qdd;         ///< n each
  std::optional<Pose6> pose;
  /// Kinds driven in task space: the twist (v, ω) and its rate (a, ω̇), linear then angular,
  /// both in the base frame (ω is the angular velocity, not the Euler-angle rates).
  std::optional<Pose6> velocity, acceleration;
  bool regressor = false;  ///< also report the parameter-linear form (kinds that have one)
};





/// The kinematics verb, for kinds that have it: joints → pose (and, where the kind has inverse
/// kinematics, pose → joints). Throws std::invalid_argument for a bad query.
struct KinematicsCapability {
  static constexpr const char* verb = "kinematics";
  std::function<InspectionReport(const ProblemSpec&, const KinematicsQuery&)> kinematics;
};

/// The dynamics verb: actuator forces of a motion. `regressor` says whether it also answers
/// DynamicsQuery::regressor (the parameter-linear form). Throws std::invalid_argument for a bad
/// query.
struct DynamicsCapability {
  static constexpr const char* verb = "dynamics";
  std::function<InspectionReport(const ProblemSpec&, const DynamicsQuery&)> dynamics;
  bool regressor = false;
};

/// Adds the items every kinematics report has: `pose` (6, named fields), `rotation` (3 x 3),
/// `jacobian` (6 x n: linear velocity of the point, then angular velocity, base frame).
void addPoseAndJacobian(InspectionReport& report, const Pose6& pose, const Eigen::Matrix3d& rotation,
                        const Eigen::MatrixXd& jacobian);

/// σ_max / σ_min of J (+inf when J is rank-deficient).
double conditionNumber(const Eigen::MatrixXd& J);

}  // namespace flexplan
