faults: {imu: {gaps: [[20.0, 20.3]], outlier_probability: 0.001}}
