name: every_key
time_limit: 60
plots: true
replays: false
worlds:
  - generate: {kind: forest, first_seed: 1, count: 2, speed: [0.2, 1.5], height: [0.8, 2.0]}
  - generate: {kind: room, first_seed: 7, count: 1}
  - scenario: paper_open_room
seeds: [1, 2]
variants:
  - name: truth
    args: [--target, truth, --odometry, truth]
  - name: other
    binary: ../build-before/bin/quadtrack
faults:
  - name: none
  - name: camera
    faults: {camera: {drop_probability: 0.1, blackouts: [[12.0, 13.5]]}}
