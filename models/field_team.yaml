# yaml-language-server: $schema=../schemas/system.schema.json
#
# The field team of Ju & Son, Sec. 4.2 and 4.4: G_plant = G_A || G_B^1 || G_B^2 -- one UAV and
# n_ugv UGVs (the paper: 2; any n_ugv >= 1 loads; the Sec. 4.4 findings are pinned for 2 and 4
# in tests/test_paper_models.py).  Instances are independent: no shared events, every event
# is renamed instance.event (uav.take_off, ugv2.detect_obstacle), so G_plant is the shuffle
# product (5 * 4^n states).
#
# Six specifications H_A1..H_B3 (Sec. 4.3).  A UGV specification covers all UGVs of the team
# by role binding: `ugv: all` binds role ugv to the group ugv = ugv1..ugvN and every
# transition on ugv.x becomes one transition per UGV (same source and target), i.e. one
# automaton whose state is the team's.  This keeps exactly six specifications and six
# modular supervisors, as in the paper.
#
# Synthesis (Algorithm 1): for each K_i = H_i || G_sub,i, G_sub,i is the composition of the
# components that share events with H_i:
#   H_A1, H_A2 -> G_A;  H_A3, H_B1 -> G_A || G_B^1..N;  H_B2, H_B3 -> G_B^1..N.
# K_A3, K_B1, K_B2 are controllable and nonblocking (S = K); K_A1, K_A2, K_B3 are not
# (S = supcon); the six supervisors are nonconflicting and their conjunction with G_plant
# has the language of supcon(G_plant, K_1 ^ ... ^ K_6).  See docs/paper-models.md.
kind: system
name: field_team
description: "Ju & Son's heterogeneous field robot team: 1 UAV and n_ugv UGVs with the six specifications of Sec. 4.3."
parameters: {n_ugv: 2}
policies: ../specs/policies.yaml
instances:
  - {name: uav, model: uav.yaml}
  - {name: "ugv{i}", model: ugv.yaml, count: n_ugv}
shared_events: []
specifications:
  - {name: H_A1, file: ../specs/h_a1.yaml, bind: {uav: uav}}
  - {name: H_A2, file: ../specs/h_a2.yaml, bind: {uav: uav}}
  - {name: H_A3, file: ../specs/h_a3.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B1, file: ../specs/h_b1.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B2, file: ../specs/h_b2.yaml, bind: {ugv: all}}
  - {name: H_B3, file: ../specs/h_b3.yaml, bind: {ugv: all}}
synthesis: {mode: modular}
