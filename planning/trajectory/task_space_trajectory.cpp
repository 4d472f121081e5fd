#include "planning/trajectory/task_space_trajectory.hpp"

#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

// Rejects a wrong coordinate count before the inner trajectory would accept it as joints.
const TrajectoryParameters& requireSixCoordinates(const TrajectoryParameters& params) {
  if (params.q0.size() != TaskSpaceTrajectory::kCoordinateCount)
    throw std::invalid_argument(
        "TaskSpaceTrajectory: params.q0 expected 6 pose coordinates (x, y, z, alpha, beta, "
        "gamma), got " +
        std::to_string(params.q0.size()));
  return params;
}

template <typename Matrix>
void requireColumns(const char* field, const Matrix& m, int want) {
  if (m.cols() == want) return;
  throw std::invalid_argument("TaskSpaceTrajectory::evaluateWithDerivatives: derivatives." +
                              std::string(field) + " expected " + std::to_string(m.rows()) + "x" +
                              std::to_string(want) + " (parameterCount() columns), got " +
                              std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
}

// The physical quantities that are plain copies of coordinates, and R.
void linearAndRotation(TaskSpaceState& state) {
  state.position = state.s.head<3>();
  state.rotation = rotationFromZYX(state.s.tail<3>());
  state.velocity = state.sd.head<3>();
  state.acceleration = state.sdd.head<3>();
}

}  // namespace

TaskSpaceStateDerivatives::TaskSpaceStateDerivatives(int parameter_count)
    : ds_dp(Coordinates::Zero(6, parameter_count)),
      dsd_dp(Coordinates::Zero(6, parameter_count)),
      dsdd_dp(Coordinates::Zero(6, parameter_count)),
      dposition_dp(Vectors::Zero(3, parameter_count)),
      drotation_dp(Vectors::Zero(3, parameter_count)),
      dvelocity_dp(Vectors::Zero(3, parameter_count)),
      dangular_velocity_dp(Vectors::Zero(3, parameter_count)),
      dacceleration_dp(Vectors::Zero(3, parameter_count)),
      dangular_acceleration_dp(Vectors::Zero(3, parameter_count)) {}

TaskSpaceTrajectory::TaskSpaceTrajectory(const TrajectoryParameters& params)
    : coordinates_(requireSixCoordinates(params)) {}

void TaskSpaceTrajectory::evaluate(double t, TaskSpaceState& state) const {
  coordinates_.evaluate(t, state.s, state.sd, state.sdd);
  linearAndRotation(state);
  // E and Ė only: the partials of zyxAngularMotion() are not needed here.
  const Eigen::Vector3d psi = state.s.tail<3>(), psi_rate = state.sd.tail<3>();
  const Eigen::Matrix3d e = zyxRateMap(psi);
  state.angular_velocity = e * psi_rate;
  state.angular_acceleration =
      e * state.sdd.tail<3>() + zyxRateMapDerivative(psi, psi_rate) * psi_rate;
}

void TaskSpaceTrajectory::evaluateWithDerivatives(double t, TaskSpaceState& state,
                                                  TaskSpaceStateDerivatives& d) const {
  const int np = parameterCount();
  requireColumns("ds_dp", d.ds_dp, np);
  requireColumns("dsd_dp", d.dsd_dp, np);
  requireColumns("dsdd_dp", d.dsdd_dp, np);
  requireColumns("dposition_dp", d.dposition_dp, np);
  requireColumns("drotation_dp", d.drotation_dp, np);
  requireColumns("dvelocity_dp", d.dvelocity_dp, np);
  requireColumns("dangular_velocity_dp", d.dangular_velocity_dp, np);
  requireColumns("dacceleration_dp", d.dacceleration_dp, np);
  requireColumns("dangular_acceleration_dp", d.dangular_acceleration_dp, np);

  coordinates_.evaluateWithDerivatives(t, state.s, state.sd, state.sdd, d.ds_dp, d.dsd_dp,
                                       d.dsdd_dp);
  linearAndRotation(state);
  const ZyxAngularMotion m =
      zyxAngularMotion(state.s.tail<3>(), state.sd.tail<3>(), state.sdd.tail<3>());
  state.angular_velocity = m.omega;
  state.angular_acceleration = m.omega_dot;

  d.dposition_dp = d.ds_dp.topRows<3>();
  d.dvelocity_dp = d.dsd_dp.topRows<3>();
  d.dacceleration_dp = d.dsdd_dp.topRows<3>();
  // Column by column with fixed-size 3x3 products: no temporaries on the heap.
  for (int k = 0; k < np; ++k) {
    const Eigen::Vector3d dpsi = d.ds_dp.col(k).tail<3>();
    const Eigen::Vector3d dpsi_rate = d.dsd_dp.col(k).tail<3>();
    const Eigen::Vector3d dpsi_acc = d.dsdd_dp.col(k).tail<3>();
    d.drotation_dp.col(k) = m.rate_map * dpsi;
    d.dangular_velocity_dp.col(k) = m.rate_map * dpsi_rate + m.domega_dangles * dpsi;
    d.dangular_acceleration_dp.col(k) =
        m.rate_map * dpsi_acc + m.domega_dot_drates * dpsi_rate + m.domega_dot_dangles * dpsi;
  }
}

std::vector<JointExtrema> TaskSpaceTrajectory::coordinateExtrema() const {
  return coordinates_.jointExtrema();
}

void TaskSpaceTrajectory::coordinateExtrema(std::vector<JointExtrema>& out) const {
  coordinates_.jointExtrema(out);
}

}  // namespace flexplan
