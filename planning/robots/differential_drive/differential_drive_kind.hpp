#pragma once
// Robot kind differential_drive: a two-wheeled mobile robot (dynamics/diff_drive/) parked pose to
// pose around obstacles, planned by DiffDriveProblem. The wheel angles are the joints (1 = right,
// 2 = left). Its robot section:
//   {type, body_mass, body_radius, wheel_mass, wheel_radius, wheel_separation,
//    viscous_friction, rolling_resistance, rolling_smoothing, decoupled}
#include "dynamics/diff_drive/diff_drive.hpp"
#include "planning/robots/robot_kind.hpp"

namespace flexplan {

struct DiffDriveRobotSpec final : RobotSpec {
  DiffDriveParams params;
  int joints() const override { return 2; }
};

/// The kind's descriptor (registered in registered_kinds.cpp).
RobotKind differentialDriveKind();

}  // namespace flexplan
