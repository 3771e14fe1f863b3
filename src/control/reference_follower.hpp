#pragma once
// The outer loop of one control period, as yaw_controller.hpp combines its two parts: the
// PD yaw loop turns the heading wanted into a yaw-rate command r, and the geometric
// position controller flies the flat reference with the heading advanced by r·dt. The
// one-process loop and the simulated vehicle behind MAVLink both fly through this.

#include "control/flat_reference.hpp"
#include "control/geometric_controller.hpp"
#include "control/yaw_controller.hpp"

namespace quadtrack::control {

/// The command for `reference` (its yaw_rad and yaw_rate_rad_s the heading wanted) flown on
/// `vehicle`; dt_s is the control period (the yaw loop's filter advances by it).
ControlCommand followReference(GeometricController& position, YawController& yaw, const VehicleState& vehicle,
                               const FlatReference& reference, double dt_s);

}  // namespace quadtrack::control
