# The worlds the tracker's changes for issue 17 were developed on: seeds 1-5 of each kind
# (the first 20 of generated_100). Seeds 6-25 were held out; report both.
name: generated_tuning
time_limit: 900
worlds:
  - generate: {kind: forest, first_seed: 1, count: 5, speed: [0.2, 1.5], height: [0.8, 2.0]}
  - generate: {kind: walls, first_seed: 1, count: 5, speed: [0.2, 1.5], height: [0.8, 2.0]}
  - generate: {kind: aisles, first_seed: 1, count: 5, speed: [0.2, 1.5], height: [0.8, 2.0]}
  - generate: {kind: room, first_seed: 1, count: 5, speed: [0.2, 1.5], height: [0.8, 2.0]}
variants:
  - name: tag_truth
    args: [--target, tag, --odometry, truth]
