# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_F1 -- safe reaction to a UGV lidar failure (issue 16, POL11): once any UGV's lidar has
# failed (ugvf.sensor_fault), no UGV may start a mission, keep following the path or keep
# the formation: the team stops (a UGV in formation breaks it and halts, a navigating UGV
# clears its mission and parks; its own generator asks for that, this specification makes
# the motion commands impossible).  The failure is permanent, so the halted state is
# absorbing.  Role `ugv` and `ugvf` are bound to all UGVs and their fault subplants.
kind: specification
name: H_F1
description: "A lidar failure of any UGV stops the UGVs' motion commands (POL11)."
policies: [POL11]
events:
  - ugvf.sensor_fault
  - ugv.start_mission
  - ugv.keep_mission
  - ugv.keep_formation
states:
  - {name: f0, initial: true, marked: true, description: "every lidar works"}
  - {name: f1, marked: true, description: "a lidar failed: motion commands disabled"}
transitions:
  - {from: f0, event: ugvf.sensor_fault, to: f1}
  - {from: f0, event: ugv.start_mission, to: f0}
  - {from: f0, event: ugv.keep_mission, to: f0}
  - {from: f0, event: ugv.keep_formation, to: f0}
  - {from: f1, event: ugvf.sensor_fault, to: f1}
