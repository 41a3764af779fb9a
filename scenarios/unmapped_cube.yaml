# One UGV without a UAV and without a map drives the lane; a cube stands square on its
# path (issue 26, item 1).  Its lidar sees the cube only in range, the avoidance term meets
# the tracking term head on, and the UGV stops at the minimum of the potential field in
# B3.  Under models/ugv_team.yaml (the paper's G_B alone) it stays there until max_time;
# under models/ugv_team_route.yaml its route-recovery subplant raises `stalled`, the UGV
# replans a detour on the map its lidar has built, goes around and completes
# (tests/test_sim_recovery.py).
kind: scenario
name: unmapped_cube
description: "One UGV, no map, a cube square on its lane: a potential-field minimum and the way out."
system: ../models/ugv_team_route.yaml
parameters: {n_ugv: 1}
seed: 5
lidar_noise: 0.01
rates: {physics_hz: 250, control_hz: 50}
world:
  bounds: [0.0, -4.0, 14.0, 4.0]
  cubes:
    - {center: [7.0, 0.0], size: 0.8}
robots:
  - {instance: ugv1, start: [2.0, 0.0, 0.0]}
missions:
  - kind: path
    robots: [ugv1]
    path: {kind: straight, start: [3.0, 0.0], end: [12.0, 0.0]}
    speed: 0.4
mission: {max_time: 150.0}
