# Issue 23's acceptance: every fault kind alone and all of them together, on the paper's two
# experiments, 10 seeds each, the full system (the VIO on the rendered stereo pair, the tag
# detector on the rendered tag camera). The faults strike at the same mission times in every
# run; the drops, spikes, ghosts and jitter are drawn from each run's seed.
#   quadtrack campaign campaigns/faults.yaml -j 2 --out runs/faults
name: faults
time_limit: 900
replays: false
worlds:
  - scenario: paper_open_room
  - scenario: paper_obstacles
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
variants:
  - name: full
    args: [--no-mcap]
faults:
  - name: none
  - name: camera
    faults: {camera: {drop_probability: 0.1, blackouts: [[12.0, 13.5]]}}
  - name: imu
    faults: {imu: {gaps: [[20.0, 20.3]], outlier_probability: 0.001}}
  - name: tag
    faults: {tag: {false_detection_rate: 0.05, occlusions: [[5.0, 7.0]]}}
  - name: vio
    faults: {vio: {resets: [15.0]}}
  - name: clock
    faults: {clock: {jitter_ms: 2.0}}
  - name: all
    faults:
      camera: {drop_probability: 0.1, blackouts: [[12.0, 13.5]]}
      imu: {gaps: [[20.0, 20.3]], outlier_probability: 0.001}
      tag: {false_detection_rate: 0.05, occlusions: [[5.0, 7.0]]}
      vio: {resets: [15.0]}
      clock: {jitter_ms: 2.0}
