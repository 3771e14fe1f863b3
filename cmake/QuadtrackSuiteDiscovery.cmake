# Script mode (cmake -P), run after a gtest suite executable links: writes CTEST_FILE, the
# ctest tests of TEST_EXECUTABLE, one per gtest test suite (`Suite`, running `Suite.*`)
# rather than one per test.
#
# Why not gtest_discover_tests: it starts a process per test, and a suite that links the VIO,
# OpenCV and ROS takes 0.13 s to start in Release and 0.3-0.4 s under ASan (the dynamic
# loader's relocations, the sanitizer's start), which made 49 s and 134 s of the Release and
# ASan phases' CPU over 631 tests.
#
# LISTS_FILE sets three lists of full test names (`Suite.Test`, gtest's * and ? allowed):
#   SLOW     tests that get their own ctest test, labelled `slow`, started first (COST 1000);
#   SERIAL   tests that get their own ctest test, run alone (RUN_SERIAL);
#   EXCLUDE  tests this tree does not run at all;
# and two lists of gtest suite names (* and ? allowed):
#   HEAVY    suites that take 10 s or more in some tree: started first (COST 100), so that a
#            phase does not end on one core running one of them (a fresh tree has no timings);
#   SPLIT    suites whose tests each get a ctest test (their own process), so that the two
#            cores share a suite that would otherwise be a phase's longest;
#   WAITING  suites that spend their time waiting on real-time clocks (a vehicle's heartbeat,
#            a link's timeout, a ROS master) with a tenth of a core or less: they hold no
#            `cores` slot.
# Every other test holds one slot of the `cores` resource (RESOURCE_GROUPS cores:1). Run with
# `ctest -j 2N --resource-spec-file` giving N slots (the Makefile writes it), N tests compute
# at once and the waiting ones run beside them instead of holding a core idle; without a
# spec file ctest ignores the groups and -j alone decides.
# A suite test runs its suite less those; DISABLED_ tests are left to gtest, which skips them.
cmake_minimum_required(VERSION 3.20)

foreach(required TEST_EXECUTABLE CTEST_FILE LISTS_FILE WORKING_DIRECTORY)
  if(NOT DEFINED ${required})
    message(FATAL_ERROR "QuadtrackSuiteDiscovery: ${required} is not set")
  endif()
endforeach()
include("${LISTS_FILE}")

# A gtest filter pattern (* and ?) as an anchored CMake regular expression.
function(quadtrack_filter_regex pattern out)
  string(REGEX REPLACE "([][.+^$(){}|\\\\])" "\\\\\\1" escaped "${pattern}")
  string(REPLACE "*" ".*" escaped "${escaped}")
  string(REPLACE "?" "." escaped "${escaped}")
  set(${out} "^${escaped}$" PARENT_SCOPE)
endfunction()

# Whether NAME matches one of the patterns in the list PATTERNS.
function(quadtrack_matches name patterns out)
  set(${out} FALSE PARENT_SCOPE)
  foreach(pattern IN LISTS ${patterns})
    quadtrack_filter_regex("${pattern}" regex)
    if(name MATCHES "${regex}")
      set(${out} TRUE PARENT_SCOPE)
      return()
    endif()
  endforeach()
endfunction()

# The ctest name and quoted arguments of a test that runs FILTER.
# WAITING (of the caller) says whether it holds a `cores` slot.
function(quadtrack_write_test name filter properties)
  if(NOT waiting)
    string(APPEND properties " RESOURCE_GROUPS cores:1")
  endif()
  file(APPEND "${CTEST_FILE}.part"
       "add_test([=[${name}]=] [=[${TEST_EXECUTABLE}]=] [=[--gtest_filter=${filter}]=])\n"
       "set_tests_properties([=[${name}]=] PROPERTIES WORKING_DIRECTORY [=[${WORKING_DIRECTORY}]=] "
       "TIMEOUT 600 ${properties})\n")
endfunction()

execute_process(COMMAND "${TEST_EXECUTABLE}" --gtest_list_tests
                WORKING_DIRECTORY "${WORKING_DIRECTORY}" TIMEOUT 60
                OUTPUT_VARIABLE listing ERROR_VARIABLE listing_error RESULT_VARIABLE listing_result)
if(NOT listing_result EQUAL 0)
  message(FATAL_ERROR "${TEST_EXECUTABLE} --gtest_list_tests failed (${listing_result}):\n${listing}${listing_error}")
endif()

# gtest's listing: `Suite.` lines, then `  Test` lines; parameterised ones carry a
# `  # GetParam() = ...` or `# TypeParam = ...` comment, which is not part of the name.
string(REGEX REPLACE "#[^\n]*" "" listing "${listing}")  # parameter comments, before the list splits
string(REPLACE ";" "\\;" listing "${listing}")
string(REPLACE "\n" ";" lines "${listing}")
set(suites "")
foreach(line IN LISTS lines)
  string(STRIP "${line}" stripped)
  if(stripped STREQUAL "" OR line MATCHES "^Running main")
    continue()
  endif()
  if(NOT line MATCHES "^ ")
    string(REGEX REPLACE "\\.$" "" suite "${stripped}")
    list(APPEND suites "${suite}")
    set(tests_of_${suite} "")
    continue()
  endif()
  list(APPEND tests_of_${suite} "${stripped}")
endforeach()

file(WRITE "${CTEST_FILE}.part" "# Written by QuadtrackSuiteDiscovery.cmake from ${TEST_EXECUTABLE}; do not edit.\n")
foreach(suite IN LISTS suites)
  set(left_out "")
  set(kept 0)
  quadtrack_matches("${suite}" HEAVY heavy)
  quadtrack_matches("${suite}" SPLIT split)
  quadtrack_matches("${suite}" WAITING waiting)
  foreach(test IN LISTS tests_of_${suite})
    set(full "${suite}.${test}")
    if(suite MATCHES "^DISABLED_" OR test MATCHES "^DISABLED_")
      continue()
    endif()
    quadtrack_matches("${full}" EXCLUDE excluded)
    quadtrack_matches("${full}" SLOW slow)
    quadtrack_matches("${full}" SERIAL serial)
    if(excluded OR slow OR serial OR split)
      list(APPEND left_out "${full}")
    else()
      math(EXPR kept "${kept} + 1")
    endif()
    if(excluded)
      continue()
    endif()
    if(split AND NOT slow AND NOT serial)
      quadtrack_write_test("${full}" "${full}" "COST 100")
    elseif(slow OR serial)
      set(properties "")
      if(slow)
        string(APPEND properties "LABELS slow COST 1000 ")
      endif()
      if(serial)
        string(APPEND properties "RUN_SERIAL ON")
      endif()
      quadtrack_write_test("${full}" "${full}" "${properties}")
    endif()
  endforeach()
  if(kept EQUAL 0)
    continue()
  endif()
  # The suite's size as its cost (100 for a HEAVY one): ctest starts costly tests first on a
  # tree that has no timings yet, so that a phase does not end on one core running a large suite.
  set(filter "${suite}.*")
  if(left_out)
    list(JOIN left_out ":" negative)
    set(filter "${filter}-${negative}")
  endif()
  if(heavy OR waiting)
    set(kept 100)  # waiting ones too: started early, they overlap with the computing ones
  endif()
  quadtrack_write_test("${suite}" "${filter}" "COST ${kept}")
endforeach()
# Whole or not at all: ctest never reads a half-written list.
file(RENAME "${CTEST_FILE}.part" "${CTEST_FILE}")
