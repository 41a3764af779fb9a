# yaml-language-server: $schema=../../../schemas/system.schema.json
#
# The paper's field team with a seventh, deliberately wrong specification H_B4
# (h_b4_broken.yaml): every local supervisor is fine, together they conflict.  Used by
# tests/test_symmetry.py and benchmarks/field_team.py to show that a conflict is found,
# with a shortest witness, at n_ugv = 20 as well.
kind: system
name: field_team_conflict
description: "The field team of Ju & Son plus a broken spec H_B4: the supervisors conflict."
parameters: {n_ugv: 2}
policies: ../../../specs/policies.yaml
instances:
  - {name: uav, model: ../../../models/uav.yaml}
  - {name: "ugv{i}", model: ../../../models/ugv.yaml, count: n_ugv}
shared_events: []
specifications:
  - {name: H_A1, file: ../../../specs/h_a1.yaml, bind: {uav: uav}}
  - {name: H_A2, file: ../../../specs/h_a2.yaml, bind: {uav: uav}}
  - {name: H_A3, file: ../../../specs/h_a3.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B1, file: ../../../specs/h_b1.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B2, file: ../../../specs/h_b2.yaml, bind: {ugv: all}}
  - {name: H_B3, file: ../../../specs/h_b3.yaml, bind: {ugv: all}}
  - {name: H_B4, file: h_b4_broken.yaml, bind: {uav: uav, ugv: all}}
synthesis: {mode: modular}
