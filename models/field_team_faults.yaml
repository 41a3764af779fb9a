# yaml-language-server: $schema=../schemas/system.schema.json
#
# The field team of models/field_team.yaml with one fault subplant F_B per UGV (issue 16):
# G_plant = G_A || G_B^1..N || F_B^1..N.  G_A and G_B are unchanged -- the Sec. 4.4 findings
# of models/field_team.yaml (tests/test_paper_models.py) hold as the paper gives them -- and
# the two failures (lidar failure, lost radio link) are uncontrollable events of the new
# components `ugv{i}_faults`, each attached to the UGV its name starts with.
#
# Ten specifications: the paper's six and, per UGV i (written out for n_ugv = 2: the model
# language replicates a spec over one role, not over pairs of instances),
#   H_F1_i (POL11): while UGV i's lidar is failed it gets no motion command;
#   H_F2_i (POL12): while UGV i's link is lost it gets no motion command.
# Algorithm 1 picks the components that share events with each: H_F*_i -> G_B^i || F_B^i
# (16 states); the paper's six keep their G_sub, so their supervisors are the same automata
# as in models/field_team.yaml.
# Check with: hshc synth models/field_team_faults.yaml --out out_faults/
kind: system
name: field_team_faults
description: "Ju & Son's field team with a fault subplant per UGV (lidar failure, lost link) and the safe-reaction specifications H_F1, H_F2."
parameters: {n_ugv: 2}  # the H_F specs below name ugv1, ugv2
policies: ../specs/fault_policies.yaml
instances:
  - {name: uav, model: uav.yaml}
  - {name: "ugv{i}", model: ugv.yaml, count: n_ugv, group: ugv}
  - {name: "ugv{i}_faults", model: ugv_faults.yaml, count: n_ugv, group: ugvf}
shared_events: []
specifications:
  - {name: H_A1, file: ../specs/h_a1.yaml, bind: {uav: uav}}
  - {name: H_A2, file: ../specs/h_a2.yaml, bind: {uav: uav}}
  - {name: H_A3, file: ../specs/h_a3.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B1, file: ../specs/h_b1.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B2, file: ../specs/h_b2.yaml, bind: {ugv: all}}
  - {name: H_B3, file: ../specs/h_b3.yaml, bind: {ugv: all}}
  # one copy per UGV and its own fault subplant, written out for the paper's two UGVs
  - {name: H_F1_1, file: ../specs/h_f1.yaml, bind: {ugv: ugv1, ugvf: ugv1_faults}}
  - {name: H_F1_2, file: ../specs/h_f1.yaml, bind: {ugv: ugv2, ugvf: ugv2_faults}}
  - {name: H_F2_1, file: ../specs/h_f2.yaml, bind: {ugv: ugv1, ugvf: ugv1_faults}}
  - {name: H_F2_2, file: ../specs/h_f2.yaml, bind: {ugv: ugv2, ugvf: ugv2_faults}}
synthesis: {mode: modular}
