# yaml-language-server: $schema=../schemas/campaign.schema.json
# Team size on the paper's own scenarios (issue 23 item 3): the four cases as shipped
# (the paper's 0.55 m route, which passes within D_o of the cubes, so the UGVs meet them
# in Safety as the paper shows) with 1 to 6 UGVs (more UGVs start 1.2 m behind the last
# one, see hshc.campaign), the supervisors on and the generators' own choices
# (priority executive): 4 x 6 = 24 runs.  A run that cannot finish says why: with
# four or more UGVs on case 3, and six on case 1, no stop near the route's end leaves
# every place clear of the cubes (docs/simulation.md, "Team size on the paper's paths";
# benchmarks/ugv_sweep.py plans the route 1.5 m clear, where 1 to 10 complete).
# `hshc campaign campaigns/team_sizes.yaml -o out/team_sizes`
kind: campaign
name: team_sizes
description: "The paper's four cases as shipped (0.55 m route) with 1 to 6 UGVs, the priority executive."
scenarios: [../scenarios/case1.yaml, ../scenarios/case2.yaml, ../scenarios/case3.yaml,
            ../scenarios/case4.yaml]
seeds: {start: 0, count: 1}
parameters: {n_ugv: [1, 2, 3, 4, 5, 6]}
executive: [priority]
