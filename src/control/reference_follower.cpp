#include "control/reference_follower.hpp"

#include "common/angles.hpp"
#include "common/rotation.hpp"

namespace quadtrack::control {

ControlCommand followReference(GeometricController& position, YawController& yaw, const VehicleState& vehicle,
                               const FlatReference& reference, double dt_s) {
  const double yaw_now = common::yawOf(vehicle.q_world_body);
  const double yaw_rate_now = yawRateOf(vehicle.q_world_body, vehicle.omega_body);
  const double yaw_rate_command = yaw.update(yaw_now, yaw_rate_now, reference.yaw_rad, reference.yaw_rate_rad_s, dt_s);
  return position.update(vehicle, reference, common::wrapAngle(yaw_now + yaw_rate_command * dt_s), yaw_rate_command);
}

}  // namespace quadtrack::control
