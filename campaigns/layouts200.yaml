# yaml-language-server: $schema=../schemas/campaign.schema.json
# Random worlds (issue 26): the paper's four cases, each in 50 seeded random layouts of one
# to four cubes on and near the UGVs' route, 200 runs.  The team is the paper's with route
# recovery (models/field_team_route.yaml: a UGV that makes no progress while avoiding
# replans a detour; H_R1).  Cubes keep clear of every start (1.5 m), of the UAV's relay
# station where it lands (1.0 m) and of the target, where the finishing formation stands
# and a mission ends in formation, out of every obstacle's range: D_f + D_o + D_hyst + 0.3
# = 2.6 m (models/ugv.yaml).  A layout whose target no route reaches is reported, not run.
# `hshc campaign campaigns/layouts200.yaml -o out/layouts200` (benchmarks/layouts.py).
kind: campaign
name: layouts200
description: "The four paper cases in 50 random cube layouts each, with route recovery."
scenarios: [../scenarios/case1.yaml, ../scenarios/case2.yaml, ../scenarios/case3.yaml,
            ../scenarios/case4.yaml]
seeds: [1]
layouts: {count: 50, seed: 26, obstacles: [1, 4], size: [0.4, 0.8], near_route: 1.2}
faults:
  - {name: recovery, system: ../models/field_team_route.yaml}
