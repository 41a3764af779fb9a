# yaml-language-server: $schema=../schemas/system.schema.json
#
# One UGV of Ju & Son without a UAV (models/ugv_team.yaml: H_B2, H_B3) with route
# recovery (issue 26): its subplant G_R (models/ugv_route.yaml) replans a detour when the
# UGV makes no progress while avoiding; H_R1 keeps it out of formation control meanwhile.
kind: system
name: ugv_team_route
description: "One UGV without a UAV, with route recovery: H_B2, H_B3 and H_R1."
parameters: {n_ugv: 1}
policies: ../specs/policies.yaml
instances:
  - {name: "ugv{i}", model: ugv.yaml, count: n_ugv, group: ugv}
  - {name: "ugv{i}_route", model: ugv_route.yaml, count: n_ugv, group: ugvr}
shared_events: []
specifications:
  - {name: H_B2, file: ../specs/h_b2.yaml, bind: {ugv: ugv}}
  - {name: H_B3, file: ../specs/h_b3.yaml, bind: {ugv: ugv}}
  - {name: "H_R1_{instance}", file: ../specs/h_r1.yaml, bind: {ugvr: "{instance}_route"}, for_each: ugv}
synthesis: {mode: modular}
