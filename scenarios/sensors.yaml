# The paper's team plus two ground sensor stations (models/sensor_team: a robot of a third
# kind, on `static` bodies).  The stations take part in the supervisors' decisions: S_C1
# holds the UGVs' start until a station has uploaded fresh soil data, S_C2 keeps the
# stations from sampling while a UGV is on the road.  Layout of case 2 (circle, no cubes).
kind: scenario
name: sensors
description: "1 UAV, 2 UGVs and 2 ground sensor stations whose data the UGVs wait for."
system: ../models/sensor_team/team.yaml
parameters: {n_ugv: 2, n_sensor: 2}
seed: 6
lidar_noise: 0.01
rates: {physics_hz: 250, control_hz: 50}
world:
  bounds: [0.0, -7.0, 18.0, 7.0]
  orchard:
    rows:
      - {start: [1.0, -6.0], end: [17.0, -6.0], spacing: 4.0}
      - {start: [1.0, 6.0], end: [17.0, 6.0], spacing: 4.0}
robots:
  - {instance: uav, start: [4.0, -4.0, 0.0]}
  - {instance: ugv1, start: [8.6, -4.0, 0.0]}
  - {instance: ugv2, start: [6.9, -5.1, 0.0]}
  - {instance: sensor1, body: static, start: [3.0, 3.0, 0.0]}
  - {instance: sensor2, body: static, start: [15.0, 3.0, 0.0]}
missions:
  - {kind: survey, robots: [uav], spacing: 5.0, speed: 2.0, hold: [[9.0, 0.0]]}
  - kind: path
    robots: [ugv1, ugv2]
    path: {kind: circle, center: [9.0, 0.0], radius: 3.5, start_deg: -90.0, direction: ccw}
    speed: 0.4
mission: {max_time: 400.0}
