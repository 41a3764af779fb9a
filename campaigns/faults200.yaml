# yaml-language-server: $schema=../schemas/campaign.schema.json
# The 200-run campaign of issue 16: the paper's four cases x five fault sets x ten seeds.
# Fault onsets are Poisson (rate per minute) and drawn from each run's seed; every fault
# ends (duration), so a mission that does not complete is explained by its fault log.
kind: campaign
name: faults200
description: "The four paper cases, nominal and under random sensor, radio, motion and sensing/mission faults, ten seeds each."
scenarios: [../scenarios/case1.yaml, ../scenarios/case2.yaml, ../scenarios/case3.yaml,
            ../scenarios/case4.yaml]
seeds: {start: 1, count: 10}
faults:
  - {name: none}
  - name: sensor
    system: ../models/field_team_faults.yaml
    faults:
      - {kind: lidar_failure, robot: ugv1, rate: 0.5, duration: 8.0}
      - {kind: lidar_failure, robot: ugv2, rate: 0.5, duration: 8.0}
  - name: radio
    system: ../models/field_team_faults.yaml
    faults:
      - {kind: link_loss, robot: ugv1, rate: 0.5, duration: 6.0}
      - {kind: link_loss, robot: ugv2, rate: 0.5, duration: 6.0}
      - {kind: partition, robot: uav, rate: 1.0, duration: 2.0}
  - name: motion
    faults:
      - {kind: motor_stuck, robot: ugv1, rate: 0.5, duration: 5.0}
      - {kind: odometry_drift, robot: ugv2, rate: 0.5, duration: 10.0, magnitude: 0.01}
      - {kind: wind_gust, robot: uav, rate: 1.0, duration: 3.0, magnitude: 3.0}
  - name: sensing
    faults:
      - {kind: lidar_noise, robot: all, rate: 2.0, duration: 3.0, magnitude: 0.05}
      - {kind: lidar_dropout, robot: all, rate: 1.0, duration: 0.5}
      - {kind: mission_late, robot: ugv1, rate: 2.0}
