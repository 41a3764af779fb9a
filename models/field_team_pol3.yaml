# yaml-language-server: $schema=../schemas/system.schema.json
#
# The field team of Ju & Son with POL3 as the paper means it (issue 25): the UAV lands only
# when *all* UGVs have completed their mission.  Same plant as field_team.yaml; two specs
# differ:
#   H_A3 is specs/h_a3_count.yaml: a variable `finished` (range [0, n_ugv]) counts the
#     UGVs that completed, and `land` is allowed only once it reaches n_ugv;
#   H_B1 is replicated per UGV (for_each: ugv, H_B1_ugv1..N): each UGV stays stopped after
#     *its own* completion until the UAV has landed.  With the team-wide H_B1 of
#     field_team.yaml the first completion stops every UGV, so a UGV that had not started
#     could never complete and the counting H_A3 would wait for ever: for n_ugv >= 2 the
#     modular supervisors conflict (docs/paper-models.md, "POL3 with counting").
# Findings (tests/test_data_models.py): K_A3, K_B1_i, K_B2 controllable and nonblocking
# (S = K); K_A1, K_A2 need supcon, K_B3 too for n_ugv >= 2; the supervisors are
# nonconflicting and modular = centralized (n_ugv = 1..3).
kind: system
name: field_team_pol3
description: "Ju & Son's field team with POL3 counted: the UAV lands only after all n_ugv UGVs completed."
parameters: {n_ugv: 2}
policies: ../specs/policies.yaml
instances:
  - {name: uav, model: uav.yaml}
  - {name: "ugv{i}", model: ugv.yaml, count: n_ugv}
shared_events: []
specifications:
  - {name: H_A1, file: ../specs/h_a1.yaml, bind: {uav: uav}}
  - {name: H_A2, file: ../specs/h_a2.yaml, bind: {uav: uav}}
  - {name: H_A3, file: ../specs/h_a3_count.yaml, bind: {uav: uav, ugv: all}}
  - {name: "H_B1_{instance}", file: ../specs/h_b1.yaml, bind: {uav: uav}, for_each: ugv}
  - {name: H_B2, file: ../specs/h_b2.yaml, bind: {ugv: all}}
  - {name: H_B3, file: ../specs/h_b3.yaml, bind: {ugv: all}}
synthesis: {mode: modular}
