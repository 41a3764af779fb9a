# Two UAVs and two UGV groups (models/two_groups.yaml): a team of the user's own, run with
# the robot and mission language.  uav1 and uav2 survey the south and the north half of
# the field (one survey mission split in two strips) and then hold their relay points;
# group A (ugva1, ugva2) drives the south lane in a column, group B (ugvb1..3) the north
# lane in a column, each around the cube on its lane on the route A* plans on the map its
# UAV made.  Nothing in the code knows this team: robots, bodies and missions are data.
kind: scenario
name: two_groups
description: "Two UAVs survey halves of the field; two UGV groups drive their own lanes in formation."
system: ../models/two_groups.yaml
parameters: {n_a: 2, n_b: 3}
seed: 7
lidar_noise: 0.01
rates: {physics_hz: 250, control_hz: 50}
world:
  bounds: [0.0, -8.0, 22.0, 8.0]
  orchard:
    rows:
      - {start: [1.0, -7.2], end: [21.0, -7.2], spacing: 5.0}
      - {start: [1.0, 7.2], end: [21.0, 7.2], spacing: 5.0}
  cubes:
    - {center: [11.0, -3.7], size: 0.6}
    - {center: [12.0, 4.3], size: 0.6}
comm: {range: 25.0, formation_range: 1.5}
robots:
  - {instance: uav1, body: quadrotor, start: [1.0, -6.0, 0.0]}
  - {instance: uav2, body: quadrotor, start: [1.0, 6.0, 0.0]}
  - {instance: ugva1, body: unicycle, start: [3.6, -4.0, 0.0]}
  - {instance: ugva2, body: unicycle, start: [2.0, -4.0, 0.0]}
  - {instance: ugvb1, body: unicycle, start: [4.6, 4.0, 0.0]}
  - {instance: ugvb2, body: unicycle, start: [3.0, 4.0, 0.0]}
  - {instance: ugvb3, body: unicycle, start: [1.4, 4.0, 0.0]}
missions:
  - {kind: survey, robots: [uav1, uav2], spacing: 4.0, speed: 2.0, hold: [[11.0, -1.5], [11.0, 1.5]]}
  - kind: path
    robots: [ugva1, ugva2]
    path: {kind: straight, start: [5.0, -4.0], end: [19.0, -4.0]}
    speed: 0.4
    formation: {shape: column}
  - kind: path
    robots: [ugvb1, ugvb2, ugvb3]
    path: {kind: straight, start: [6.0, 4.0], end: [19.0, 4.0]}
    speed: 0.4
    formation: {shape: column}
mission: {max_time: 400.0}
