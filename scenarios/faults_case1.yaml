# Case 1 of Ju & Son (Sec. 5.1.2) with injected faults (issue 16): the team of
# models/field_team_faults.yaml (a fault subplant per UGV, H_F1_i/H_F2_i).  ugv1's lidar
# fails at 45 s for good (sensor_fault, an uncontrollable event of its fault subplant):
# ugv1 stops (its controller runs no term without a lidar) and S_F1_1 disables its motion
# commands; the mission cannot complete, the team comes to rest and the run ends
# "stalled" (summary.json: mission_complete false, end_reason) with 0 violations.
kind: scenario
name: faults_case1
description: "Case 1 with a lidar failure of ugv1 at 45 s, a wind gust on the UAV and a partition and odometry drift (issue 16)."
system: ../models/field_team_faults.yaml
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
faults:
  - {kind: lidar_failure, robot: ugv1, at: 45.0}
  - {kind: wind_gust, robot: uav, at: 10.0, duration: 3.0, magnitude: 4.0}
  - {kind: partition, robot: ugv2, at: 60.0, duration: 2.0}
  - {kind: odometry_drift, robot: ugv2, at: 30.0, duration: 10.0, magnitude: 0.01}
