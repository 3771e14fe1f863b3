# The outer control loop: the flatness-based geometric tracking controller and the paper's
# PD yaw controller. Only common and Eigen: the system layer copies the ControlCommand into
# the simulator's (or a flight stack's) attitude setpoint.
quadtrack_add_library(control
  SOURCES geometric_controller.cpp yaw_controller.cpp reference_follower.cpp
  DEPS quadtrack::common)
