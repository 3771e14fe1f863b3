tracker:
  max_features: 200
estimator:
  window_size: 8
  huber_threshold: 2.0
  estimate_time_offset: true
  max_time_offset_correction_s: 0.02
imu_noise:
  accelerometer_noise_density: 0.01
