name: x
worlds:
  - generate: {kind: forest, first_seed: 9223372036854775807, count: 2}
