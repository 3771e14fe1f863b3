# Issue 23's soak: the open room of paper section V-B, the UGV driving a 10 m rectangle over
# and over at 0.3 m/s (a lap every 33 s, 110 laps in an hour), the UAV on its own VIO.
# bench/soak.sh runs it and samples the process's memory and speed.
version: 1
name: soak_open_room
duration: 3600.0
seed: 1
world:
  bounds: {min: [-1.0, -3.0, 0.0], max: [7.0, 3.0, 2.5]}
  resolution: 0.1
  obstacles: []
uav:
  start: {position: [1.0, 0.5, 0.5], yaw: 0.0}
  radius: 0.2
  limits: {velocity: 2.0, acceleration: 3.0}
target:
  tag: {family: tag36h11, id: 0, size: 0.218}
  height: 0.2
  path:
    speed: 0.3
    waypoints: [[1.5, 0.5], [4.5, 0.5], [4.5, -1.5], [1.5, -1.5]]
    laps: 115
tracking:
  offset: [0.0, 0.0, 0.8]
  weights: {tracking: 0.1, length: 0.01}
