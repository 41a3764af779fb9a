# Case 1 with a mast: a 5 m tall obstacle 1.1 m beside the UAV's survey line y = 0.5, so the UAV
# meets an obstacle in flight (A4 -> A5 -> A4: detect_obstacle, keep_avoiding, detect_free; POL8
# for the UAV, S_A2) and the UGVs meet the three cubes of case 1.
# One UAV (uav) surveys the orchard and builds the occupancy map; it then hovers over the
# field as the map/mission relay; two UGVs (ugv1, ugv2) drive the circle in column
# formation (D_f = 1 m) on the path A* repaired around the mapped cubes.
kind: scenario
name: mast
description: "Case 1 plus a mast in the UAV's survey path."
system: ../models/field_team.yaml
parameters: {n_ugv: 2}
seed: 1
lidar_noise: 0.01        # std. dev. of lidar range noise (m), drawn from the seeded generator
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
    - {center: [15.0, 1.6], size: 0.4, height: 5.0}   # the mast, 1.1 m beside the survey line
uav:
  start: [4.0, -4.0, 0.0]
  hover: [9.0, 0.0]
  speed: 2.0
  survey_spacing: 5.0
ugvs:
  - {instance: ugv1, start: [8.6, -4.0, 0.0]}
  - {instance: ugv2, start: [6.9, -5.1, 0.0]}
mission:
  path: {kind: circle, center: [9.0, 0.0], radius: 3.5, start_deg: -90.0, direction: ccw}
  ugv_speed: 0.4
  lead_in: 1.0
  max_time: 400.0
