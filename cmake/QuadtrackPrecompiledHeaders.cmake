# Compile time: precompiled headers, and unity builds (at the end).
#
# Precompiled headers. Eigen, fmt, gtest, CLI11 and nlohmann-json cost 1-4 s of parsing in
# every translation unit that includes them, more than the code of most of our files, so
# each is parsed once per build tree: one header set per kind of target, compiled by the
# target that owns it and reused (REUSE_FROM) by every other target of that kind.
#
# - core (owner quadtrack_common): the standard library, Eigen and fmt, for every library
#   and benchmark;
# - test (owner quadtrack_test_harness): core and GoogleTest, for the gtest suites;
# - cli  (owner quadtrack_cli): core, CLI11 and nlohmann-json, for the command line.
#
# A reusing target must compile with the owner's flags (GCC refuses a header set compiled at
# another -O level, and silently parses everything again); all of ours share
# quadtrack_build_flags, and the suites and their owner QUADTRACK_TEST_OPTIMIZATION, so they
# do. QUADTRACK_PCH=OFF builds without them (for a check that every file includes what it
# uses, or for tools that do not read GCC's .gch).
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

# Unity builds, for the targets whose files share the most header code: a target's files
# compiled in batches of QUADTRACK_UNITY_BATCH as one translation unit, so that what they
# all include is parsed and instantiated once per batch. It pays where the files include
# the same heavy headers: the system library's and its suite's (the tracking loop's header
# brings the VIO's, with Ceres) took 45-55 % less CPU (90 → 49 s and 72 → 33 s in the
# sanitizer tree, 70 → 34 s for the library in Release). Where each file instantiates its
# own templates (the VIO's Ceres cost functions, the planner) it saved nothing measurable,
# and one large batch lengthens the build's critical path, so those stay file by file.
# A batched file's private names must be unique within its target. QUADTRACK_UNITY=OFF
# compiles file by file (quicker incremental rebuilds of one file).
option(QUADTRACK_UNITY "Compile the unity targets in unity batches" ON)
set(QUADTRACK_UNITY_BATCH 8 CACHE STRING "Files per unity batch")

# quadtrack_unity(TARGET): TARGET compiles in unity batches when QUADTRACK_UNITY is on.
function(quadtrack_unity target)
  if(QUADTRACK_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${QUADTRACK_UNITY_BATCH})
  endif()
endfunction()
