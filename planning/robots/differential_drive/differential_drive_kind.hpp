#pragma once
// Robot kind differential_drive: a two-wheeled mobile robot (dynamics/differential_drive/) parked pose to
// pose around obstacles, planned by DifferentialDriveProblem. The wheel angles are the joints (1 = right,
// 2 = left). Its robot section:
//   {type, body_mass, body_radius, wheel_mass, wheel_radius, wheel_separation,
//    viscous_friction, rolling_resistance, rolling_smoothing, decoupled}
#include "dynamics/differential_drive/differential_drive.hpp"
#include "planning/kinds/robot_kind.hpp"

namespace flexplan {

struct DifferentialDriveRobotSpec final : RobotSpec {
  DifferentialDriveParams params;
  int joints() const override { return 2; }
};

/// The kind's descriptor (registered in registered_kinds.cpp).
RobotKind differentialDriveKind();

}  // namespace flexplan
