#pragma once
// Scenario version 1 as YAML text (design.md, "Scenario format"), for the scenarios a
// program makes (`quadtrack generate`): what parseScenario reads back to the same values.

#include <string>

#include "scenario/scenario.hpp"

namespace quadtrack::scenario {

/// The scenario's required keys, target.path's optional limits and the planner section as
/// YAML, headed by `comment` (each line prefixed "# "); numbers in their shortest form that
/// reads back exactly. Throws std::invalid_argument for what it does not write: a point
/// cloud, overrides in the `loop` or `simulation` sections, or faults.
std::string formatScenarioYaml(const Scenario& scenario, const std::string& comment = {});

/// A `faults:` section and nothing else, every key written (a `run --faults` file), that
/// loadFaultsFile reads back to the same values.
std::string formatFaultsYaml(const FaultSpec& faults);

}  // namespace quadtrack::scenario
