# The room of paper_obstacles (the wall with the hole, the pillar) as an obstacle course
# for a faster target (issue 6; Fast-Tracker's target moved at 1.3 m/s on average): the
# UGV drives a lap of about 25 m at 2.0 m/s, around the south end of the wall, up past the
# pillar, back around the north end and down to the start, always with room for the UAV
# above it, so that the planner must keep clear of the wall's ends while it keeps up (the
# hole of paper_obstacles, which only the UGV fits through, would make every run a chase
# around the wall).
# Unlike the 1 m/s course, the UGV drives as a real one would at this speed: its corners
# are arcs of 2 m radius (2 m/s² of lateral acceleration; 1 m arcs would need 4 m/s²,
# 0.4 g) and it speeds up and slows down at 1.5 m/s². The legs are long enough for both.
# The UAV starts right above the UGV, facing along its first leg (at these speeds a search
# would never catch up), at a tracking height of 1.5 m, where the tag camera sees
# ±1.5 m × ±1.1 m of floor.
version: 1
name: obstacle_course_2ms
duration: 16.0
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
  start: {position: [1.0, 1.0, 1.7], yaw: -1.5708}
  radius: 0.2
  limits: {velocity: 3.0, acceleration: 4.0}   # a target at 2 m/s needs headroom to catch up
target:
  tag: {family: tag36h11, id: 0, size: 0.218}
  height: 0.2
  path:
    speed: 2.0
    max_turn_rate: 1.0      # corners as arcs of 2 m radius
    max_acceleration: 1.5   # m/s², on the straights
    waypoints: [[1.0, 1.0], [1.0, -2.75], [8.5, -2.75], [8.5, 2.75], [1.0, 2.75], [1.0, -1.0]]
planner:
  # A short horizon: the CTRV prediction is followed only as far as it stays right. Over
  # 3 s a turn in progress predicts a circle and a corner is overshot; at 1 m/s the mean
  # error was 0.92 m with 3 s, 0.17 m with 1.5 s and 0.10 m with 1 s (truth target, seed 1).
  horizon: 1.0
tracking:
  offset: [0.0, 0.0, 1.5]
  weights: {tracking: 0.1, length: 0.01}
