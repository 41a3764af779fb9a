# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_R1 -- what the team does while a UGV replans (issue 26, with models/ugv_route.yaml).
# Not in the paper: it extends POL8 (obstacle avoidance first) to the detour.  A UGV on a
# detour leaves its route and its formation's shape; formation control (keep_formation,
# controllable) would pull it back towards its partners and into the obstacle it is
# going around, so the supervisor disables it until the detour has rejoined the route.
# Path following and avoidance stay enabled.  The partner is not held: it continues on
# the route, and the shared target waits for the detouring UGV once it is back
# (docs/simulation.md, "Route recovery").
kind: specification
name: H_R1
description: "A UGV on a replanned detour does not run formation control until it rejoins its route (extends POL8)."
policies: [POL8]
events:
  - ugvr.stalled
  - ugvr.rejoined
  - ugv.keep_formation
states:
  - {name: r1, initial: true, marked: true, description: "on the route: formation allowed"}
  - {name: r2, marked: true, description: "on a detour: no formation control"}
transitions:
  - {from: r1, event: ugvr.stalled, to: r2}
  - {from: r1, event: ugv.keep_formation, to: r1}
  - {from: r2, event: ugvr.stalled, to: r2, description: "replanned again"}
  - {from: r2, event: ugvr.rejoined, to: r1}
