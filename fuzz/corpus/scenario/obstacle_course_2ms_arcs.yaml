# Issue 17's hard case: the 1 m/s obstacle course's own route (around the south end of the
# wall, past the pillar, back around the north end and home) driven at 2.0 m/s, its corners
# as arcs of 1.3 m (turn rate 1.54 rad/s: 3.1 m/s² of lateral acceleration) and 1.5 m/s² of
# acceleration on the straights. obstacle_course_2ms had to leave this route for a lap with
# 2 m arcs; this one keeps it. No planner settings: the tracker must manage with its
# defaults. The UAV starts right above the UGV, facing along its first leg, 1.5 m above it.
version: 1
name: obstacle_course_2ms_arcs
duration: 18.0
seed: 1
world:
  bounds: {min: [-1.0, -3.5, 0.0], max: [10.0, 3.5, 2.5]}
  resolution: 0.1
  obstacles:
    - {min: [4.0, -2.0, 0.0], max: [4.3, -0.5, 2.5]}
    - {min: [4.0, 0.5, 0.0], max: [4.3, 2.0, 2.5]}
    - {min: [4.0, -0.5, 0.35], max: [4.3, 0.5, 2.5]}
    - {min: [6.6, 0.9, 0.0], max: [7.1, 1.4, 2.5]}
uav:
  start: {position: [1.5, 0.5, 1.7], yaw: -1.13}
  radius: 0.2
  limits: {velocity: 3.0, acceleration: 4.0}
target:
  tag: {family: tag36h11, id: 0, size: 0.218}
  height: 0.2
  path:
    speed: 2.0
    max_turn_rate: 1.54
    max_acceleration: 1.5
    waypoints: [[1.5, 0.5], [3.0, -2.7], [5.2, -2.7], [6.0, 0.0], [8.2, 0.0], [8.5, 2.7], [5.0, 2.75],
                [2.0, 2.5], [1.0, 0.5]]
tracking:
  offset: [0.0, 0.0, 1.5]
  weights: {tracking: 0.1, length: 0.01}
