<launch>
  <!-- quadtrack_node on a RealSense D435i (realsense2_camera's topic names), on a bag, or on
       the simulator's ROS output (quadtrack run, option ros). With the package the build
       makes in build/ros/quadtrack:
         ROS_PACKAGE_PATH=build/ros roslaunch quadtrack quadtrack.launch calib:=camchain-imucam.yaml imu_calib:=imu.yaml
         ROS_PACKAGE_PATH=build/ros roslaunch quadtrack quadtrack.launch calib:=... bag:=$PWD/flight.bag rviz:=true
       The node's outputs are under its name: /quadtrack/odometry, /quadtrack/target, ... -->

  <!-- Calibration (Kalibr files) and what the node runs on. -->
  <arg name="calib" doc="Kalibr camchain-imucam.yaml: cam0 and cam1 the stereo pair, cam2 (optional) the tag camera"/>
  <arg name="scenario" default="paper_obstacles" doc="scenario file or built-in name: the map, the tag, the tracking offset, the limits"/>
  <arg name="imu_calib" default="" doc="Kalibr imu.yaml: the IMU's noise densities and random walks"/>
  <arg name="node_args" default="" doc="further command-line arguments of quadtrack_node"/>
  <arg name="mavlink" default="" doc="the flight controller's MAVLink link, e.g. udpin://:14540 (empty: none): offboard setpoints, external vision"/>
  <arg name="mavlink_arm" default="false" doc="arm the vehicle once it is in OFFBOARD (false: a pilot arms)"/>
  <arg name="mavlink_tlog" default="" doc="log that link to this .tlog (an absolute path; empty: no log)"/>

  <!-- Input topics. -->
  <arg name="cam0" default="/camera/infra1/image_rect_raw"/>
  <arg name="cam1" default="/camera/infra2/image_rect_raw"/>
  <arg name="cam0_info" default="/camera/infra1/camera_info"/>
  <arg name="cam1_info" default="/camera/infra2/camera_info"/>
  <arg name="color" default="/camera/color/image_raw" doc="the tag camera's image (empty: none)"/>
  <arg name="color_info" default="/camera/color/camera_info"/>
  <arg name="imu_input" default="united" doc="united: one sensor_msgs/Imu topic; separate: accel and gyro topics, merged"/>
  <arg name="imu" default="/camera/imu"/>
  <arg name="accel" default="/camera/accel/sample"/>
  <arg name="gyro" default="/camera/gyro/sample"/>
  <arg name="image_queue" default="20"/>
  <arg name="imu_queue" default="400"/>

  <!-- A bag to play instead of live sensors (an absolute path), with its clock. -->
  <arg name="bag" default=""/>
  <arg name="bag_rate" default="1"/>
  <arg name="bag_args" default="" doc="further arguments of rosbag play, e.g. topic remappings /cam0/image_raw:=/camera/infra1/image_rect_raw"/>
  <arg name="exit_after_bag" default="true" doc="end the launch when the bag has played"/>
  <arg name="use_sim_time" default="$(eval arg('bag') != '')" doc="follow /clock (the bag's, or the simulator's)"/>
  <arg name="record" default="" doc="record the node's outputs into this bag (an absolute path)"/>
  <arg name="rviz" default="false"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>

  <node pkg="quadtrack" type="quadtrack_node" name="quadtrack" output="screen" required="true" args="$(arg node_args)">
    <param name="calib" value="$(arg calib)"/>
    <param name="scenario" value="$(arg scenario)"/>
    <param name="imu_calib" value="$(arg imu_calib)"/>
    <param name="mavlink" value="$(arg mavlink)"/>
    <param name="mavlink_tlog" value="$(arg mavlink_tlog)"/>
    <param name="mavlink_arm" value="$(arg mavlink_arm)"/>
    <param name="cam0_topic" value="$(arg cam0)"/>
    <param name="cam1_topic" value="$(arg cam1)"/>
    <param name="cam0_info_topic" value="$(arg cam0_info)"/>
    <param name="cam1_info_topic" value="$(arg cam1_info)"/>
    <param name="color_topic" value="$(arg color)"/>
    <param name="color_info_topic" value="$(arg color_info)"/>
    <param name="imu_input" value="$(arg imu_input)"/>
    <param name="imu_topic" value="$(arg imu)"/>
    <param name="accel_topic" value="$(arg accel)"/>
    <param name="gyro_topic" value="$(arg gyro)"/>
    <param name="image_queue" value="$(arg image_queue)"/>
    <param name="imu_queue" value="$(arg imu_queue)"/>
  </node>

  <!-- rosbag's C++ programs (/usr/lib/rosbag/play and record): they stop cleanly on SIGINT. -->
  <node if="$(eval arg('bag') != '')" pkg="rosbag" type="play" name="play" output="log"
        required="$(arg exit_after_bag)" args="--clock -q -d 1 -r $(arg bag_rate) $(arg bag) $(arg bag_args)"/>
  <node if="$(eval arg('record') != '')" pkg="rosbag" type="record" name="record" output="log"
        args="-O $(arg record) /quadtrack/odometry /quadtrack/odometry/imu_rate /quadtrack/target /quadtrack/target/prediction /quadtrack/trajectory /quadtrack/corridor /quadtrack/map /quadtrack/status /tf /tf_static"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find quadtrack)/launch/quadtrack.rviz"/>
</launch>
