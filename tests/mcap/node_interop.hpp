#pragma once
// Runs tests/mcap/node/interop.js (@mcap/core, written by the MCAP authors) for the MCAP
// suites: its one line of JSON output, or a test failure when node or the npm packages are
// missing or the script fails.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "support/command_output.hpp"

namespace quadtrack::mcap::testing {

inline const std::filesystem::path kInteropScript =
    std::filesystem::path(QUADTRACK_SOURCE_DIR) / "tests" / "mcap" / "node" / "interop.js";

/// `node interop.js COMMAND FILE`'s JSON; a null json (and a test failure) when it cannot run.
inline nlohmann::json runMcapInterop(const std::string& command, const std::string& file) {
  if (!std::filesystem::exists(kInteropScript.parent_path() / "node_modules" / "@mcap" / "core")) {
    ADD_FAILURE() << "@mcap/core is not installed in " << kInteropScript.parent_path() << ": run scripts/install-deps.sh";
    return {};
  }
  const std::string line = "node " + kInteropScript.string() + " " + command + " '" + file + "'";
  const test::CommandOutput run = test::runCommand(line);
  const std::string& output = run.output;
  EXPECT_EQ(run.exit_code, 0) << line << "\n" << output.substr(0, 4000);
  const nlohmann::json result = nlohmann::json::parse(output, nullptr, false);
  if (result.is_discarded()) {
    ADD_FAILURE() << line << " printed no JSON: " << output.substr(0, 4000);
    return {};
  }
  return result;
}

}  // namespace quadtrack::mcap::testing
