# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_F2 -- safe reaction to a lost radio link (issue 16, POL12): once any UGV's link is lost
# (ugvf.link_lost) the team can no longer share the map, the mission or the formation, so
# no UGV may start a mission or keep the formation, and the UAV may not take off (it would
# fly a survey whose map cannot reach the UGVs).  Path following on the route already held
# stays allowed: a UGV without link finishes or clears what it has.  Permanent failure:
# the lost state is absorbing.
kind: specification
name: H_F2
description: "A lost UGV radio link stops new missions and the formation (POL12)."
policies: [POL12]
events:
  - ugvf.link_lost
  - ugv.start_mission
  - ugv.keep_formation
  - uav.take_off
states:
  - {name: l0, initial: true, marked: true, description: "every link works"}
  - {name: l1, marked: true, description: "a link is lost: no new mission, no formation"}
transitions:
  - {from: l0, event: ugvf.link_lost, to: l1}
  - {from: l0, event: ugv.start_mission, to: l0}
  - {from: l0, event: ugv.keep_formation, to: l0}
  - {from: l0, event: uav.take_off, to: l0}
  - {from: l1, event: ugvf.link_lost, to: l1}
