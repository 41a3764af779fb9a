# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_A^3 -- mission management of the UAV (Ju & Son, Sec. 4.3, Fig. spec_3): POL9, POL10,
# and POL3 where the UAV's landing is coupled to the UGVs' completion.  The paper names no
# states for H_A3; ours are m1..m5.  Role `ugv` is bound to all UGVs: each `ugv.x`
# transition stands for one transition per UGV instance (same source and target).
#
#  m1 no mission (marked)      --receive_mission--> m2
#  m2 mission assigned         take-off/landing/duplicate receive allowed (POL9: a second
#                              receive is the same mission); clear -> m1; start -> m3
#  m3 UAV mission running      finish -> m4; a UGV completing meanwhile -> m5
#  m4 UAV done, hovering,      POL7/POL3: no landing, no resuming; a UGV completes -> m5;
#     waiting for the UGVs     the autopilot restarting the mission (alpha14, X) -> m3
#  m5 UGV mission completed    POL3: land -> m1 (wait for the next mission, POL10)
# Uncontrollable events in the alphabet (receive, start, finish, ugv.finish) are allowed in
# every state in which the plant can produce them, so K_A3 is controllable; it is also
# nonblocking -- the paper's finding: K_A3 is used directly as the supervisor S_A3.
# With role expansion a spec cannot count instances: "the UGV completes" is the first
# ugv*.finish_mission (with the UGVs in formation they finish together).
kind: specification
name: H_A3
description: "UAV mission management: one mission at a time, land only after the UGVs completed, then wait (POL3, POL9, POL10)."
policies: [POL3, POL9, POL10]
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
  - {name: m5, description: "UGV mission completed: the UAV may land"}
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
  - {from: m3, event: ugv.finish_mission, to: m5}
  - {from: m4, event: uav.start_mission, to: m3}
  - {from: m4, event: ugv.finish_mission, to: m5, description: "POL3: the UGV completed"}
  - {from: m5, event: uav.land, to: m1, description: "POL3 + POL10: land and wait for the next mission"}
  - {from: m5, event: uav.start_mission, to: m5}
  - {from: m5, event: uav.finish_mission, to: m5}
  - {from: m5, event: uav.keep_mission, to: m5}
  - {from: m5, event: ugv.finish_mission, to: m5}
