# yaml-language-server: $schema=../schemas/system.schema.json
#
# Ju & Son's field team (models/field_team.yaml: the six specifications of Sec. 4.3) with
# route recovery (issue 26): each UGV has a subplant G_R (models/ugv_route.yaml,
# `ugv{i}_route`, attached to `ugv{i}`) whose uncontrollable `stalled` replans a detour
# when the UGV makes no progress while avoiding, and H_R1 per UGV keeps the detouring UGV
# out of formation control until it has `rejoined` its route.  The paper's G_A, G_B and
# H_A1..H_B3 are unchanged.  H_R1 is copied per UGV (for_each: ugv), each copy bound to the UGV's own subplant
# (ugvr: '{instance}_route'), so any n_ugv loads.
kind: system
name: field_team_route
description: "Ju & Son's field team with route recovery per UGV (stall -> replan -> rejoin) and H_R1."
parameters: {n_ugv: 2}
policies: ../specs/policies.yaml
instances:
  - {name: uav, model: uav.yaml}
  - {name: "ugv{i}", model: ugv.yaml, count: n_ugv, group: ugv}
  - {name: "ugv{i}_route", model: ugv_route.yaml, count: n_ugv, group: ugvr}
shared_events: []
specifications:
  - {name: H_A1, file: ../specs/h_a1.yaml, bind: {uav: uav}}
  - {name: H_A2, file: ../specs/h_a2.yaml, bind: {uav: uav}}
  - {name: H_A3, file: ../specs/h_a3.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B1, file: ../specs/h_b1.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B2, file: ../specs/h_b2.yaml, bind: {ugv: all}}
  - {name: H_B3, file: ../specs/h_b3.yaml, bind: {ugv: all}}
  - {name: "H_R1_{instance}", file: ../specs/h_r1.yaml, bind: {ugvr: "{instance}_route"}, for_each: ugv}
synthesis: {mode: modular}
