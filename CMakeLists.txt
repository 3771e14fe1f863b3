cmake_minimum_required(VERSION 3.22)
project(quadtrack VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: the planners and the simulator are benchmarked as built.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# OFF, address (AddressSanitizer and UndefinedBehaviorSanitizer; ON means the same) or thread
# (ThreadSanitizer).
set(QUADTRACK_SANITIZE OFF CACHE STRING "Sanitizer build: OFF, address or thread")
# libFuzzer harnesses (fuzz/, issue 23): clang only; every library with libFuzzer's coverage
# instrumentation and ASan+UBSan (cmake/QuadtrackWarnings.cmake), the `fuzzers` target.
# scripts/fuzz.sh (make fuzz, make fuzz-smoke) configures such a tree and runs them.
option(QUADTRACK_FUZZ "Build the libFuzzer harnesses of fuzz/ (needs clang)" OFF)
option(QUADTRACK_FUZZ_REPLAY "Build the harnesses of fuzz/ with a replay main and test their corpora (make test's ASan tree)" OFF)
option(QUADTRACK_WERROR "Treat compiler warnings as errors" ON)
option(QUADTRACK_BUILD_TESTS "Build the gtest suites" ON)
option(QUADTRACK_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(QUADTRACK_BUILD_ORACLE "Build the QP oracle test against Ipopt" ON)
# The suites' own files (setup, assertions, GoogleTest's macros) compile at -O1 in every tree:
# what they test, the libraries, keeps the tree's optimisation. At -O3 they took half of the
# Release build's CPU time; -O1 takes 30 % less of it and their run time stays the same.
set(QUADTRACK_TEST_OPTIMIZATION -O1 CACHE STRING "Optimisation flag of the gtest suites' own files")

include(cmake/QuadtrackWarnings.cmake)
include(cmake/QuadtrackPrecompiledHeaders.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Only the OpenCV modules the design allows.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video features2d calib3d)
# The VIO's sliding-window estimator.
find_package(Ceres 2.1 REQUIRED)
find_package(apriltag REQUIRED)
find_package(Threads REQUIRED)

# ROS 1 (src/ros), from Debian 12's packages (scripts/install-deps.sh installs them): the
# command line reads and writes bags and publishes a run's sensors (run --ros), and
# quadtrack_node runs the stack on a vehicle's topics, so they are required. Found by their
# files, not by catkin's CMake configurations, which load ament's and need its Python module
# in whatever python3 is first on PATH.
# quadtrack_find_ros(VARIABLE [HEADERS h...] [SUFFIXED p...] [LIBRARIES l...]): VARIABLE_INCLUDE_DIRS
# and VARIABLE_LIBRARIES, or a configure error naming what is missing. SUFFIXED packages are
# Debian's in ROS 2's layout (/usr/include/<package>/<package>/...), as pluginlib's, which
# rosbag's headers include.
function(quadtrack_find_ros variable)
  cmake_parse_arguments(ARG "" "" "HEADERS;SUFFIXED;LIBRARIES" ${ARGN})
  set(_dirs)
  set(_libraries)
  foreach(_header IN LISTS ARG_HEADERS)
    string(MAKE_C_IDENTIFIER ${_header} _id)
    find_path(QUADTRACK_ROS_${_id}_DIR ${_header})
    list(APPEND _dirs ${QUADTRACK_ROS_${_id}_DIR})
  endforeach()
  foreach(_package IN LISTS ARG_SUFFIXED)
    find_path(QUADTRACK_ROS_${_package}_DIR ${_package} PATH_SUFFIXES ${_package})
    list(APPEND _dirs ${QUADTRACK_ROS_${_package}_DIR})
  endforeach()
  foreach(_library IN LISTS ARG_LIBRARIES)
    find_library(QUADTRACK_ROS_${_library}_LIBRARY ${_library})
    list(APPEND _libraries ${QUADTRACK_ROS_${_library}_LIBRARY})
  endforeach()
  foreach(_found IN LISTS _dirs _libraries)
    if(NOT _found)
      message(FATAL_ERROR "ROS 1 not found (${_found}): run scripts/install-deps.sh")
    endif()
  endforeach()
  list(REMOVE_DUPLICATES _dirs)
  set(${variable}_INCLUDE_DIRS ${_dirs} PARENT_SCOPE)
  set(${variable}_LIBRARIES ${_libraries} PARENT_SCOPE)
endfunction()
# Bags (src/ros/rosbag_io).
quadtrack_find_ros(QUADTRACK_ROS HEADERS rosbag/bag.h sensor_msgs/Image.h
                   SUFFIXED pluginlib class_loader rcpputils rcutils ament_index_cpp
                   LIBRARIES rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
# The node's inputs and outputs (src/ros/node_io): roscpp, message_filters, tf2_ros and the
# messages it publishes.
quadtrack_find_ros(QUADTRACK_ROS_NODE
                   HEADERS ros/ros.h message_filters/synchronizer.h tf2_ros/transform_broadcaster.h
                           tf2_ros/static_transform_broadcaster.h nav_msgs/Path.h visualization_msgs/MarkerArray.h
                           diagnostic_msgs/DiagnosticArray.h rosgraph_msgs/Clock.h tf2_msgs/TFMessage.h
                   LIBRARIES tf2_ros tf2 message_filters roscpp rosconsole roscpp_serialization rostime cpp_common)

add_subdirectory(src/common)
add_subdirectory(src/mcap)
add_subdirectory(src/scenario)
add_subdirectory(src/map)
add_subdirectory(src/plot)
add_subdirectory(src/planning)
add_subdirectory(src/target)
add_subdirectory(src/sim)
add_subdirectory(src/control)
add_subdirectory(src/vio)
add_subdirectory(src/system)
add_subdirectory(src/worldgen)
add_subdirectory(src/campaign)
add_subdirectory(src/mavlink)
add_subdirectory(src/ros)
add_subdirectory(src/viewer)
add_subdirectory(src/apps)

if(QUADTRACK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

if(QUADTRACK_BUILD_TESTS OR QUADTRACK_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()

if(QUADTRACK_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(QUADTRACK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(QUADTRACK_FUZZ OR (QUADTRACK_FUZZ_REPLAY AND QUADTRACK_BUILD_TESTS))
  add_subdirectory(fuzz)
endif()
