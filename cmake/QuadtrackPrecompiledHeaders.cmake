# Precompiled headers. Eigen, fmt, gtest, CLI11 and nlohmann-json cost 1-4 s of parsing in
# every translation unit that includes them, more than the code of most of our files, so
# each is parsed once per build tree: one header set per kind of target, compiled by the
# target that owns it and reused (REUSE_FROM) by every other target of that kind.
#
# - core (owner quadtrack_common): the standard library, Eigen and fmt, for every library
#   and benchmark;
# - test (owner quadtrack_test_support): core and GoogleTest, for the gtest suites;
# - cli  (owner quadtrack_cli): core, CLI11 and nlohmann-json, for the command line.
#
# A reusing target must compile with the owner's flags; all of ours share
# quadtrack_build_flags, so they do. QUADTRACK_PCH=OFF builds without them (for a check
# that every file includes what it uses, or for tools that do not read GCC's .gch).
option(QUADTRACK_PCH "Use precompiled headers" ON)

set(QUADTRACK_PCH_CORE
  <algorithm> <array> <cmath> <cstdint> <functional> <map> <memory> <optional> <string>
  <string_view> <utility> <vector>
  <Eigen/Core> <Eigen/Dense> <Eigen/Geometry>
  <fmt/format.h>)
set(QUADTRACK_PCH_TEST ${QUADTRACK_PCH_CORE} <gtest/gtest.h>)
set(QUADTRACK_PCH_CLI ${QUADTRACK_PCH_CORE} <CLI/CLI.hpp> <nlohmann/json.hpp>)

# quadtrack_precompile(TARGET KIND OWNER): TARGET compiles KIND's header set when it is the
# set's OWNER, and reuses OWNER's otherwise.
function(quadtrack_precompile target kind owner)
  if(NOT QUADTRACK_PCH)
    return()
  endif()
  if(target STREQUAL owner)
    target_precompile_headers(${target} PRIVATE ${QUADTRACK_PCH_${kind}})
  else()
    target_precompile_headers(${target} REUSE_FROM ${owner})
  endif()
endfunction()
