# Case 3 of Ju & Son, Sec. 5.1.2: straight path WITH obstacles.
# One UAV (uav) surveys the orchard and builds the occupancy map; it then hovers over the
# field as the map/mission relay; two UGVs (ugv1, ugv2) drive the straight lane in column
# formation (D_f = 1 m) on the path A* repaired around the mapped cubes.
kind: scenario
name: case3
description: "Straight path along the orchard lane with obstacles (three cubes)."
system: ../models/field_team.yaml
parameters: {n_ugv: 2}
seed: 3
lidar_noise: 0.01        # std. dev. of lidar range noise (m), drawn from the seeded generator
rates: {physics_hz: 250, control_hz: 50}
world:
  bounds: [0.0, -7.0, 18.0, 7.0]
  orchard:
    rows:
      - {start: [1.0, -6.0], end: [17.0, -6.0], spacing: 4.0}
      - {start: [1.0, 6.0], end: [17.0, 6.0], spacing: 4.0}
  cubes:
    - {center: [6.0, 0.25], size: 0.6}
    - {center: [10.0, -0.3], size: 0.6}
    - {center: [14.0, 0.25], size: 0.6}
uav:
  start: [1.0, -3.0, 0.0]
  hover: [9.0, 0.0]
  speed: 2.0
  survey_spacing: 5.0
ugvs:
  - {instance: ugv1, start: [2.6, 0.0, 0.0]}
  - {instance: ugv2, start: [0.9, -1.1, 0.0]}
mission:
  path: {kind: straight, start: [3.0, 0.0], end: [17.0, 0.0]}
  ugv_speed: 0.4
  max_time: 400.0
