# yaml-language-server: $schema=../schemas/system.schema.json
#
# UGVs without a UAV: the paper's two UGV specifications (H_B2: obstacle avoidance first,
# H_B3: the mission life cycle) and none of the UAV's.  With no UAV to survey, the
# scenario gives the team its map (`map: {known: true}`), and no specification makes a
# UGV wait for one.
kind: system
name: ugv_team
description: "n_ugv UGVs of Ju & Son without a UAV: H_B2 and H_B3 only."
parameters: {n_ugv: 1}
policies: ../specs/policies.yaml
instances:
  - {name: "ugv{i}", model: ugv.yaml, count: n_ugv}
shared_events: []
specifications:
  - {name: H_B2, file: ../specs/h_b2.yaml, bind: {ugv: all}}
  - {name: H_B3, file: ../specs/h_b3.yaml, bind: {ugv: all}}
synthesis: {mode: modular}
