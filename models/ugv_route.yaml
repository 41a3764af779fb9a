# yaml-language-server: $schema=../schemas/hybrid_automaton.schema.json
#
# G_R -- route recovery of one UGV (issue 26: "a way out of every avoidance").  Not in the
# paper: an hshc addition, attached to a UGV as its fault subplants are (`ugv1_route` ->
# `ugv1`, hshc.sim.scenario.attached_hosts), so the paper's G_B keeps its 4 states,
# 13 transitions and 12 events (docs/paper-models.md, "Route recovery").
#
# The paper's B3 (Safety) has one exit, detect_free, which needs free space beyond
# D_o + D_hyst: a UGV at a minimum of the potential field (the tracking term pulling it
# into an obstacle that the obstacle term pushes it away from) stays in B3 for ever.  This
# subplant watches its host: when the host runs the obstacle term (u_obstacle) and has not
# come `progress_min` closer to the end of its route for T_stall seconds, the
# uncontrollable event `stalled` fires; its effect `route.replan` plans a detour with A*
# on the map the UGV holds (the mapped obstacles plus what its lidar sees now) from where
# it is to the first point of its route at least D_clear from every obstacle, with that
# clearance; the UGV follows the detour (its own target, outside the formation) and
# `rejoined` fires when it is back on its route.  A second stall on the detour replans
# again.  What the team does meanwhile is the specifications' decision: H_R1 keeps the
# detouring UGV out of formation control (its partner continues on the route and the
# shared target waits for it on its return: docs/simulation.md).
kind: hybrid_automaton
name: UGV_ROUTE
description: >-
  G_R, route recovery of one UGV (hshc addition, issue 26): a UGV that makes no progress
  while avoiding raises `stalled`, replans a detour on its map, and `rejoined` its route.
signals:
  - {name: avoiding, type: bool, source: route.avoiding, description: "the host runs the obstacle term u_obstacle (B3 after keep_avoiding)"}
  - {name: progress_age, unit: s, source: route.progress_age, description: "seconds since the host last came 0.2 m closer to the end of its route (its position projected on the route)"}
  - {name: detouring, type: bool, source: route.detour, description: "the host follows a replanned detour (not yet back on its route)"}
parameters:
  T_stall: {value: 8.0, min: 0, unit: s, description: "no progress for this long while avoiding is a stall"}
events:
  - {name: stalled, controllable: false, priority: 0, effect: route.replan, description: "No progress while avoiding: replan a detour on the map held"}
  - {name: rejoined, controllable: false, priority: 1, description: "Back on the route after a detour"}
states:
  - {name: R1, initial: true, marked: true, description: "on the route"}
  - {name: R2, description: "on a detour replanned around a stall"}
transitions:
  - {from: R1, event: stalled, to: R2, guard: "avoiding and progress_age > T_stall",
     description: "a potential-field minimum: no progress while avoiding"}
  - {from: R2, event: stalled, to: R2, guard: "avoiding and progress_age > T_stall",
     description: "stalled again on the detour: replan from here"}
  - {from: R2, event: rejoined, to: R1, guard: "not detouring",
     description: "the detour ends on the route"}
