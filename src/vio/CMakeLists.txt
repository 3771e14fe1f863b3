# Stereo-inertial odometry; so far the EuRoC ASL dataset reader and writer.
quadtrack_add_library(vio
  SOURCES euroc_dataset.cpp
  DEPS quadtrack::common opencv_core opencv_imgcodecs fmt::fmt)
