# Issue 17's proof on worlds no one tuned for: 25 generated worlds of each kind, the UGV at
# 0.2-1.5 m/s, the tracking height 0.8-2 m, the rendered tag, truth odometry (so that the
# figures measure planning and perception, not the VIO).
#   quadtrack campaign campaigns/generated_100.yaml -j 2 --out runs/generated_100
name: generated_100
time_limit: 900
worlds:
  - generate: {kind: forest, first_seed: 1, count: 25, speed: [0.2, 1.5], height: [0.8, 2.0]}
  - generate: {kind: walls, first_seed: 1, count: 25, speed: [0.2, 1.5], height: [0.8, 2.0]}
  - generate: {kind: aisles, first_seed: 1, count: 25, speed: [0.2, 1.5], height: [0.8, 2.0]}
  - generate: {kind: room, first_seed: 1, count: 25, speed: [0.2, 1.5], height: [0.8, 2.0]}
variants:
  - name: tag_truth
    args: [--target, tag, --odometry, truth]
