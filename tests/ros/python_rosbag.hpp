#pragma once
// The ROS suites' Python side: ROS's own bag reader and writer (python3-rosbag) through the
// scripts beside this header, run by Debian's python3 (kRosPython: the one with the ROS
// modules, which the python3 first on PATH need not be).

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "support/command_output.hpp"
#include "support/ros_master.hpp"  // kRosPython

namespace quadtrack::test {

inline const std::filesystem::path kRosScripts = std::filesystem::path(QUADTRACK_SOURCE_DIR) / "tests" / "ros";

/// `python3 tests/ros/SCRIPT ARGUMENTS` (standard error in the output).
inline CommandOutput runRosScript(const std::string& script, const std::string& arguments) {
  return runCommand(kRosPython + " " + (kRosScripts / script).string() + " " + arguments + " 2>&1");
}

/// bag_summary.py's JSON of `bag` as python3-rosbag reads it: its topics, types, counts and
/// stamps; an empty object (and a test failure) when the script fails.
inline nlohmann::json pythonBagSummary(const std::filesystem::path& bag) {
  const CommandOutput summary =
      runCommand(kRosPython + " " + (kRosScripts / "bag_summary.py").string() + " " + bag.string());
  EXPECT_EQ(summary.exit_code, 0) << summary.output;
  return summary.exit_code == 0 ? nlohmann::json::parse(summary.output) : nlohmann::json::object();
}

/// bag_plans.py's JSON of `bag`: the nav_msgs/Path messages of `path_topic`, the CUBE
/// markers of `corridor_topic` as boxes and the covariances of `target_topic`, by header
/// stamp; an empty object (and a test failure) when the script fails.
inline nlohmann::json pythonBagPlans(const std::filesystem::path& bag, const std::string& path_topic,
                                     const std::string& corridor_topic, const std::string& target_topic) {
  const CommandOutput plans = runCommand(kRosPython + " " + (kRosScripts / "bag_plans.py").string() + " " + bag.string() +
                                         " " + path_topic + " " + corridor_topic + " " + target_topic);
  EXPECT_EQ(plans.exit_code, 0) << plans.output;
  return plans.exit_code == 0 ? nlohmann::json::parse(plans.output) : nlohmann::json::object();
}

}  // namespace quadtrack::test
