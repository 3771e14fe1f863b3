%YAML:1.0
sensor_type: imu
comment: quadtrack simulated IMU (BMI055-class densities)
T_BS:
  cols: 4
  rows: 4
  data: [1, 0, 0, 0,
         0, 1, 0, 0,
         0, 0, 1, 0,
         0, 0, 0, 1]
rate_hz: 200
gyroscope_noise_density: 0.00024399999999999999     # [ rad / s / sqrt(Hz) ]
gyroscope_random_walk: 3.0000000000000001e-05       # [ rad / s^2 / sqrt(Hz) ]
accelerometer_noise_density: 0.00147 # [ m / s^2 / sqrt(Hz) ]
accelerometer_random_walk: 0.0044999999999999997   # [ m / s^3 / sqrt(Hz) ]
