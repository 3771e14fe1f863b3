# Stereo-inertial odometry; so far the EuRoC ASL dataset reader and writer, TUM trajectory
# files and trajectory evaluation (ATE, relative error).
quadtrack_add_library(vio
  SOURCES euroc_dataset.cpp trajectory_file.cpp trajectory_alignment.cpp trajectory_evaluation.cpp
  DEPS quadtrack::common opencv_core opencv_imgcodecs fmt::fmt)
