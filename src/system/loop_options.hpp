#pragma once
// The closed loop's options from a scenario's optional `loop:` section, and back as the
// JSON block summary.json records, so that a run can be repeated from its own output: the
// block's "loop" keys are the section's.

#include <nlohmann/json.hpp>

#include "scenario/scenario.hpp"
#include "system/tracking_loop.hpp"

namespace quadtrack::system {

/// TrackingLoopOptions' defaults with the scenario's `loop:` overrides and its duration.
TrackingLoopOptions loopOptionsFor(const scenario::Scenario& scenario);

/// The effective options of a run: "loop" (the keys of the scenario section), "odometry"
/// and "target" (the sources and their noise), "duration" and "render_threads".
nlohmann::json effectiveOptionsJson(const TrackingLoopOptions& options);

/// The effective sensors of a run as the keys of the scenario's `simulation:` section
/// ("imu", "cameras", "scene"): the default rig with the scenario's overrides.
nlohmann::json simulationOptionsJson(const scenario::Scenario& scenario);

/// The planner's horizon and its adaptation as the scenario's `planner` section would set
/// them (the effective values, defaults included), for summary.json.
nlohmann::json plannerOptionsJson(const scenario::Scenario& scenario);

/// The scenario's `faults:` section as its keys (every key, defaults included), for
/// summary.json; pasted back into a scenario it injects the same faults.
nlohmann::json faultsJson(const scenario::FaultSpec& faults);

}  // namespace quadtrack::system
