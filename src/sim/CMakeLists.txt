# The simulator: dynamics and IMU (quadrotor, ugv, imu, collision, excitation) and the
# camera renderer (render_world, renderer, texture). apriltag only for the tag's code bits.
quadtrack_add_library(sim
  SOURCES quadrotor.cpp attitude_controller.cpp ugv.cpp imu_model.cpp collision.cpp excitation_trajectory.cpp
          render_world.cpp renderer.cpp texture.cpp rotor_vibration.cpp
  DEPS quadtrack::common apriltag::apriltag)
