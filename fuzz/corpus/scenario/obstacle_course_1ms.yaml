# The room of paper_obstacles (the wall with the hole, the pillar) as an obstacle course
# for a faster target (issue 6; Fast-Tracker's target moved at 1.3 m/s on average): the
# UGV drives at 1.0 m/s around the south end of the wall, past the pillar, back around
# the north end and home, about 22 m, always with room for the UAV above it, so that the
# planner must keep clear of the obstacles while it keeps up (the hole of paper_obstacles,
# which only the UGV fits through, would make every run a chase around the wall).
# The UAV starts right above the UGV (at these speeds a search would never catch up), at
# a tracking height of 1.5 m, where the tag camera sees ±1.5 m × ±1.1 m of floor.
version: 1
name: obstacle_course_1ms
duration: 26.0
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
  start: {position: [1.5, 0.5, 1.7], yaw: 0.0}
  radius: 0.2
  limits: {velocity: 2.0, acceleration: 3.0}
target:
  tag: {family: tag36h11, id: 0, size: 0.218}
  height: 0.2
  path:
    speed: 1.0
    waypoints: [[1.5, 0.5], [3.0, -2.7], [5.2, -2.7], [6.0, 0.0], [8.2, 0.0], [8.5, 2.7], [5.0, 2.75],
                [2.0, 2.5], [1.0, 0.5]]
planner:
  # A short horizon: the CTRV prediction is followed only as far as it stays right. Over
  # 3 s a turn in progress predicts a circle and a corner is overshot; at 1 m/s the mean
  # error was 0.92 m with 3 s, 0.17 m with 1.5 s and 0.10 m with 1 s (truth target, seed 1).
  horizon: 1.0
tracking:
  offset: [0.0, 0.0, 1.5]
  weights: {tracking: 0.1, length: 0.01}
