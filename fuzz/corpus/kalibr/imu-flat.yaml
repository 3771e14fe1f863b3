T_i_b:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
accelerometer_noise_density: 0.00147  # m/s²/√Hz
accelerometer_random_walk: 0.0044999999999999997  # m/s³/√Hz
gyroscope_noise_density: 0.00024399999999999999  # rad/s/√Hz
gyroscope_random_walk: 3.0000000000000001e-05  # rad/s²/√Hz
model: calibrated
rostopic: /imu0
time_offset: 0.0
update_rate: 200.0  # Hz
