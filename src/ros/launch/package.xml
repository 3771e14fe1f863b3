<?xml version="1.0"?>
<!-- quadtrack as a ROS 1 package for roslaunch, without a catkin workspace: the build copies
     this file, launch/ and a link to bin/quadtrack_node into build/ros/quadtrack/; put
     build/ros on ROS_PACKAGE_PATH. -->
<package format="2">
  <name>quadtrack</name>
  <version>0.1.0</version>
  <description>quadtrack_node: stereo-inertial odometry, AprilTag target tracking and planning on a RealSense D435i's topics</description>
  <maintainer email="quadtrack@example.invalid">quadtrack</maintainer>
  <license>unspecified</license>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
</package>
