# Case 1 with a short radio range: the UAV hovers as the relay at (4, 0) west of the circle,
# and its radio reaches 7 m (3-D), so the east side of the circle (x > about 10.3 m) is out
# of range.  The UGVs leave the network there (network_disconnected, beta12: B4 -> B2,
# formation broken), meet the cube at (12.75, -0.65) while disconnected (B2 -> B3 -> B2:
# Sec. 5.2.2's detection during navigation), and form again when they come back into range
# (network_connected, beta10: B2 -> B4, keep_formation).  Links lose 5 % of their packets
# (a link drops after 0.1 s without one) and every robot hears its neighbours 0.1 s late.
# tests/test_sim_network.py checks that sequence in the trace.
kind: scenario
name: radio
description: "Case 1 with a 7 m radio: the UGVs leave and re-enter the UAV's range."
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
uav:
  start: [4.0, -4.0, 0.0]
  hover: [4.0, 0.0]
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
comm: {range: 7.0, packet_loss: 0.05, link_timeout: 0.1, latency: 0.1}
