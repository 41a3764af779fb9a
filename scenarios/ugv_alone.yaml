# One UGV alone (models/ugv_team.yaml: no UAV, H_B2 and H_B3 only), with the map given
# in the scenario (map.known: every robot starts holding the cubes' footprints and the
# trunks), so A* plans around the two cubes on the lane from the start.
kind: scenario
name: ugv_alone
description: "One UGV without a UAV drives the lane around two cubes on a given map."
system: ../models/ugv_team.yaml
parameters: {n_ugv: 1}
seed: 4
lidar_noise: 0.01
rates: {physics_hz: 250, control_hz: 50}
world:
  bounds: [0.0, -7.0, 18.0, 7.0]
  orchard:
    rows:
      - {start: [1.0, -6.0], end: [17.0, -6.0], spacing: 4.0}
      - {start: [1.0, 6.0], end: [17.0, 6.0], spacing: 4.0}
  cubes:
    - {center: [7.0, 0.2], size: 0.6}
    - {center: [12.0, -0.3], size: 0.6}
map: {known: true}
robots:
  - {instance: ugv1, start: [2.0, 0.0, 0.0]}
missions:
  - kind: path
    robots: [ugv1]
    path: {kind: straight, start: [3.0, 0.0], end: [16.0, 0.0]}
    speed: 0.4
mission: {max_time: 200.0}
