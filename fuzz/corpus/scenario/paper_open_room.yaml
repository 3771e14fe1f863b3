# Paper section V-B: indoor tracking without obstacles. The UAV starts at (0.1, 0.0, 0.5),
# the UGV starts at (1.5, 0.5) with its tag 0.2 m above the floor and drives at 0.17 m/s
# on a path with two turns, so that the CTRV model of eq. (2) is exercised on its straight
# parts and departs from reality at the corners.
version: 1
name: paper_open_room
duration: 40.0
seed: 1
world:
  bounds: {min: [-1.0, -3.0, 0.0], max: [7.0, 3.0, 2.5]}
  resolution: 0.1
  obstacles: []
uav:
  start: {position: [0.1, 0.0, 0.5], yaw: 0.0}
  radius: 0.2
  limits: {velocity: 2.0, acceleration: 3.0}
target:
  tag: {family: tag36h11, id: 0, size: 0.218}
  height: 0.2
  path:
    speed: 0.17
    waypoints: [[1.5, 0.5], [3.5, 0.5], [4.5, -0.5], [4.5, -1.5], [3.0, -2.0]]
tracking:
  offset: [0.0, 0.0, 0.8]
  weights: {tracking: 0.1, length: 0.01}
