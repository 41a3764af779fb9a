# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_F1 -- safe reaction to a UGV lidar failure (issue 16, POL11): while the UGV's lidar is
# failed (ugvf.sensor_fault .. ugvf.sensor_restored) the UGV may not start a mission, keep
# following the path, keep the formation or command avoidance: it stays stopped (its
# drive controller runs no sensing term without a lidar, hshc.sim.robots.agents) and the team's
# route waits for it.  Bound once per UGV with its own fault subplant.
kind: specification
name: H_F1
description: "A UGV whose lidar failed receives no motion command until the lidar works again (POL11)."
policies: [POL11]
events:
  - ugvf.sensor_fault
  - ugvf.sensor_restored
  - ugv.start_mission
  - ugv.keep_mission
  - ugv.keep_formation
  - ugv.keep_avoiding
states:
  - {name: f0, initial: true, marked: true, description: "the lidar works"}
  - {name: f1, description: "the lidar failed: motion commands disabled"}
transitions:
  - {from: f0, event: ugvf.sensor_fault, to: f1}
  - {from: f0, event: ugv.start_mission, to: f0}
  - {from: f0, event: ugv.keep_mission, to: f0}
  - {from: f0, event: ugv.keep_formation, to: f0}
  - {from: f0, event: ugv.keep_avoiding, to: f0}
  - {from: f1, event: ugvf.sensor_restored, to: f0}
