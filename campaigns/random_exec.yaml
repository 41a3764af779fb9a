# yaml-language-server: $schema=../schemas/campaign.schema.json
# The random executive at every team size (issue 29 item 7): the paper's four cases with
# 1, 2, 3 and 5 UGVs (more UGVs start 1.2 m behind the last one, see hshc.campaign), the
# supervisors on, and at each decision point a seeded choice among every enabled event
# (hshc simulate --executive random): 4 x 4 x 20 = 320 runs.  What must hold is safety,
# whatever the executive chooses: 0 specification, monitor and invariant violations.
# Most runs do not complete (a random clear_mission or disarm drops the mission, which
# the specifications allow).
# `hshc campaign campaigns/random_exec.yaml -o out/random_exec`
kind: campaign
name: random_exec
description: "The paper's four cases with 1, 2, 3 and 5 UGVs under the random executive, 20 seeds each."
scenarios: [../scenarios/case1.yaml, ../scenarios/case2.yaml, ../scenarios/case3.yaml,
            ../scenarios/case4.yaml]
seeds: {start: 0, count: 20}
parameters: {n_ugv: [1, 2, 3, 5]}
executive: [random]
