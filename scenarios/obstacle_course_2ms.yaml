# The obstacle course of paper_obstacles with a faster target (issue 6: Fast-Tracker's
# target moved at 1.3 m/s on average): the UGV drives at 2.0 m/s through the hole in the
# wall (where the UAV must go around the wall's end and loses sight of it), past the
# pillar, back around the wall's right end and through the hole once more, about 25 m.
# The UAV starts right above the UGV: at these speeds a search would never catch up.
version: 1
name: obstacle_course_2ms
duration: 18.0
seed: 1
world:
  bounds: {min: [-1.0, -3.5, 0.0], max: [10.0, 3.5, 2.5]}
  resolution: 0.1
  obstacles:
    - {min: [4.0, -2.0, 0.0], max: [4.3, -0.5, 2.5]}   # wall, right of the hole
    - {min: [4.0, 0.5, 0.0], max: [4.3, 2.0, 2.5]}     # wall, left of the hole
    - {min: [4.0, -0.5, 0.35], max: [4.3, 0.5, 2.5]}   # lintel above the hole
    - {min: [6.6, 0.9, 0.0], max: [7.1, 1.4, 2.5]}     # pillar
uav:
  start: {position: [1.5, 0.5, 1.7], yaw: 0.0}   # at the tracking offset above the UGV: the tag in view
  radius: 0.2
  limits: {velocity: 3.0, acceleration: 4.0}   # a target at 2 m/s needs headroom to catch up
target:
  tag: {family: tag36h11, id: 0, size: 0.218}
  height: 0.2
  path:
    speed: 2.0
    waypoints: [[1.5, 0.5], [3.0, 0.0], [6.0, 0.0], [8.0, 0.0], [8.5, -2.5], [5.5, -2.8], [2.0, -2.5],
                [1.0, 0.0], [3.0, 0.0], [6.0, 0.0], [8.0, 0.5]]
tracking:
  offset: [0.0, 0.0, 1.5]      # higher than the paper's 0.8 m: the camera sees ±1.5 m × ±1.1 m of floor
  weights: {tracking: 0.1, length: 0.01}
