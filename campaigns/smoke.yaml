# yaml-language-server: $schema=../schemas/campaign.schema.json
# A small campaign (issue 16): case 1 and case 3 with and without faults, 2 seeds, short runs.
kind: campaign
name: smoke
description: "Case 1 and 3, nominal and with a lidar failure / noise burst, two seeds, 60 s each."
scenarios: [../scenarios/case1.yaml, ../scenarios/case3.yaml]
seeds: {start: 1, count: 2}
max_time: 60.0
faults:
  - {name: none}
  - name: lidar_failure
    system: ../models/field_team_faults.yaml
    faults:
      - {kind: lidar_failure, robot: ugv1, rate: 1.0}
      - {kind: lidar_noise, robot: all, rate: 2.0, duration: 3.0, magnitude: 0.05}
