# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_F2 -- safe reaction to a lost radio link (issue 16, POL12): while the UGV's link is
# lost (ugvf.link_lost .. ugvf.link_restored) it can share neither the map nor the
# formation, so it may not start a mission, keep following the path or keep the
# formation.  The radio loss raises network_disconnected (B4 -> B2, whose flow runs no
# term): the UGV stops, and H_F2 keeps it stopped until the link is back.  Bound once per
# UGV with its own fault subplant.
kind: specification
name: H_F2
description: "A UGV whose radio link is lost stays stopped until the link works again (POL12)."
policies: [POL12]
events:
  - ugvf.link_lost
  - ugvf.link_restored
  - ugv.start_mission
  - ugv.keep_mission
  - ugv.keep_formation
states:
  - {name: l0, initial: true, marked: true, description: "the link works"}
  - {name: l1, description: "the link is lost: no mission start, path following or formation"}
transitions:
  - {from: l0, event: ugvf.link_lost, to: l1}
  - {from: l0, event: ugv.start_mission, to: l0}
  - {from: l0, event: ugv.keep_mission, to: l0}
  - {from: l0, event: ugv.keep_formation, to: l0}
  - {from: l1, event: ugvf.link_restored, to: l0}
