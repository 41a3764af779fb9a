# POL3 as the paper means it (issue 25): "when the UGVs complete their mission, the UAV
# lands", with one UGV held up.  Two UGVs drive lanes of their own (a group of one each,
# no formation): ugv1 a short lane that it completes first, ugv2 a lane three times as
# long with a cube on it, around which it avoids (B3).  Under models/field_team_pol3.yaml
# (H_A3 counts the finished UGVs) the UAV hovers at its relay point until ugv2 has
# finished too, then lands; tests/test_sim_teams.py reads this in the trace, and runs the
# same scenario under models/field_team.yaml, where the UAV lands after ugv1 alone.
kind: scenario
name: pol3_held_up
description: "POL3 counted: the UAV waits, hovering, for the UGV held up on the longer lane."
system: ../models/field_team_pol3.yaml
parameters: {n_ugv: 2}
seed: 3
lidar_noise: 0.01
rates: {physics_hz: 250, control_hz: 50}
world:
  bounds: [0.0, -7.0, 22.0, 7.0]
  cubes:
    - {center: [12.0, 2.0], size: 0.6}
robots:
  - {instance: uav, start: [2.0, 0.0, 0.0]}
  - {instance: ugv1, start: [2.0, -2.0, 0.0]}
  - {instance: ugv2, start: [2.0, 2.0, 0.0]}
missions:
  - {kind: survey, robots: [uav], spacing: 5.0, speed: 2.0, hold: [[10.0, 0.0]]}
  - kind: path
    robots: [ugv1]
    path: {kind: straight, start: [3.0, -2.0], end: [8.0, -2.0]}
    speed: 0.4
  - kind: path
    robots: [ugv2]
    path: {kind: straight, start: [3.0, 2.0], end: [19.0, 2.0]}
    speed: 0.4
mission: {max_time: 300.0}
