# yaml-language-server: $schema=../../schemas/specification.schema.json
#
# H_C1 -- fresh soil data (POL11).  Role `sensor` and role `ugv` are both bound to their
# whole groups: the first upload of any sensor makes data available, the first UGV
# finishing uses it up.  Only the UGVs' start (controllable) is restricted.
kind: specification
name: H_C1
description: "UGVs start only after a ground sensor uploaded fresh data (POL11)."
policies: [POL11]
events:
  - sensor.upload
  - ugv.start_mission
  - ugv.finish_mission
states:
  - {name: d1, initial: true, marked: true, description: "no fresh data"}
  - {name: d2, marked: true, description: "fresh data uploaded"}
transitions:
  - {from: d1, event: sensor.upload, to: d2}
  - {from: d1, event: ugv.finish_mission, to: d1}
  - {from: d2, event: sensor.upload, to: d2}
  - {from: d2, event: ugv.start_mission, to: d2}
  - {from: d2, event: ugv.finish_mission, to: d1, description: "the mission used the data"}
