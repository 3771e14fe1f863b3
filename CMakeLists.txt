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
option(QUADTRACK_WERROR "Treat compiler warnings as errors" ON)
option(QUADTRACK_BUILD_TESTS "Build the gtest suites" ON)
option(QUADTRACK_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(QUADTRACK_BUILD_ORACLE "Build the QP oracle test against Ipopt" ON)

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

# ROS 1 bags (src/ros), from Debian 12's packages (scripts/install-deps.sh installs them):
# the command line reads and writes bags, so they are required. Found by their files, not
# by catkin's CMake configurations, which load ament's and need its Python module in
# whatever python3 is first on PATH. rosbag's headers include pluginlib's, which Debian
# installs in ROS 2's layout (/usr/include/<package>/<package>/...).
find_path(QUADTRACK_ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_path(QUADTRACK_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h)
set(QUADTRACK_ROS_INCLUDE_DIRS ${QUADTRACK_ROSBAG_INCLUDE_DIR})
foreach(_package pluginlib class_loader rcpputils rcutils ament_index_cpp)
  find_path(QUADTRACK_${_package}_INCLUDE_DIR ${_package} PATH_SUFFIXES ${_package})
  list(APPEND QUADTRACK_ROS_INCLUDE_DIRS ${QUADTRACK_${_package}_INCLUDE_DIR})
endforeach()
set(QUADTRACK_ROS_LIBRARIES)
foreach(_library rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
  find_library(QUADTRACK_${_library}_LIBRARY ${_library})
  list(APPEND QUADTRACK_ROS_LIBRARIES ${QUADTRACK_${_library}_LIBRARY})
endforeach()
foreach(_found IN LISTS QUADTRACK_ROS_INCLUDE_DIRS QUADTRACK_ROS_LIBRARIES QUADTRACK_SENSOR_MSGS_INCLUDE_DIR)
  if(NOT _found)
    message(FATAL_ERROR "ROS 1's bag library or messages not found (${_found}): run scripts/install-deps.sh")
  endif()
endforeach()
# The ROS 1 node's inputs and outputs (src/ros/node_io): roscpp, message_filters, tf2_ros and
# the messages it publishes, found the same way. The node and its tests are built when all
# of them are found (scripts/install-deps.sh installs them); their headers are all directly
# under /usr/include.
set(QUADTRACK_ROS_NODE_FOUND ON)
set(QUADTRACK_ROS_NODE_INCLUDE_DIRS)
foreach(_header ros/ros.h message_filters/synchronizer.h tf2_ros/transform_broadcaster.h
                tf2_ros/static_transform_broadcaster.h nav_msgs/Path.h visualization_msgs/MarkerArray.h
                diagnostic_msgs/DiagnosticArray.h rosgraph_msgs/Clock.h tf2_msgs/TFMessage.h)
  string(MAKE_C_IDENTIFIER ${_header} _variable)
  find_path(QUADTRACK_ROS_NODE_${_variable}_DIR ${_header})
  if(QUADTRACK_ROS_NODE_${_variable}_DIR)
    list(APPEND QUADTRACK_ROS_NODE_INCLUDE_DIRS ${QUADTRACK_ROS_NODE_${_variable}_DIR})
  else()
    set(QUADTRACK_ROS_NODE_FOUND OFF)
    message(STATUS "ROS 1 node not built: ${_header} not found (run scripts/install-deps.sh)")
  endif()
endforeach()
list(REMOVE_DUPLICATES QUADTRACK_ROS_NODE_INCLUDE_DIRS)
set(QUADTRACK_ROS_NODE_LIBRARIES)
foreach(_library tf2_ros tf2 message_filters roscpp rosconsole roscpp_serialization rostime cpp_common)
  find_library(QUADTRACK_ROS_NODE_${_library}_LIBRARY ${_library})
  if(QUADTRACK_ROS_NODE_${_library}_LIBRARY)
    list(APPEND QUADTRACK_ROS_NODE_LIBRARIES ${QUADTRACK_ROS_NODE_${_library}_LIBRARY})
  else()
    set(QUADTRACK_ROS_NODE_FOUND OFF)
    message(STATUS "ROS 1 node not built: lib${_library} not found (run scripts/install-deps.sh)")
  endif()
endforeach()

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
