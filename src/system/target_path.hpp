#pragma once
// The nominal path of a scenario's UGV: its waypoints driven at target.path.speed, as a
// sampled path. Used as the "true future path" prediction when planning without the
// simulator (quadtrack plan, sweep-weights, benchmarks).

#include "planning/reference_fit.hpp"
#include "scenario/scenario.hpp"

namespace quadtrack::system {

/// The tag centre's path (z = floor + target.height), sampled every `step` seconds from
/// time 0; it stays at the last waypoint after the end. A zero speed gives one sample.
planning::SampledPath scenarioTargetPath(const scenario::Scenario& scenario, double step = 0.1);

}  // namespace quadtrack::system
