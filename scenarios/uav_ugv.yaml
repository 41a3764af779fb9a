# One UAV and one UGV (the paper's team with n_ugv = 1), in the robot and mission language:
# the UAV surveys the field and holds a relay point; the UGV drives case 1's circle alone
# (a group of one: no formation neighbour is needed for network.connected).
kind: scenario
name: uav_ugv
description: "One UAV surveys and relays; one UGV drives the circle around three cubes."
system: ../models/field_team.yaml
parameters: {n_ugv: 1}
seed: 2
lidar_noise: 0.01
rates: {physics_hz: 250, control_hz: 50}
world:
  bounds: [0.0, -7.0, 18.0, 7.0]
  orchard:
    rows:
      - {start: [1.0, -6.0], end: [17.0, -6.0], spacing: 4.0}
      - {start: [1.0, 6.0], end: [17.0, 6.0], spacing: 4.0}
  cubes:
    - {center: [12.75, -0.65], size: 0.6}
    - {center: [7.9, 3.0], size: 0.6}
    - {center: [6.1, -2.45], size: 0.6}
robots:
  - {instance: uav, start: [4.0, -4.0, 0.0]}
  - {instance: ugv1, start: [8.6, -4.0, 0.0]}
missions:
  - {kind: survey, robots: [uav], spacing: 5.0, speed: 2.0, hold: [[9.0, 0.0]]}
  - kind: path
    robots: [ugv1]
    path: {kind: circle, center: [9.0, 0.0], radius: 3.5, start_deg: -90.0, direction: ccw}
    speed: 0.4
mission: {max_time: 400.0}
