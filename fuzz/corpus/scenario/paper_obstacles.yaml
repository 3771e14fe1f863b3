# Paper section V-C: indoor tracking with static obstacles on a pre-built map. A wall
# across the room at x = 4.0..4.3 has a hole 1.0 m wide and 0.35 m high at y = -0.5..0.5.
# The UGV (tag centre at 0.2 m) drives through the hole; the UAV (radius 0.2 m) cannot,
# because the hole leaves no height between the floor and the lintel for a 0.4 m sphere,
# and the wall reaches the ceiling. The UAV must go around one end of the wall (1.5 m
# gaps at |y| > 2), losing sight of the target behind the wall for a while. A pillar
# beyond the wall makes the second half of the path an obstacle course too.
version: 1
name: paper_obstacles
duration: 45.0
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
  start: {position: [0.1, 0.0, 0.5], yaw: 0.0}
  radius: 0.2
  limits: {velocity: 2.0, acceleration: 3.0}
target:
  tag: {family: tag36h11, id: 0, size: 0.218}
  height: 0.2
  path:
    speed: 0.17
    waypoints: [[1.5, 0.5], [3.0, 0.0], [6.0, 0.0], [8.0, 0.0]]
tracking:
  offset: [0.0, 0.0, 0.8]
  weights: {tracking: 0.1, length: 0.01}
