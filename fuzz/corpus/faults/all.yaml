faults:
  camera: {drop_probability: 0.1, blackouts: [[12.0, 13.5]]}
  imu: {gaps: [[20.0, 20.3]], outlier_probability: 0.001}
  tag: {false_detection_rate: 0.05, occlusions: [[5.0, 7.0]]}
  vio: {resets: [15.0]}
  clock: {jitter_ms: 2.0}
