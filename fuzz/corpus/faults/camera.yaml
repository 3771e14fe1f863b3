faults:
  camera:
    drop_probability: 0.1
    blackouts:
      - [12.0, 13.5]
      - [20, 21]
