# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_A^3 with counting (issue 25), the successor of h_a3.yaml -- mission management of the UAV (Ju & Son, Sec. 4.3, Fig. spec_3): POL9, POL10,
# and POL3 where the UAV's landing is coupled to the UGVs' completion.  The paper names no
# states for H_A3; ours are m1..m5.  Role `ugv` is bound to all UGVs: each `ugv.x`
# transition stands for one transition per UGV instance (same source, target, guard and
# updates).
#
#  m1 no mission (marked)      --receive_mission--> m2
#  m2 mission assigned         take-off/landing/duplicate receive allowed (POL9: a second
#                              receive is the same mission); clear -> m1; start -> m3
#  m3 UAV mission running      finish -> m4; a UGV completing meanwhile is counted
#  m4 UAV done, hovering,      POL7/POL3: no landing, no resuming; UGVs completing are
#     waiting for the UGVs     counted; the autopilot restarting the mission (alpha14, X) -> m3
#  m5 all UGVs completed       POL3: land -> m1 (wait for the next mission, POL10)
# POL3 as the paper means it ("when the UGVs complete their mission, the UAV lands"): the
# variable `finished` counts the UGVs that completed during the UAV's mission, and the
# last one (finished == n_ugv - 1 before it) leads to m5, the only state where `land` is
# allowed.  (Before issue 25 a spec could not count and m5 was reached on the *first*
# ugv*.finish_mission.)  The count is of completions: a UGV completes at most once per
# UAV mission in the closed loop because H_B1 keeps the UGVs stopped after a completion
# until the UAV has landed.  See docs/paper-models.md for the Sec. 4.4 findings.
kind: specification
name: H_A3_count
description: "UAV mission management: one mission at a time, land only after all UGVs completed, then wait (POL3, POL9, POL10)."
policies: [POL3, POL9, POL10]
vars:
  finished: {type: int, range: [0, n_ugv], init: 0, description: "UGVs that completed their mission during the UAV's mission"}
events:
  - uav.receive_mission
  - uav.take_off
  - uav.land
  - uav.clear_mission
  - uav.start_mission
  - uav.finish_mission
  - uav.keep_mission
  - ugv.finish_mission
states:
  - {name: m1, initial: true, marked: true, description: "no mission"}
  - {name: m2, description: "mission assigned, not started"}
  - {name: m3, description: "UAV mission running"}
  - {name: m4, description: "UAV mission finished, hovering, waiting for the UGVs"}
  - {name: m5, description: "all UGVs completed: the UAV may land"}
transitions:
  - {from: m1, event: uav.receive_mission, to: m2}
  - {from: m1, event: uav.clear_mission, to: m1}
  - {from: m1, event: ugv.finish_mission, to: m1}
  - {from: m2, event: uav.receive_mission, to: m2, description: "POL9: duplicate assignment is ignored"}
  - {from: m2, event: uav.take_off, to: m2}
  - {from: m2, event: uav.land, to: m2}
  - {from: m2, event: uav.clear_mission, to: m1}
  - {from: m2, event: uav.start_mission, to: m3}
  - {from: m2, event: ugv.finish_mission, to: m2}
  - {from: m3, event: uav.finish_mission, to: m4}
  - {from: m3, event: uav.start_mission, to: m3, description: "restart after a pause / RTH / time-out"}
  - {from: m3, event: uav.keep_mission, to: m3}
  - {from: m3, event: ugv.finish_mission, to: m3, guard: "finished < n_ugv - 1", updates: {finished: "finished + 1"}, description: "a UGV completed, others still drive"}
  - {from: m3, event: ugv.finish_mission, to: m5, guard: "finished == n_ugv - 1", updates: {finished: n_ugv}, description: "the last UGV completed"}
  - {from: m4, event: uav.start_mission, to: m3}
  - {from: m4, event: ugv.finish_mission, to: m4, guard: "finished < n_ugv - 1", updates: {finished: "finished + 1"}, description: "POL3: a UGV completed; hover until all have"}
  - {from: m4, event: ugv.finish_mission, to: m5, guard: "finished == n_ugv - 1", updates: {finished: n_ugv}, description: "POL3: the last UGV completed"}
  - {from: m5, event: uav.land, to: m1, updates: {finished: 0}, description: "POL3 + POL10: land and wait for the next mission"}
  - {from: m5, event: uav.start_mission, to: m5}
  - {from: m5, event: uav.finish_mission, to: m5}
  - {from: m5, event: uav.keep_mission, to: m5}
  - {from: m5, event: ugv.finish_mission, to: m5}
