# The closed loop that wires the modules (design: system): the simulator, target
# estimation, planner and controller on one clock, and the run's recording, metrics and
# figures.
quadtrack_add_library(system
  SOURCES loop_options.cpp odometry.cpp pursuit_state_machine.cpp planning_map.cpp tracking_horizon.cpp run_metrics.cpp run_plots.cpp rig_cameras.cpp run_mcap.cpp run_recorder.cpp camera_image_recorder.cpp fault_injector.cpp search_sweep.cpp sim_setup.cpp target_path.cpp tracking_core.cpp tracking_loop.cpp simulated_vehicle.cpp vio_odometry.cpp
  DEPS quadtrack::control quadtrack::plot quadtrack::planning quadtrack::target quadtrack::sim quadtrack::scenario
       quadtrack::map quadtrack::vio quadtrack::mcap opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
quadtrack_unity(quadtrack_system)
