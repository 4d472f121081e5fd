// The robot kinds built into flexplan. Adding a kind: include its header and add one line.
#include "planning/robots/differential_drive/differential_drive_kind.hpp"
#include "planning/robots/gough_stewart/gough_stewart_kind.hpp"
#include "planning/robots/h4/h4_kind.hpp"
#include "planning/robots/hybrid_serial_parallel/hybrid_serial_parallel_kind.hpp"
#include "planning/robots/planar_flexible_chain/planar_flexible_chain_kind.hpp"
#include "planning/robots/robot_registry.hpp"
#include "planning/robots/serial_chain/serial_chain_kind.hpp"

namespace flexplan {

std::vector<RobotKind> builtInRobotKinds() {
  return {
      planarFlexibleChainKind(),
      differentialDriveKind(),
      serialChainKind(),
      h4Kind(),
      hybridSerialParallelKind(),
      goughStewartKind(),
  };
}

}  // namespace flexplan
