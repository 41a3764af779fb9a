# yaml-language-server: $schema=../schemas/system.schema.json
#
# Two UAVs and two UGV groups (a team of the user's, not the paper's): each UAV surveys one
# half of the field and then relays over it; group A (n_a UGVs) drives a lane in the south
# half, group B (n_b UGVs) one in the north half.  The paper's six specifications are bound
# per pair: UAV 1 with group A, UAV 2 with group B (H_A1/H_A2 per UAV; H_A3 and H_B1 tie
# each UAV to its group; H_B2/H_B3 per group).  A group thus waits for its own UAV's map
# (the maps are merged over the radio anyway) and its UAV lands after the group's first
# UGV finishes (a role bound to a group means "any one of them": counting needs variables).
kind: system
name: two_groups
description: "Two UAVs, each surveying half of the field, and two UGV groups with their own lanes and formations."
parameters: {n_a: 2, n_b: 3}
policies: ../specs/policies.yaml
instances:
  - {name: uav1, model: uav.yaml}
  - {name: uav2, model: uav.yaml}
  - {name: "ugva{i}", model: ugv.yaml, count: n_a, group: ugva}
  - {name: "ugvb{i}", model: ugv.yaml, count: n_b, group: ugvb}
shared_events: []
specifications:
  - {name: H_A1_1, file: ../specs/h_a1.yaml, bind: {uav: uav1}}
  - {name: H_A2_1, file: ../specs/h_a2.yaml, bind: {uav: uav1}}
  - {name: H_A3_1, file: ../specs/h_a3.yaml, bind: {uav: uav1, ugv: ugva}}
  - {name: H_B1_A, file: ../specs/h_b1.yaml, bind: {uav: uav1, ugv: ugva}}
  - {name: H_B2_A, file: ../specs/h_b2.yaml, bind: {ugv: ugva}}
  - {name: H_B3_A, file: ../specs/h_b3.yaml, bind: {ugv: ugva}}
  - {name: H_A1_2, file: ../specs/h_a1.yaml, bind: {uav: uav2}}
  - {name: H_A2_2, file: ../specs/h_a2.yaml, bind: {uav: uav2}}
  - {name: H_A3_2, file: ../specs/h_a3.yaml, bind: {uav: uav2, ugv: ugvb}}
  - {name: H_B1_B, file: ../specs/h_b1.yaml, bind: {uav: uav2, ugv: ugvb}}
  - {name: H_B2_B, file: ../specs/h_b2.yaml, bind: {ugv: ugvb}}
  - {name: H_B3_B, file: ../specs/h_b3.yaml, bind: {ugv: ugvb}}
synthesis: {mode: modular}
