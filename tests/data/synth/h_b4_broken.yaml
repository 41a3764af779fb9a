# yaml-language-server: $schema=../../../schemas/specification.schema.json
#
# A deliberately wrong specification (issue 13): POL5 misread as "the UGVs start only
# after the UAV has landed".  Alone it is harmless -- it disables only ugv.start_mission
# (controllable), both states are marked, so K_B4 is controllable and nonblocking w.r.t.
# its local plant and is used directly as S_B4.  With H_A3 (the UAV lands only after a
# UGV completed its mission) and H_B1 (a landing sends the UGVs back to waiting for a new
# map) the team deadlocks once the UAV has started its mission: the supervisors conflict.
kind: specification
name: H_B4
description: "Broken on purpose: UGVs may start only after the UAV has landed."
policies: [POL5]
events:
  - uav.land
  - ugv.start_mission
states:
  - {name: w1, initial: true, marked: true, description: "the UAV has not landed yet"}
  - {name: w2, marked: true, description: "the UAV has landed: the UGVs may start"}
transitions:
  - {from: w1, event: uav.land, to: w2}
  - {from: w2, event: uav.land, to: w2}
  - {from: w2, event: ugv.start_mission, to: w2}
