# Stereo-inertial odometry: EuRoC ASL datasets, TUM trajectories and their evaluation,
# feature tracking, IMU preintegration and the sliding-window estimator.
quadtrack_add_library(vio
  SOURCES
    euroc_dataset.cpp
    kalibr_calibration.cpp
    trajectory_file.cpp
    trajectory_alignment.cpp
    trajectory_evaluation.cpp
    feature_tracker.cpp
    stereo_triangulation.cpp
    imu_preintegration.cpp
    pose_manifold.cpp
    imu_factor.cpp
    reprojection_factor.cpp
    marginalization.cpp
    stationary_initializer.cpp
    stereo_inertial_initializer.cpp
    sliding_window_estimator.cpp
    stereo_inertial_odometry.cpp
    imu_propagator.cpp
    imu_spike_filter.cpp
    vio_config.cpp
  DEPS quadtrack::common opencv_core opencv_imgcodecs opencv_imgproc opencv_video opencv_features2d opencv_calib3d
       Ceres::ceres fmt::fmt)
