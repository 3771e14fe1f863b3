#pragma once
// The scenario files of scenarios/, compiled into the binary by CMake (builtin_scenarios.cpp.in).

#include <span>
#include <string_view>

namespace quadtrack::scenario {

/// One embedded scenario file: its name (the file stem) and its YAML text.
struct BuiltinScenario {
  std::string_view name;
  std::string_view yaml;
};

/// Every embedded scenario, in file-name order.
std::span<const BuiltinScenario> builtinScenarios();

}  // namespace quadtrack::scenario
