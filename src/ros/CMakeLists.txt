# ROS 1 (Debian 12's packages): bag I/O for datasets and recordings, a run's sensors on a
# D435i's topics, and quadtrack_node. Required (the command line reads and writes bags and
# publishes; scripts/install-deps.sh installs it); the core modules never include ROS headers.
#
# The ROS 1 message headers need C++17 (std::allocator<void>::rebind is gone in C++20), so
# the one translation unit that includes them is its own C++17 target behind plain types.
add_library(quadtrack_rosbag_io STATIC rosbag_io.cpp)
set_target_properties(quadtrack_rosbag_io PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON POSITION_INDEPENDENT_CODE ON)
target_include_directories(quadtrack_rosbag_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_include_directories(quadtrack_rosbag_io SYSTEM PRIVATE ${QUADTRACK_ROS_INCLUDE_DIRS})
target_link_libraries(quadtrack_rosbag_io PRIVATE ${QUADTRACK_ROS_LIBRARIES} Eigen3::Eigen quadtrack_build_flags)

# The ROS 1 node's inputs and outputs (node_io.hpp: roscpp, message_filters, tf2_ros behind
# plain types). node_io.cpp is C++17 for the same reason as rosbag_io.cpp; the IMU merger it
# uses is plain C++20.
add_library(quadtrack_imu_merger STATIC imu_merger.cpp)
target_include_directories(quadtrack_imu_merger PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(quadtrack_imu_merger PUBLIC Eigen3::Eigen PRIVATE quadtrack_build_flags)

add_library(quadtrack_node_io STATIC node_io.cpp)
set_target_properties(quadtrack_node_io PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON POSITION_INDEPENDENT_CODE ON)
target_include_directories(quadtrack_node_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_include_directories(quadtrack_node_io SYSTEM PRIVATE ${QUADTRACK_ROS_NODE_INCLUDE_DIRS})
target_link_libraries(quadtrack_node_io PUBLIC quadtrack_imu_merger Eigen3::Eigen
                                        PRIVATE ${QUADTRACK_ROS_NODE_LIBRARIES} Threads::Threads quadtrack_build_flags)

quadtrack_add_library(ros
  SOURCES bag_dataset.cpp run_bag_recorder.cpp run_ros_publisher.cpp
  DEPS quadtrack::system quadtrack::vio quadtrack_rosbag_io quadtrack_node_io opencv_core opencv_imgcodecs opencv_imgproc
       fmt::fmt)

# The node: the tracking stack of `quadtrack run` on a vehicle's topics.
add_executable(quadtrack_node quadtrack_node.cpp)
target_link_libraries(quadtrack_node PRIVATE quadtrack::ros quadtrack_node_io quadtrack::system quadtrack::mavlink quadtrack_build_flags)

# roslaunch finds a node through a package.xml on ROS_PACKAGE_PATH (no catkin workspace):
# the build makes that package in build/ros/quadtrack/ (package.xml, launch/ with the
# launch file and the RViz configuration, and quadtrack_node -> ../../bin/quadtrack_node),
#   ROS_PACKAGE_PATH=build/ros roslaunch quadtrack quadtrack.launch calib:=...
set(QUADTRACK_ROS_PACKAGE_DIR ${CMAKE_BINARY_DIR}/ros/quadtrack)
configure_file(launch/package.xml ${QUADTRACK_ROS_PACKAGE_DIR}/package.xml COPYONLY)
configure_file(launch/quadtrack.launch ${QUADTRACK_ROS_PACKAGE_DIR}/launch/quadtrack.launch COPYONLY)
configure_file(launch/quadtrack.rviz ${QUADTRACK_ROS_PACKAGE_DIR}/launch/quadtrack.rviz COPYONLY)
file(RELATIVE_PATH _node_link ${QUADTRACK_ROS_PACKAGE_DIR} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/quadtrack_node)
file(CREATE_LINK ${_node_link} ${QUADTRACK_ROS_PACKAGE_DIR}/quadtrack_node SYMBOLIC)
