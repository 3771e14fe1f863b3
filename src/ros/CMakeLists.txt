# ROS 1 (Debian 12's packages): bag I/O for datasets and recordings. Built when the rosbag
# library is found; the core modules never include ROS headers.
#
# The ROS 1 message headers need C++17 (std::allocator<void>::rebind is gone in C++20), so
# the one translation unit that includes them is its own C++17 target behind plain types.
add_library(quadtrack_rosbag_io STATIC rosbag_io.cpp)
set_target_properties(quadtrack_rosbag_io PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON POSITION_INDEPENDENT_CODE ON)
target_include_directories(quadtrack_rosbag_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_include_directories(quadtrack_rosbag_io SYSTEM PRIVATE ${QUADTRACK_ROS_INCLUDE_DIRS})
target_link_libraries(quadtrack_rosbag_io PRIVATE ${QUADTRACK_ROS_LIBRARIES} quadtrack_build_flags)

quadtrack_add_library(ros
  SOURCES bag_dataset.cpp run_bag_recorder.cpp
  DEPS quadtrack::system quadtrack::vio quadtrack_rosbag_io opencv_core opencv_imgcodecs opencv_imgproc fmt::fmt)
